"""EN 1991-2:2003 (+AC:2010) §6.4 rule pack: dynamic analysis of railway bridges [EN1991-2].

The formulas are public in :mod:`bridgecheck.packs.en1991_2.formulas` for other packs to reuse.
"""

from bridgecheck.packs.en1991_2 import (
    annex_c,
    clause_6_4_4,
    clause_6_4_5_2,
    clause_6_4_6_1_1,
    clause_6_4_6_2,
    clause_6_4_6_3_1,
    clause_6_4_6_5,
)
from bridgecheck.packs.en1991_2._keys import DOC
from bridgecheck.rules.data import BUILTIN_DOCUMENTS
from bridgecheck.rules.registry import RulePack

PACK = RulePack(
    name="en1991-2",
    title="EN 1991-2:2003+AC:2010 §6.4 — dynamic analysis for railway bridges",
    rules=(
        clause_6_4_4.dynamic_analysis_required,
        clause_6_4_4.first_frequency_limits,
        clause_6_4_5_2.dynamic_factor,
        clause_6_4_6_1_1.hslm_selection,
        clause_6_4_6_2.speed_range,
        clause_6_4_6_3_1.damping,
        annex_c.real_train_increment,
        clause_6_4_6_5.design_dynamic_effect,
    ),
    data_files={DOC: BUILTIN_DOCUMENTS[DOC]},
    aliases=("EN1991-2", "EN 1991-2", "EC1-2"),
)
