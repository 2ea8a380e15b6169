"""How much the assumptions the paper does not state move the key numbers of the study."""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass, replace
from typing import Any

import pandas as pd

from bridgecheck.analysis.sweeps import sweep_many
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.model.train_library import get_train
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.study.paper.inputs import StudyInputs, grid

__all__ = ["PAPER_PRINTED_F1_HZ", "SENSITIVITY_BAND", "SENSITIVITY_CARS", "sensitivity_table"]

#: The sensitivity rows: a longer train (cars), the paper's printed f1 [Hz] (§3.1; Table 3
#: implies 4.898 Hz), the modes of the time-stepped models, and the speed band around V_res,1
#: (× V_res,1, step in km/h) where the peaks are taken.
SENSITIVITY_CARS = 16
PAPER_PRINTED_F1_HZ = 4.89
_SENSITIVITY_MODES = 10
SENSITIVITY_BAND = (0.9, 1.08, 2.0)


@dataclass(frozen=True)
class _Variant:
    """One changed assumption: the model run with it and what the row says."""

    assumption: str
    value: str
    model: str
    bridge: Bridge
    train: Train
    settings: SolverSettings


#: (peak DAF, speed of the peak [km/h], peak deck acceleration [m/s²]) in the band.
_Peak = tuple[float, float, float]


def sensitivity_table(inp: StudyInputs, ex: Executor | str) -> pd.DataFrame:
    """How much the unstated assumptions move the key numbers (peak DAF near V_res,1, the
    speed of that peak, the peak acceleration), each against the same model's baseline."""
    lo, hi, step = SENSITIVITY_BAND
    band = grid(lo * inp.v1, min(hi * inp.v1, inp.config.speed_to_kmh), step)

    def peak(var: _Variant) -> _Peak:
        df = sweep_many(var.bridge, [var.train], band, var.model, var.settings, ex)
        k = int(df.daf.to_numpy().argmax())
        return (
            float(df.daf.iloc[k]),
            float(df.speed_kmh.iloc[k]),
            float(df.max_acceleration_ms2.max()),
        )

    baselines: dict[str, _Peak] = {}
    rows = []
    for var in _sensitivity_variants(inp):
        if var.model not in baselines:
            baselines[var.model] = peak(_baseline(inp, var.model))
        res = baselines[var.model] if var.assumption == "baseline" else peak(var)
        rows.append(_sensitivity_row(var, res, baselines[var.model]))
    return pd.DataFrame(rows)


def _baseline(inp: StudyInputs, model: str) -> _Variant:
    cfg = inp.config
    value = f"{cfg.cars} cars, f1 {cfg.first_frequency_hz} Hz"
    return _Variant("baseline", value, model, inp.bridge, inp.train, inp.settings(model))


def _sensitivity_variants(inp: StudyInputs) -> list[_Variant]:
    cfg, b, t = inp.config, inp.bridge, inp.train
    longer = get_train(t.name, cars=SENSITIVITY_CARS)
    printed_f1 = replace(
        b, mass_kg_per_m=b.mass_kg_per_m * (cfg.first_frequency_hz / PAPER_PRINTED_F1_HZ) ** 2
    )
    return [
        _baseline(inp, "moving_load"),
        _baseline(inp, "vbi"),
        _Variant("number of cars", f"{SENSITIVITY_CARS}", "moving_load", b, longer, inp.modal),
        _Variant("number of cars", f"{SENSITIVITY_CARS}", "vbi", b, longer, inp.stepped),
        _Variant(
            "first frequency",
            f"{PAPER_PRINTED_F1_HZ:g} Hz (same EI, mass adjusted)",
            "moving_load",
            printed_f1,
            t,
            inp.modal,
        ),
        _Variant(
            "acceleration modes",
            f"all {cfg.n_modes_moving_load} modes (no EN 1990 cut-off)",
            "moving_load",
            b,
            t,
            replace(inp.modal, acceleration_cutoff_hz=1e4),
        ),
        _Variant(
            "modes in time stepping",
            f"{_SENSITIVITY_MODES} (instead of {cfg.n_modes_time_stepping})",
            "vbi",
            b,
            t,
            replace(inp.stepped, n_modes=_SENSITIVITY_MODES),
        ),
        _Variant(
            "convective terms",
            "kept (moving mass)",
            "moving_mass",
            b,
            t,
            replace(inp.stepped, convective_terms=True),
        ),
    ]


def _sensitivity_row(var: _Variant, res: _Peak, ref: _Peak) -> dict[str, Any]:
    return {
        "assumption": var.assumption,
        "value": var.value,
        "model": var.model,
        "peak_daf": res[0],
        "speed_at_peak_kmh": res[1],
        "peak_acceleration_ms2": res[2],
        "change_daf_pct": 100 * (res[0] / ref[0] - 1),
        "change_acceleration_pct": 100 * (res[2] / ref[2] - 1),
    }
