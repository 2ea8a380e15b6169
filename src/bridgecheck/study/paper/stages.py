"""The stages of the paper study, one function per table or figure of the paper."""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import Executor
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck.analysis.sweeps import sweep_many
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers import solve
from bridgecheck.solvers.base import SolverSettings, deviation_rate
from bridgecheck.study.element_size import FE_LOAD_MODELS, element_size_study
from bridgecheck.study.paper.inputs import (
    MODELS4,
    PAPER_TABLE3_KMH,
    StudyConfig,
    StudyInputs,
    grid,
    mass_factor_for_ratio,
    scaled_train,
)
from bridgecheck.units import kmh_to_ms

__all__ = [
    "analytic_vs_fe",
    "analytic_vs_fe_histories",
    "corrected_model_deviation",
    "deviation_table",
    "element_size_comparison",
    "four_model_histories",
    "four_model_speeds",
    "four_models",
    "mass_ratio_study",
    "resonance_table",
    "stiffness_study",
]


def resonance_table(inp: StudyInputs) -> pd.DataFrame:
    """Paper Table 3: resonance speeds V_i = f1·d/i (eq. (15)) against the printed values."""
    table3 = pd.DataFrame(
        {
            "order": np.arange(1, len(PAPER_TABLE3_KMH) + 1),
            "paper_kmh": PAPER_TABLE3_KMH,
            "bridgecheck_kmh": np.round(inp.v_res_kmh, 2),
        }
    )
    table3["agree"] = table3.paper_kmh == table3.bridgecheck_kmh
    return table3


def element_size_comparison(inp: StudyInputs) -> pd.DataFrame:
    """Paper Fig. 5: FE moving load for each element size, nodal and consistent load vectors."""
    cfg = inp.config
    speeds = grid(cfg.speed_from_kmh, cfg.speed_to_kmh, cfg.element_study_step_kmh)
    return pd.concat(
        [
            element_size_study(inp.bridge, inp.train, speeds, cfg.element_sizes_m, load_model=lm)
            for lm in FE_LOAD_MODELS
        ],
        ignore_index=True,
    )


#: Paper Figs. 6-7: speeds of the analytic-versus-FE comparison [km/h] and the FE model used.
_FIG6_SPEEDS_KMH = (50.0, 350.0, 5.0)
_FIG6_FE = SolverSettings(discretisation="fe", element_size_m=1.0, n_modes=30)


def analytic_vs_fe(inp: StudyInputs, ex: Executor | str) -> pd.DataFrame:
    """Paper Fig. 6: max midspan displacement, exact modal solution against 1 m FE elements."""
    speeds = grid(*_FIG6_SPEEDS_KMH)
    an = sweep_many(inp.bridge, [inp.train], speeds, "moving_load", inp.modal, ex)
    fe = sweep_many(inp.bridge, [inp.train], speeds, "moving_load", _FIG6_FE, ex)
    avf = pd.DataFrame(
        {
            "speed_kmh": speeds,
            "analytic_mm": an.max_displacement_mm.to_numpy(),
            "fe_mm": fe.max_displacement_mm.to_numpy(),
        }
    )
    avf["difference_pct"] = 100 * (avf.fe_mm - avf.analytic_mm) / avf.analytic_mm
    return avf


def analytic_vs_fe_histories(inp: StudyInputs) -> dict[str, pd.DataFrame]:
    """Paper Fig. 7: midspan displacement histories, analytic and FE, at the history speeds."""
    histories: dict[str, pd.DataFrame] = {}
    for speed in inp.config.history_speeds_kmh:
        v_ms = float(kmh_to_ms(speed))
        ra = solve(inp.bridge, inp.train, v_ms, "moving_load", inp.modal)
        rf = solve(inp.bridge, inp.train, v_ms, "moving_load", _FIG6_FE)
        t = np.asarray(ra.time_s)
        histories[f"fig7_{speed:g}"] = pd.DataFrame(
            {
                "time_s": t,
                "analytic_mm": 1e3 * np.asarray(ra.displacement_m)[:, 0],
                "fe_mm": 1e3 * _midspan_on(t, rf.time_s, rf.displacement_m),
            }
        )
    return histories


def _midspan_on(t: np.ndarray, time_s: Any, values: Any) -> np.ndarray:
    """The midspan column of a response history, interpolated onto the times ``t``."""
    return np.interp(t, np.asarray(time_s), np.asarray(values)[:, 0])


def four_model_speeds(config: StudyConfig) -> np.ndarray:
    return grid(config.speed_from_kmh, config.speed_to_kmh, config.step_kmh)


def four_model_histories(inp: StudyInputs) -> dict[str, pd.DataFrame]:
    """Paper Figs. 10-11: midspan displacement and acceleration of the four models at the
    resonance history speed, on the moving-load model's time grid."""
    speed = inp.config.resonance_history_kmh
    v_ms = float(kmh_to_ms(speed))
    responses = {m: solve(inp.bridge, inp.train, v_ms, m, inp.settings(m)) for m in MODELS4}
    tgrid = np.asarray(responses["moving_load"].time_s)
    h = {"time_s": tgrid}
    for m, r in responses.items():
        h[f"{m}_mm"] = 1e3 * _midspan_on(tgrid, r.time_s, r.displacement_m)
        h[f"{m}_ms2"] = _midspan_on(tgrid, r.time_s, r.acceleration_m_s2)
    return {f"fig10_{speed:g}": pd.DataFrame(h)}


def mass_ratio_study(inp: StudyInputs, speeds: np.ndarray, ex: Executor | str) -> pd.DataFrame:
    """Paper Table 4, Figs. 14-17: the four models for each vehicle-to-bridge mass ratio (car
    masses scaled, bridge fixed) and their deviation rates against VBI (eq. (16))."""
    ratios = inp.config.mass_ratios
    variants = [
        scaled_train(
            inp.train, mass_factor_for_ratio(inp.bridge, inp.train, r), name=f"1/{round(1 / r)}"
        )
        for r in ratios
    ]
    mr_dev = deviation_table(four_models(inp.bridge, variants, speeds, inp, ex))
    mr_dev.insert(
        1,
        "mass_ratio",
        mr_dev.train.map({t.name: r for t, r in zip(variants, ratios, strict=True)}),
    )
    mr_dev.insert(
        2,
        "car_mass_t",
        mr_dev.train.map({t.name: t.vehicles[0].total_mass_kg / 1e3 for t in variants}),
    )
    return mr_dev


def corrected_model_deviation(inp: StudyInputs, mr_dev: pd.DataFrame) -> pd.DataFrame:
    """Paper Fig. 18: deviation rate of the corrected moving-load model (factors from
    ``standards/paper``) against VBI, for every mass ratio."""
    corr = mr_dev[["train", "mass_ratio", "speed_kmh", "daf_moving_load", "daf_vbi"]].copy()
    fac = inp.corrected.factors(corr.speed_kmh.to_numpy(), inp.v1)
    corr["factor"] = fac
    corr["daf_corrected"] = corr.daf_moving_load * fac
    corr["deviation_corrected"] = deviation_rate(
        corr.daf_corrected.to_numpy(), corr.daf_vbi.to_numpy()
    )
    corr["deviation_raw"] = deviation_rate(corr.daf_moving_load.to_numpy(), corr.daf_vbi.to_numpy())
    return corr


def stiffness_study(inp: StudyInputs, speeds: np.ndarray, ex: Executor | str) -> pd.DataFrame:
    """Paper Table 5, Fig. 19: sprung mass against VBI for primary stiffness k1 × factor
    (k0 = k1/k2 with the beam's midspan stiffness k2 = 48EI/L³)."""
    factors = inp.config.stiffness_factors
    kvars = [scaled_train(inp.train, primary_factor=k, name=f"k1 x {k:g}") for k in factors]
    sm = sweep_many(inp.bridge, kvars, speeds, "sprung_mass", inp.stepped, ex)
    vb = sweep_many(inp.bridge, kvars, speeds, "vbi", inp.stepped, ex)
    k2 = 48.0 * inp.bridge.ei_nm2 / inp.bridge.span_m**3
    k1_per_side = inp.train.vehicles[0].primary_stiffness_n_per_m / 2
    stiff = pd.DataFrame(
        {
            "train": sm.train,
            "speed_kmh": sm.speed_kmh,
            "daf_sprung_mass": sm.daf,
            "daf_vbi": vb.daf.to_numpy(),
        }
    )
    kmap = {t.name: k for t, k in zip(kvars, factors, strict=True)}
    stiff.insert(1, "k1_factor", stiff.train.map(kmap))
    stiff.insert(2, "k1_MN_per_m_per_side", stiff.k1_factor * k1_per_side / 1e6)
    stiff.insert(3, "k1_over_k2", stiff.k1_factor * k1_per_side / k2)
    stiff["deviation"] = deviation_rate(stiff.daf_sprung_mass.to_numpy(), stiff.daf_vbi.to_numpy())
    return stiff


def four_models(
    bridge: Bridge,
    trains: Sequence[Train],
    speeds: np.ndarray,
    inp: StudyInputs,
    ex: Executor | str,
) -> pd.DataFrame:
    frames = [sweep_many(bridge, trains, speeds, m, inp.settings(m), ex) for m in MODELS4]
    return pd.concat(frames, ignore_index=True)


def deviation_table(four: pd.DataFrame) -> pd.DataFrame:
    """Wide table per (train, speed): DAF and acceleration of each model and their deviation
    rates against VBI (paper eq. (16))."""
    wide = four.pivot_table(
        index=["train", "speed_kmh"],
        columns="model",
        values=["daf", "max_acceleration_ms2", "max_displacement_mm"],
        sort=False,
    )
    out = pd.DataFrame(index=wide.index)
    for m in MODELS4:
        out[f"daf_{m}"] = wide[("daf", m)]
        out[f"disp_mm_{m}"] = wide[("max_displacement_mm", m)]
        out[f"acc_{m}"] = wide[("max_acceleration_ms2", m)]
    for m in MODELS4[:3]:
        out[f"dev_daf_{m}"] = deviation_rate(out[f"daf_{m}"].to_numpy(), out["daf_vbi"].to_numpy())
        out[f"dev_acc_{m}"] = deviation_rate(out[f"acc_{m}"].to_numpy(), out["acc_vbi"].to_numpy())
    return out.reset_index()
