"""bridgecheck example rule pack: the fictional "Example Railway Code" (see README.md).

``PACK`` is what the ``bridgecheck.rulepacks`` entry point in pyproject.toml names. Its data file
ships inside the package (``standards/``), found through ``data_root``.
"""

from pathlib import Path

from bridgecheck.rules import RulePack
from bridgecheck_example_pack.rules import DOC, deck_acceleration, static_deflection

PACK = RulePack(
    name="example-code",  # every rule id starts with "example-code:"
    title="Example Railway Code 2024 (fictional) — deck acceleration and static deflection",
    rules=(deck_acceleration, static_deflection),
    data_files={DOC: "example-code/2024.toml"},
    data_root=Path(__file__).parent / "standards",
    aliases=("Example Code", "EXAMPLE-CODE-2024"),
    api_version=1,  # the rule-pack API this pack is written for (bridgecheck.rules.API_VERSION)
)

__all__ = ["PACK"]
