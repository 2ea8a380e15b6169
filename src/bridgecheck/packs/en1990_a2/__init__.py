"""EN 1990:2002+A1:2005 Annex A2 rule pack: railway bridge serviceability (A2.4.4) [EN1990-A2]."""

from bridgecheck.packs.en1990_a2 import (
    clause_a2_4_4_2_1,
    clause_a2_4_4_2_3,
    clause_a2_4_4_3,
    clause_a2_4_4_3_2,
)
from bridgecheck.packs.en1990_a2._keys import DOC
from bridgecheck.packs.en1991_2.formulas import DOC as EN1991_DOC
from bridgecheck.rules.data import BUILTIN_DOCUMENTS
from bridgecheck.rules.registry import RulePack

PACK = RulePack(
    name="en1990-a2",
    title="EN 1990:2002+A1:2005 Annex A2 — deck acceleration, deflection, passenger comfort",
    rules=(
        clause_a2_4_4_2_1.peak_deck_acceleration,
        clause_a2_4_4_2_3.vertical_deflection,
        clause_a2_4_4_3.passenger_comfort,
        clause_a2_4_4_3_2.comfort_span_factor,
    ),
    data_files={d: BUILTIN_DOCUMENTS[d] for d in (DOC, EN1991_DOC)},
    aliases=("EN1990-A2", "EN 1990 A2", "EN1990"),
)
