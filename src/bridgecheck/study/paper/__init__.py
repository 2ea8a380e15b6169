"""Rerun the seed paper's whole comparison with bridgecheck.

Every table and figure of the paper that bridgecheck can recompute, each as a DataFrame:

- Table 3 — resonance speeds (eq. (15));
- Fig. 5 — element-size study of the FE moving-load model;
- Figs. 6–7 — analytical (modal, exact; eq. (3) generalised) vs FE moving load, 50–350 km/h, and
  time histories at 200 and 300 km/h;
- Figs. 8–9 — the four models: maximum midspan displacement and acceleration, 50–500 km/h;
- Figs. 10–11 — time histories of the four models at 460 km/h;
- Figs. 12–13 — deviation rates (eq. (16)) of the dynamic coefficient and of acceleration;
- Table 4, Figs. 14–17 — vehicle-to-bridge mass ratios 1/5 … 1/50 (car masses scaled, bridge fixed);
- Fig. 18 — deviation of the corrected moving-load model (1.10 in 0.90–1.05·V_res,1, else 1.05);
- Table 5, Fig. 19 — primary spring stiffness k1 = k0/10 … 10·k0 (§3.4).

plus a claims table (each claim of the abstract and conclusions, what the paper states, what
bridgecheck computes, agree / disagree) and the list of assumptions the paper does not state.
Nothing is tuned to force agreement: every input is the paper's or a stated assumption.

Modules: ``inputs`` (the paper's numbers, :class:`StudyConfig`, bridge and train), ``stages``
(one function per table or figure), ``sensitivity``, ``claims``, ``assumptions`` and ``run``
(:func:`run_paper_study`, :class:`PaperStudy`).
"""

from __future__ import annotations

from bridgecheck.study.paper.inputs import (
    ACCURACY_INDEX,
    MODELS4,
    PAPER_MASS_RATIOS,
    PAPER_STIFFNESS_FACTORS,
    PAPER_TABLE3_KMH,
    StudyConfig,
    load_corrected_model,
    mass_factor_for_ratio,
    paper_bridge,
    paper_train,
    parametric_grid,
    scaled_train,
)
from bridgecheck.study.paper.run import PaperStudy, run_paper_study

__all__ = [
    "ACCURACY_INDEX",
    "MODELS4",
    "PAPER_MASS_RATIOS",
    "PAPER_STIFFNESS_FACTORS",
    "PAPER_TABLE3_KMH",
    "PaperStudy",
    "StudyConfig",
    "load_corrected_model",
    "mass_factor_for_ratio",
    "paper_bridge",
    "paper_train",
    "parametric_grid",
    "run_paper_study",
    "scaled_train",
]
