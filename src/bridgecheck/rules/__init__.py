"""Rule engine core: rules, rule packs, their discovery, standards data and the run loop.

No standard-specific logic lives here; the built-in packs are in :mod:`bridgecheck.packs` and are
found through the ``bridgecheck.rulepacks`` entry-point group like any third-party pack.
"""

from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.data import (
    StandardDocument,
    StandardsData,
    StandardValue,
    load_document,
    load_standards,
)
from bridgecheck.rules.engine import run_packs, run_rule
from bridgecheck.rules.registry import (
    API_VERSION,
    ENTRY_POINT_GROUP,
    SUPPORTED_API_VERSIONS,
    LoadedPack,
    Registry,
    Rule,
    RulePack,
    discover,
    registry_from_packs,
    rule,
)

__all__ = [
    "API_VERSION",
    "ENTRY_POINT_GROUP",
    "SUPPORTED_API_VERSIONS",
    "CheckContext",
    "LoadedPack",
    "Params",
    "Registry",
    "Rule",
    "RulePack",
    "StandardDocument",
    "StandardValue",
    "StandardsData",
    "discover",
    "load_document",
    "load_standards",
    "registry_from_packs",
    "rule",
    "run_packs",
    "run_rule",
]
