"""TB 10621-2014 (Code for Design of High Speed Railway, China) rule pack [TB10621].

The standard's text was not reachable: every limit is a recollection tagged L and is shown as
unverified; only the ZK live load is M (see ``standards/tb10621/2014.toml``).
"""

from bridgecheck.packs.tb10621 import limits
from bridgecheck.rules.data import BUILTIN_DOCUMENTS
from bridgecheck.rules.registry import RulePack

PACK = RulePack(
    name="tb10621",
    title="TB 10621-2014 — high-speed railway bridge dynamic and stiffness limits (L)",
    rules=(
        limits.deck_acceleration,
        limits.car_body_acceleration,
        limits.wheel_unloading,
        limits.sperling,
        limits.vertical_deflection,
        limits.first_frequency,
    ),
    data_files={limits.DOC: BUILTIN_DOCUMENTS[limits.DOC]},
    aliases=("TB10621", "TB 10621", "TB10621-2014"),
)
