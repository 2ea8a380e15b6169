"""The paper's element-size study (§3.2, Fig. 5): FE moving-load model, max midspan
displacement against speed for element sizes 0.1, 0.5, 1, 2, 4 and 8 m.

Each element size is one FE beam (consistent mass, modal damping ζ) integrated by the Newmark
core for all speeds at once (:mod:`bridgecheck.solvers.moving_load_fe`). The FE basis is
truncated to its lowest ``n_modes`` modes (default 30, or all modes of a coarser mesh): modes
above that (f > 30²·f1 ≈ 4.4 kHz for the paper's bridge) change the midspan displacement by
less than 1e-5 relative and only cost time. The table also carries the exact-modal reference
column ``reference_mm`` (sine modes, same core, ``reference_modes`` modes) and the error.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
import pandas as pd

from bridgecheck.errors import SolverError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers import moving_load_fe
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.units import kmh_to_ms

__all__ = ["FE_LOAD_MODELS", "PAPER_ELEMENT_SIZES_M", "FeLoadModel", "element_size_study"]

#: Element sizes of the paper's Fig. 5 [m].
PAPER_ELEMENT_SIZES_M: tuple[float, ...] = (0.1, 0.5, 1.0, 2.0, 4.0, 8.0)
#: How an FE model takes a point load between nodes (see :class:`SolverSettings`).
FeLoadModel = Literal["consistent", "nodal"]
FE_LOAD_MODELS: tuple[FeLoadModel, ...] = ("consistent", "nodal")


def element_size_study(
    bridge: Bridge,
    train: Train,
    speeds_kmh: Sequence[float] | np.ndarray = tuple(range(50, 351, 5)),
    element_sizes_m: Sequence[float] = PAPER_ELEMENT_SIZES_M,
    *,
    n_modes: int = 30,
    reference_modes: int = 30,
    time_step_s: float | None = None,
    load_model: FeLoadModel = "consistent",
) -> pd.DataFrame:
    """Max midspan displacement vs speed for each element size (paper Fig. 5).

    ``load_model`` selects how point loads reach the FE nodes (``"consistent"`` Hermite, exact;
    ``"nodal"`` linear split, the usual simplification whose mesh dependence the paper shows).

    Returns a long DataFrame with columns ``load_model``, ``element_size_m``, ``n_elements``,
    ``speed_kmh``, ``max_displacement_mm``, ``daf``, ``reference_mm`` (sine modes) and
    ``error_pct`` (100·(FE − reference)/reference).
    """
    speeds = np.asarray(kmh_to_ms(np.asarray(speeds_kmh, dtype=float)), dtype=float)
    ref = moving_load_fe.solve_many(
        bridge,
        train,
        speeds,
        SolverSettings(
            discretisation="modal",
            n_modes=reference_modes,
            keep_histories=False,
            time_step_s=time_step_s,
        ),
    )
    ref_mm = np.array([r.max_displacement_m * 1e3 for r in ref])
    rows = []
    for h in element_sizes_m:
        st = SolverSettings(
            discretisation="fe",
            element_size_m=float(h),
            n_modes=n_modes,
            keep_histories=False,
            time_step_s=time_step_s,
            fe_load_model=load_model,
        )
        res = moving_load_fe.solve_many(bridge, train, speeds, st)
        for r, rm in zip(res, ref_mm, strict=True):
            d = r.max_displacement_m * 1e3
            rows.append(
                {
                    "load_model": load_model,
                    "element_size_m": float(h),
                    "n_elements": _count(r.info.get("n_elements")),
                    "speed_kmh": round(r.speed_kmh, 9),
                    "max_displacement_mm": d,
                    "daf": r.daf,
                    "reference_mm": rm,
                    "error_pct": 100.0 * (d - rm) / rm,
                }
            )
    return pd.DataFrame(rows)


def _count(value: object) -> int:
    """An integer the solver reported in ``Response.info``."""
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return int(value)
    raise SolverError(f"the FE solver reported no element count (got {value!r})")
