"""Rule engine core and the public API for rule-pack authors.

A *rule* is a pure function ``f(ctx, p) -> CheckResult`` wrapped by :func:`rule` (stable id,
clause, title, the data keys it reads and the :mod:`quantity <bridgecheck.rules.quantities>` it
checks); a :class:`RulePack` groups rules with their standards files and is published through the
``bridgecheck.rulepacks`` entry-point group — the built-in packs in :mod:`bridgecheck.packs`
exactly like a third-party one. ``docs/rule-packs.md`` walks through writing, testing and
publishing a pack.

What a pack author uses:

- :func:`rule`, :class:`Rule`, :class:`RulePack`, :data:`API_VERSION`;
- :class:`ClauseRef`, :class:`CheckResult`, :class:`Status` (results) and :class:`CheckContext`,
  :class:`Params` (what a rule receives); :func:`to_unit` (an SI value in a result's unit);
- :mod:`bridgecheck.rules.quantities` — the names of what a rule checks;
- :mod:`bridgecheck.rules.checks` — generic check builders (deck acceleration, VBI maximum,
  frequency band, any envelope against a limit);
- :mod:`bridgecheck.rules.testing` — the test harness (hand-built contexts, data overrides,
  National Annex overlays, "exactly at the limit");
- :mod:`bridgecheck.packs.en1991_2.formulas` — the EN 1991-2 formulas (Φ, n0 limits, damping,
  Annex C, LM71 effects) for packs that build on EN 1991-2.

No standard-specific logic lives here: numbers come from ``standards/`` data files
(:mod:`bridgecheck.rules.data`).
"""

from bridgecheck.rules import checks, quantities
from bridgecheck.rules.checks import (
    deck_acceleration_check,
    envelope_limit_check,
    frequency_band_check,
    vbi_maximum_check,
)
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.data import (
    BUILTIN_DOCUMENTS,
    StandardDocument,
    StandardsData,
    StandardValue,
    builtin_value,
    load_document,
    load_standards,
    to_unit,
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
from bridgecheck.rules.results import CheckResult, ClauseRef, DataValue, Status

__all__ = [
    "API_VERSION",
    "BUILTIN_DOCUMENTS",
    "ENTRY_POINT_GROUP",
    "SUPPORTED_API_VERSIONS",
    "CheckContext",
    "CheckResult",
    "ClauseRef",
    "DataValue",
    "LoadedPack",
    "Params",
    "Registry",
    "Rule",
    "RulePack",
    "StandardDocument",
    "StandardValue",
    "StandardsData",
    "Status",
    "builtin_value",
    "checks",
    "deck_acceleration_check",
    "discover",
    "envelope_limit_check",
    "frequency_band_check",
    "load_document",
    "load_standards",
    "quantities",
    "registry_from_packs",
    "rule",
    "run_packs",
    "run_rule",
    "to_unit",
    "vbi_maximum_check",
]
