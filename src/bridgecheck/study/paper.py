"""Rerun the seed paper's whole comparison with bridgecheck (issue #6).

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
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck.analysis.corrected_model import CorrectedModel
from bridgecheck.analysis.resonance import resonance_speeds_kmh
from bridgecheck.analysis.sweeps import default_executor, sweep_many
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.model.train_library import get_train
from bridgecheck.solvers import solve
from bridgecheck.solvers.base import SolverSettings, deviation_rate
from bridgecheck.study.element_size import PAPER_ELEMENT_SIZES_M, element_size_study

MODELS4 = ("moving_load", "moving_mass", "sprung_mass", "vbi")
#: Paper Table 3 [km/h].
PAPER_TABLE3_KMH = (463.74, 231.87, 154.58, 115.94, 92.75)
#: Paper Table 4: vehicle-to-bridge mass ratios (one car to one span).
PAPER_MASS_RATIOS = tuple(1.0 / n for n in (5, 10, 15, 20, 25, 30, 35, 40, 45, 50))
#: Paper Table 5: primary stiffness as multiples of the car's k1.
PAPER_STIFFNESS_FACTORS = (1 / 10, 1 / 8, 1 / 6, 1 / 4, 1 / 2, 1, 2, 4, 6, 8, 10)
#: The paper's accuracy index: a deviation rate within ±5 % is accurate enough (§3.2).
ACCURACY_INDEX = 0.05


@dataclass(frozen=True)
class StudyConfig:
    """Settings of the rerun; every choice the paper does not state is here, with its value.

    Attributes:
        cars: number of CRH3 cars (not stated in the paper; a CRH3C unit has 8).
        first_frequency_hz: f1 (paper §3.1 prints 4.89 Hz; Table 3 implies 4.898 Hz).
        damping_ratio: 2 % on every mode (the paper gives 2 %, not per mode).
        step_kmh: speed step of the four-model comparison (Figs. 8–13).
        fine_step_kmh / fine_band: finer steps inside fine_band × V_res,1 for the parametric
            studies (Tables 4 and 5), coarse_step_kmh elsewhere.
        n_modes_moving_load: modes of the exact modal moving-load solution.
        n_modes_time_stepping: modes of the time-stepped models (moving mass, sprung mass, VBI).
        mass_ratios, stiffness_factors: the paper's Tables 4 and 5 (shorter in quick mode).
        element_sizes_m: Fig. 5.
    """

    cars: int = 8
    first_frequency_hz: float = 4.898
    damping_ratio: float = 0.02
    speed_from_kmh: float = 50.0
    speed_to_kmh: float = 500.0
    step_kmh: float = 2.0
    coarse_step_kmh: float = 10.0
    fine_step_kmh: float = 2.5
    fine_band: tuple[float, float] = (0.78, 1.10)
    n_modes_moving_load: int = 10
    n_modes_time_stepping: int = 5
    mass_ratios: tuple[float, ...] = PAPER_MASS_RATIOS
    stiffness_factors: tuple[float, ...] = PAPER_STIFFNESS_FACTORS
    element_sizes_m: tuple[float, ...] = PAPER_ELEMENT_SIZES_M
    element_study_step_kmh: float = 10.0
    history_speeds_kmh: tuple[float, ...] = (200.0, 300.0)
    resonance_history_kmh: float = 460.0

    @classmethod
    def quick(cls) -> StudyConfig:
        """A reduced study for tests and previews (same code paths, fewer points)."""
        return cls(
            step_kmh=10.0,
            coarse_step_kmh=25.0,
            fine_step_kmh=10.0,
            mass_ratios=(1 / 5, 1 / 20, 1 / 50),
            stiffness_factors=(1 / 10, 1, 10),
            element_sizes_m=(1.0, 8.0),
            element_study_step_kmh=50.0,
            n_modes_time_stepping=3,
        )


@dataclass(frozen=True)
class PaperStudy:
    """All tables of the rerun (pandas DataFrames) and the claims and assumptions."""

    config: StudyConfig
    bridge: Bridge
    train: Train
    corrected: CorrectedModel
    table3: pd.DataFrame
    element_study: pd.DataFrame
    analytic_vs_fe: pd.DataFrame
    histories: dict[str, pd.DataFrame]
    four_models: pd.DataFrame
    deviation: pd.DataFrame
    mass_ratios: pd.DataFrame
    stiffness: pd.DataFrame
    corrected_deviation: pd.DataFrame
    sensitivity: pd.DataFrame
    claims: pd.DataFrame
    assumptions: pd.DataFrame
    timings: dict[str, float] = field(default_factory=dict)


# ---------------------------------------------------------------------------- inputs
def load_corrected_model() -> CorrectedModel:
    """The paper's factors and band from ``standards/paper/corrected_model.toml``."""
    from bridgecheck.rules.data import load_standards
    from bridgecheck.runtime.resources import standards_dir

    data = load_standards({"paper": standards_dir() / "paper" / "corrected_model.toml"})
    return CorrectedModel.from_data(data)


def paper_bridge(config: StudyConfig = StudyConfig()) -> Bridge:
    """The paper's 32 m box girder (§3.1): E = 3.55e10 Pa, I = 11.092 m⁴, f1, ζ = 2 %."""
    return Bridge.from_parameters(
        span_m=32.0,
        E_Pa=3.55e10,
        I_m4=11.092,
        first_frequency_hz=config.first_frequency_hz,
        damping_ratio=config.damping_ratio,
        track="ballasted",
        n_modes=config.n_modes_moving_load,
        name="Paper §3.1: 32 m simply supported box girder",
    )


def paper_train(config: StudyConfig = StudyConfig()) -> Train:
    """The paper's CRH3 (Table 2 car) with ``config.cars`` cars."""
    return get_train("CRH3", cars=config.cars)


def scaled_train(
    train: Train, mass_factor: float = 1.0, primary_factor: float = 1.0, name: str | None = None
) -> Train:
    """The train with every vehicle mass and inertia × ``mass_factor`` (loads follow, m·g) and the
    primary suspension stiffness × ``primary_factor`` (paper Tables 4 and 5)."""
    cars = []
    for veh in train.vehicles:
        vv = veh.scaled_mass(mass_factor) if mass_factor != 1.0 else veh
        if primary_factor != 1.0:
            vv = replace(
                vv, primary_stiffness_n_per_m=vv.primary_stiffness_n_per_m * primary_factor
            )
        cars.append(vv)
    return Train.from_vehicles(
        name or train.name,
        cars,
        characteristic_length_m=train.characteristic_length_m,
        kind=train.kind,
        source=train.source,
        confidence=train.confidence,
        notes=train.notes,
    )


def mass_factor_for_ratio(bridge: Bridge, train: Train, ratio: float) -> float:
    """Factor on the car masses giving (one car mass)/(one span mass) = ``ratio``."""
    return ratio * bridge.total_mass_kg / train.vehicles[0].total_mass_kg


def _grid(lo: float, hi: float, step: float) -> np.ndarray:
    n = int(math.floor((hi - lo) / step + 1e-9))
    g = lo + step * np.arange(n + 1)
    if g[-1] < hi - 1e-9:
        g = np.append(g, hi)
    return np.round(g, 9)


def parametric_grid(config: StudyConfig, v_res1_kmh: float) -> np.ndarray:
    """Coarse steps, refined inside ``fine_band`` × V_res,1 where the models differ most."""
    lo, hi = config.speed_from_kmh, config.speed_to_kmh
    a, b = config.fine_band[0] * v_res1_kmh, min(config.fine_band[1] * v_res1_kmh, hi)
    g = np.concatenate(
        [_grid(lo, hi, config.coarse_step_kmh), _grid(max(lo, a), b, config.fine_step_kmh)]
    )
    return np.unique(np.round(g, 6))


# ---------------------------------------------------------------------------- study
def run_paper_study(
    config: StudyConfig = StudyConfig(),
    executor: Executor | str | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> PaperStudy:
    """Run the whole study. ``progress(stage, done, total)`` is called as stages complete."""
    timings: dict[str, float] = {}
    own = executor is None
    ex = default_executor() if own else executor
    stages = 9
    step = [0]

    def tick(name: str, t0: float) -> None:
        timings[name] = time.perf_counter() - t0
        step[0] += 1
        if progress is not None:
            progress(name, step[0], stages)

    try:
        bridge = paper_bridge(config)
        train = paper_train(config)
        corrected = load_corrected_model()
        f1 = bridge.first_frequency_hz
        L_V = float(train.characteristic_length_m or 26.3)
        v_res = resonance_speeds_kmh(f1, L_V, 5)
        v1 = float(v_res[0])

        t0 = time.perf_counter()
        table3 = pd.DataFrame(
            {
                "order": np.arange(1, 6),
                "paper_kmh": PAPER_TABLE3_KMH,
                "bridgecheck_kmh": np.round(v_res, 2),
            }
        )
        table3["agree"] = table3.paper_kmh == table3.bridgecheck_kmh
        tick("Table 3", t0)

        ml_settings = SolverSettings(n_modes=config.n_modes_moving_load)
        ts_settings = SolverSettings(n_modes=config.n_modes_time_stepping)

        # Fig. 5 -----------------------------------------------------------------------
        t0 = time.perf_counter()
        es_speeds = _grid(config.speed_from_kmh, config.speed_to_kmh, config.element_study_step_kmh)
        es = pd.concat(
            [
                element_size_study(bridge, train, es_speeds, config.element_sizes_m, load_model=lm)
                for lm in ("consistent", "nodal")
            ],
            ignore_index=True,
        )
        tick("Fig. 5", t0)

        # Figs. 6-7 --------------------------------------------------------------------
        t0 = time.perf_counter()
        sp67 = _grid(50.0, 350.0, 5.0)
        an = sweep_many(bridge, [train], sp67, "moving_load", ml_settings, ex)
        fe = sweep_many(
            bridge,
            [train],
            sp67,
            "moving_load",
            SolverSettings(discretisation="fe", element_size_m=1.0, n_modes=30),
            ex,
        )
        avf = pd.DataFrame(
            {
                "speed_kmh": sp67,
                "analytic_mm": an.max_displacement_mm.to_numpy(),
                "fe_mm": fe.max_displacement_mm.to_numpy(),
            }
        )
        avf["difference_pct"] = 100 * (avf.fe_mm - avf.analytic_mm) / avf.analytic_mm
        histories: dict[str, pd.DataFrame] = {}
        for v in config.history_speeds_kmh:
            ra = solve(bridge, train, v / 3.6, "moving_load", ml_settings)
            rf = solve(
                bridge,
                train,
                v / 3.6,
                "moving_load",
                SolverSettings(discretisation="fe", element_size_m=1.0, n_modes=30),
            )
            t = np.asarray(ra.time_s)
            histories[f"fig7_{v:g}"] = pd.DataFrame(
                {
                    "time_s": t,
                    "analytic_mm": 1e3 * np.asarray(ra.displacement_m)[:, 0],
                    "fe_mm": 1e3
                    * np.interp(t, np.asarray(rf.time_s), np.asarray(rf.displacement_m)[:, 0]),
                }
            )
        tick("Figs. 6-7", t0)

        # Figs. 8-9, 12-13 -------------------------------------------------------------
        t0 = time.perf_counter()
        sp = _grid(config.speed_from_kmh, config.speed_to_kmh, config.step_kmh)
        four = _four_models(bridge, [train], sp, ml_settings, ts_settings, ex)
        dev = _deviation(four)
        tick("Figs. 8-9, 12-13", t0)

        # Figs. 10-11 ------------------------------------------------------------------
        t0 = time.perf_counter()
        vh = config.resonance_history_kmh
        frames = {}
        for m in MODELS4:
            r = solve(
                bridge, train, vh / 3.6, m, ml_settings if m == "moving_load" else ts_settings
            )
            frames[m] = r
        tgrid = np.asarray(frames["moving_load"].time_s)
        h = {"time_s": tgrid}
        for m, r in frames.items():
            h[f"{m}_mm"] = 1e3 * np.interp(
                tgrid, np.asarray(r.time_s), np.asarray(r.displacement_m)[:, 0]
            )
            h[f"{m}_ms2"] = np.interp(
                tgrid, np.asarray(r.time_s), np.asarray(r.acceleration_m_s2)[:, 0]
            )
        histories[f"fig10_{vh:g}"] = pd.DataFrame(h)
        tick("Figs. 10-11", t0)

        # Table 4, Figs. 14-17 ---------------------------------------------------------
        t0 = time.perf_counter()
        spp = parametric_grid(config, v1)
        variants = [
            scaled_train(train, mass_factor_for_ratio(bridge, train, r), name=f"1/{round(1 / r)}")
            for r in config.mass_ratios
        ]
        mr = _four_models(bridge, variants, spp, ml_settings, ts_settings, ex)
        mr_dev = _deviation(mr)
        mr_dev.insert(
            1,
            "mass_ratio",
            mr_dev.train.map({t.name: r for t, r in zip(variants, config.mass_ratios)}),
        )
        mr_dev.insert(
            2,
            "car_mass_t",
            mr_dev.train.map({t.name: t.vehicles[0].total_mass_kg / 1e3 for t in variants}),
        )
        tick("Table 4, Figs. 14-17", t0)

        # Fig. 18 ----------------------------------------------------------------------
        t0 = time.perf_counter()
        corr = mr_dev[["train", "mass_ratio", "speed_kmh", "daf_moving_load", "daf_vbi"]].copy()
        fac = corrected.factors(corr.speed_kmh.to_numpy(), v1)
        corr["factor"] = fac
        corr["daf_corrected"] = corr.daf_moving_load * fac
        corr["deviation_corrected"] = deviation_rate(
            corr.daf_corrected.to_numpy(), corr.daf_vbi.to_numpy()
        )
        corr["deviation_raw"] = deviation_rate(
            corr.daf_moving_load.to_numpy(), corr.daf_vbi.to_numpy()
        )
        tick("Fig. 18", t0)

        # Table 5, Fig. 19 -------------------------------------------------------------
        t0 = time.perf_counter()
        kvars = [
            scaled_train(train, primary_factor=k, name=f"k1 x {k:g}")
            for k in config.stiffness_factors
        ]
        sm = sweep_many(bridge, kvars, spp, "sprung_mass", ts_settings, ex)
        vb = sweep_many(bridge, kvars, spp, "vbi", ts_settings, ex)
        k2 = 48.0 * bridge.ei_nm2 / bridge.span_m**3
        stiff = pd.DataFrame(
            {
                "train": sm.train,
                "speed_kmh": sm.speed_kmh,
                "daf_sprung_mass": sm.daf,
                "daf_vbi": vb.daf.to_numpy(),
            }
        )
        kmap = {t.name: k for t, k in zip(kvars, config.stiffness_factors)}
        stiff.insert(1, "k1_factor", stiff.train.map(kmap))
        stiff.insert(
            2,
            "k1_MN_per_m_per_side",
            stiff.k1_factor * train.vehicles[0].primary_stiffness_n_per_m / 2e6,
        )
        stiff.insert(
            3, "k1_over_k2", stiff.k1_factor * train.vehicles[0].primary_stiffness_n_per_m / 2 / k2
        )
        stiff["deviation"] = deviation_rate(
            stiff.daf_sprung_mass.to_numpy(), stiff.daf_vbi.to_numpy()
        )
        tick("Table 5, Fig. 19", t0)

        # sensitivity to unstated assumptions -----------------------------------------
        t0 = time.perf_counter()
        sens = _sensitivity(config, bridge, train, v1, ml_settings, ts_settings, ex)
        tick("sensitivity", t0)
    finally:
        if own:
            ex.shutdown(wait=True)  # type: ignore[union-attr]

    claims = _claims(config, table3, es, avf, four, dev, mr_dev, corr, stiff, v1)
    assumptions = _assumptions(config, bridge, train)
    return PaperStudy(
        config=config,
        bridge=bridge,
        train=train,
        corrected=corrected,
        table3=table3,
        element_study=es,
        analytic_vs_fe=avf,
        histories=histories,
        four_models=four,
        deviation=dev,
        mass_ratios=mr_dev,
        stiffness=stiff,
        corrected_deviation=corr,
        sensitivity=sens,
        claims=claims,
        assumptions=assumptions,
        timings=timings,
    )


def _four_models(
    bridge: Bridge,
    trains: Sequence[Train],
    speeds: np.ndarray,
    ml: SolverSettings,
    ts: SolverSettings,
    ex: Executor,
) -> pd.DataFrame:
    frames = [
        sweep_many(bridge, trains, speeds, m, ml if m == "moving_load" else ts, ex) for m in MODELS4
    ]
    return pd.concat(frames, ignore_index=True)


def _deviation(four: pd.DataFrame) -> pd.DataFrame:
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


def _sensitivity(
    config: StudyConfig,
    bridge: Bridge,
    train: Train,
    v1: float,
    ml: SolverSettings,
    ts: SolverSettings,
    ex: Executor,
) -> pd.DataFrame:
    """How much the unstated assumptions move the key numbers (peak DAF near V_res,1, the
    moving-load deviation there, the peak acceleration)."""
    band = _grid(0.9 * v1, min(1.08 * v1, config.speed_to_kmh), 2.0)
    rows: list[dict[str, Any]] = []

    def peak(b: Bridge, t: Train, model: str, st: SolverSettings) -> tuple[float, float, float]:
        df = sweep_many(b, [t], band, model, st, ex)
        k = int(df.daf.to_numpy().argmax())
        return (
            float(df.daf.iloc[k]),
            float(df.speed_kmh.iloc[k]),
            float(df.max_acceleration_ms2.max()),
        )

    base_ml = peak(bridge, train, "moving_load", ml)
    base_vbi = peak(bridge, train, "vbi", ts)

    def add(
        name: str,
        value: str,
        model: str,
        res: tuple[float, float, float],
        ref: tuple[float, float, float],
    ) -> None:
        rows.append(
            {
                "assumption": name,
                "value": value,
                "model": model,
                "peak_daf": res[0],
                "speed_at_peak_kmh": res[1],
                "peak_acceleration_ms2": res[2],
                "change_daf_pct": 100 * (res[0] / ref[0] - 1),
                "change_acceleration_pct": 100 * (res[2] / ref[2] - 1),
            }
        )

    add(
        "baseline",
        f"{config.cars} cars, f1 {config.first_frequency_hz} Hz",
        "moving_load",
        base_ml,
        base_ml,
    )
    add(
        "baseline",
        f"{config.cars} cars, f1 {config.first_frequency_hz} Hz",
        "vbi",
        base_vbi,
        base_vbi,
    )
    t16 = get_train("CRH3", cars=16)
    add("number of cars", "16", "moving_load", peak(bridge, t16, "moving_load", ml), base_ml)
    add("number of cars", "16", "vbi", peak(bridge, t16, "vbi", ts), base_vbi)
    b489 = replace(
        bridge, mass_kg_per_m=bridge.mass_kg_per_m * (config.first_frequency_hz / 4.89) ** 2
    )
    add(
        "first frequency",
        "4.89 Hz (same EI, mass adjusted)",
        "moving_load",
        peak(b489, train, "moving_load", ml),
        base_ml,
    )
    add(
        "acceleration modes",
        "all 10 modes (no EN 1990 cut-off)",
        "moving_load",
        peak(bridge, train, "moving_load", replace(ml, acceleration_cutoff_hz=1e4)),
        base_ml,
    )
    add(
        "modes in time stepping",
        f"10 (instead of {config.n_modes_time_stepping})",
        "vbi",
        peak(bridge, train, "vbi", replace(ts, n_modes=10)),
        base_vbi,
    )
    add(
        "convective terms",
        "kept (moving mass)",
        "moving_mass",
        peak(bridge, train, "moving_mass", replace(ts, convective_terms=True)),
        peak(bridge, train, "moving_mass", ts),
    )
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------- claims
def _in_band(speeds: np.ndarray, v1: float, lo: float, hi: float) -> np.ndarray:
    return (speeds >= lo * v1 - 1e-9) & (speeds <= hi * v1 + 1e-9)


def _local_peaks(x: np.ndarray, y: np.ndarray, n: int = 3) -> list[float]:
    idx = [i for i in range(1, len(y) - 1) if y[i] >= y[i - 1] and y[i] >= y[i + 1]]
    idx.sort(key=lambda i: -y[i])
    return [float(x[i]) for i in idx[:n]]


def _claims(
    config: StudyConfig,
    table3: pd.DataFrame,
    es: pd.DataFrame,
    avf: pd.DataFrame,
    four: pd.DataFrame,
    dev: pd.DataFrame,
    mr: pd.DataFrame,
    corr: pd.DataFrame,
    stiff: pd.DataFrame,
    v1: float,
) -> pd.DataFrame:
    rows: list[dict[str, str]] = []

    def claim(ref: str, statement: str, computed: str, agree: bool | None, cause: str = "") -> None:
        rows.append(
            {
                "ref": ref,
                "paper": statement,
                "bridgecheck": computed,
                "verdict": "agree" if agree else ("partly" if agree is None else "disagree"),
                "likely cause": cause,
            }
        )

    base = dev[dev.train == dev.train.iloc[0]]
    s = base.speed_kmh.to_numpy()
    d_ml = base.dev_daf_moving_load.to_numpy()
    d_mm = base.dev_daf_moving_mass.to_numpy()
    d_sm = base.dev_daf_sprung_mass.to_numpy()

    ok3 = bool(table3.agree.all())
    claim(
        "Table 3",
        "resonance speeds " + ", ".join(f"{x:.2f}" for x in PAPER_TABLE3_KMH) + " km/h",
        ", ".join(f"{x:.2f}" for x in table3.bridgecheck_kmh) + " km/h (eq. (15), f1 = "
        f"{config.first_frequency_hz} Hz, L_V = 26.3 m)",
        ok3,
    )

    def _err(lm: str, h: float) -> float:
        sel = es[(es.load_model == lm) & np.isclose(es.element_size_m, h)]
        return float(sel.error_pct.abs().max()) if len(sel) else float("nan")

    sizes = sorted(set(es.element_size_m))
    nodal = [_err("nodal", h) for h in sizes]
    grows = all(b >= a for a, b in zip(nodal, nodal[1:]))
    claim(
        "§3.2, Fig. 5",
        "results degrade with element size; 4 m gives larger errors at some speeds, "
        "8 m larger still; 1 m is accurate",
        "max |error| against the exact modal solution, loads split to the nodes: "
        + ", ".join(f"{h:g} m {e:.2g} %" for h, e in zip(sizes, nodal))
        + "; with consistent (Hermite) load vectors: "
        + ", ".join(f"{h:g} m {_err('consistent', h):.2g} %" for h in sizes),
        grows and nodal[-1] > 1.0,
        "the paper's trend appears when point loads are split to the element's nodes (a common "
        "FE simplification, assumed to be the paper's); consistent load vectors converge much "
        "faster, so bridgecheck's FE default does not depend on the element size",
    )

    claim(
        "§3.2, Figs. 6-7",
        "analytical eq. (3) and FE moving-load results 'meet well', 50-350 km/h",
        f"max |FE − analytic| = {avf.difference_pct.abs().max():.2g} % of the peak midspan displacement",
        bool(avf.difference_pct.abs().max() < 0.5),
    )

    peaks = _local_peaks(s, base.daf_moving_load.to_numpy(), 50)
    top = peaks[0] if peaks else float("nan")
    near_res = abs(top - v1) / v1 < 0.03
    p3 = [p for p in peaks if abs(p - PAPER_TABLE3_KMH[2]) / PAPER_TABLE3_KMH[2] < 0.05]
    near_3 = bool(p3)
    peaks = [top] + p3[:1]
    claim(
        "§3.2",
        "a peak at 460 km/h (resonance) and a small peak at 150 km/h",
        f"highest moving-load DAF peak at {top:g} km/h"
        + (
            f"; local peak at {p3[0]:g} km/h (3rd order, eq. (15): 154.58)"
            if p3
            else "; no local peak within ±5 % of 154.58 km/h"
        ),
        near_res and near_3,
    )

    order = (
        (base.daf_moving_mass >= base.daf_sprung_mass)
        & (base.daf_sprung_mass >= base.daf_vbi)
        & (base.daf_vbi >= base.daf_moving_load)
    )
    frac = float(order.mean())
    pk = {m: float(base[f"daf_{m}"].max()) for m in MODELS4}
    claim(
        "§3.2, Fig. 8",
        "below 500 km/h basically moving mass > sprung mass > VBI > moving load",
        f"that order holds at {100 * frac:.0f} % of the speeds; peak DAF: moving mass "
        f"{pk['moving_mass']:.3f}, moving load {pk['moving_load']:.3f}, VBI {pk['vbi']:.3f}, "
        f"sprung mass {pk['sprung_mass']:.3f}",
        frac > 0.8,
        "in bridgecheck the sprung mass (ζ ≈ 25 % primary damping per axle) absorbs more than the "
        "VBI car, and the VBI car (soft secondary suspension) reduces the resonant peak below the "
        "moving-load value: the vehicle acts as a damper (cf. EN 1991-2 Δζ). The paper's VBI "
        "is a 3-D model with a different coupling scheme, not available to check",
    )

    below = float((d_ml < 0).mean())
    band = _in_band(s, v1, 0.90, 1.05)
    claim(
        "§3.2, Fig. 12; Concl. (2)",
        "moving-load deviation rate < 0 at all speeds (moving load "
        "under-estimates VBI), |D| > 5 % near the resonance speed",
        f"D < 0 at {100 * below:.0f} % of the speeds; min D = {100 * d_ml.min():.1f} %, "
        f"max D = {100 * d_ml.max():.1f} % (in 0.90-1.05·V_res,1: {100 * d_ml[band].min():.1f} … "
        f"{100 * d_ml[band].max():.1f} %)",
        below > 0.95 and np.abs(d_ml[band]).max() > 0.05,
        "see the ordering claim: here the VBI car damps the resonance, so the moving load "
        "over-estimates VBI at and above V_res,1 and under-estimates it slightly elsewhere",
    )

    out80 = ~_in_band(s, v1, 0.80, 1.20)
    claim(
        "§3.2, Fig. 12; Concl. (3)",
        "moving mass and sprung mass: |D| ≤ 5 % outside 80-120 % of V_res,1, 5-15 % near resonance",
        f"outside the band max |D|: moving mass {100 * np.abs(d_mm[out80]).max():.1f} %, sprung mass "
        f"{100 * np.abs(d_sm[out80]).max():.1f} %; inside: moving mass up to "
        f"{100 * np.abs(d_mm[~out80]).max():.1f} %, sprung mass {100 * np.abs(d_sm[~out80]).max():.1f} %",
        _both(
            np.abs(d_mm[out80]).max() <= ACCURACY_INDEX, np.abs(d_sm[out80]).max() <= ACCURACY_INDEX
        ),
        f"the moving-mass peak outside the band is at {s[out80][np.argmax(np.abs(d_mm[out80]))]:g} km/h: "
        "the added mass shifts the resonance to lower speeds, so its flank reaches below "
        "0.80·V_res,1; inside the band this gives large deviations of both signs",
    )

    acc = np.abs(
        base[["dev_acc_moving_load", "dev_acc_moving_mass", "dev_acc_sprung_mass"]].to_numpy()
    )
    claim(
        "§3.2, Fig. 13; Concl. (1)",
        "acceleration deviation rates of the three simplified models are relatively large",
        f"max |D_acc|: moving load {100 * acc[:, 0].max():.0f} %, moving mass {100 * acc[:, 1].max():.0f} %, "
        f"sprung mass {100 * acc[:, 2].max():.0f} %",
        bool(acc.max() > 0.10),
    )

    spread = {}
    for m in ("moving_load", "moving_mass", "sprung_mass"):
        mx = mr.groupby("train")[f"dev_daf_{m}"].apply(lambda x: float(np.abs(x).max()))
        spread[m] = (float(mx.min()), float(mx.max()))
    stable = (spread["moving_load"][1] - spread["moving_load"][0]) < min(
        spread["moving_mass"][1] - spread["moving_mass"][0],
        spread["sprung_mass"][1] - spread["sprung_mass"][0],
    )
    claim(
        "§3.3, Figs. 14-16; Concl. (3)-(4)",
        "over mass ratios 1/5-1/50 the moving-load deviation is "
        "stable, the moving-mass and sprung-mass deviations vary strongly",
        "range over mass ratios of max |D|: "
        + "; ".join(
            f"{m.replace('_', ' ')} {100 * a:.1f}-{100 * b:.1f} %" for m, (a, b) in spread.items()
        ),
        bool(stable),
        ""
        if stable
        else "the heavier the cars, the more the VBI suspension damps the resonance "
        "(and the more added mass detunes it), so the moving-load deviation grows with the mass "
        "ratio near V_res,1; the sprung-mass model follows VBI more closely here",
    )

    ml_mr = mr.copy()
    in_b = _in_band(ml_mr.speed_kmh.to_numpy(), v1, 0.90, 1.05)
    bad = np.abs(ml_mr.dev_daf_moving_load.to_numpy()) > ACCURACY_INDEX
    if bad.any():
        sb = ml_mr.speed_kmh.to_numpy()[bad]
        txt = (
            f"|D| > 5 % for speeds {sb.min():g}-{sb.max():g} km/h "
            f"({100 * sb.min() / v1:.0f}-{100 * sb.max() / v1:.0f} % of V_res,1)"
        )
    else:
        txt = "|D| ≤ 5 % at every speed and mass ratio"
    claim(
        "§3.3, Fig. 14",
        "moving load: |D| > 5 % within 410-470 km/h (90-105 % of V_res,1)",
        txt,
        bool(bad.any()) and bool((bad & in_b).sum() >= 0.5 * bad.sum()),
    )

    dc = corr.deviation_corrected.to_numpy()
    miss = corr[corr.deviation_corrected < 0]
    n_miss = len(miss)
    if n_miss:
        where = "; ".join(
            f"mass ratio {t}: {g.speed_kmh.min():.0f}-{g.speed_kmh.max():.0f} km/h "
            f"({100 * g.speed_kmh.min() / v1:.0f}-{100 * g.speed_kmh.max() / v1:.0f} % of V_res,1), "
            f"D down to {100 * g.deviation_corrected.min():.1f} %"
            for t, g in miss.groupby("train", sort=False)
        )
        cause = (
            "does not envelop VBI at " + where + ": the heavy cars lower the coupled "
            "frequency, so VBI peaks below 0.90·V_res,1 where only ×1.05 applies"
        )
    else:
        cause = (
            "it envelops VBI everywhere (conservative), with a larger margin than 5 % near "
            "resonance because this VBI damps the resonance more than the paper's"
        )
    claim(
        "§3.3, Fig. 18; Concl. (2)",
        "corrected moving load (×1.10 in 90-105 % V_res,1, ×1.05 "
        "elsewhere): every deviation rate positive (envelops VBI) and below 5 %",
        f"over all mass ratios and speeds: min D = {100 * dc.min():.1f} %, max D = {100 * dc.max():.1f} %; "
        f"not enveloped at {n_miss} of {len(dc)} points",
        (True if dc.max() <= ACCURACY_INDEX else None) if n_miss == 0 else False,
        cause,
    )

    sd = stiff.deviation.to_numpy()
    badk = np.abs(sd) > ACCURACY_INDEX
    if badk.any():
        sk = stiff.speed_kmh.to_numpy()[badk]
        ktxt = (
            f"|D| > 5 % for speeds {sk.min():g}-{sk.max():g} km/h "
            f"({100 * sk.min() / v1:.0f}-{100 * sk.max() / v1:.0f} % of V_res,1), max |D| {100 * np.abs(sd).max():.1f} %"
        )
    else:
        ktxt = f"|D| ≤ 5 % everywhere (max {100 * np.abs(sd).max():.1f} %)"
    claim(
        "§3.4, Fig. 19",
        "sprung mass vs VBI over k1 = k0/10 … 10·k0: |D| > 5 % within 370-500 km/h "
        "(80.4-119.6 % of V_res,1), good agreement elsewhere",
        ktxt,
        bool(badk.any())
        and bool(np.all(_in_band(stiff.speed_kmh.to_numpy()[badk], v1, 0.78, 1.25))),
        _stiffness_cause(stiff, v1),
    )
    return pd.DataFrame(rows)


def _both(a: bool, b: bool) -> bool | None:
    """agree when both hold, partly (None) when one does, disagree when neither."""
    return True if (a and b) else (None if (a or b) else False)


def _stiffness_cause(stiff: pd.DataFrame, v1: float) -> str:
    """Which stiffness conditions give the large deviations away from resonance."""
    far = ~_in_band(stiff.speed_kmh.to_numpy(), v1, 0.78, 1.25)
    bad = stiff[far & (np.abs(stiff.deviation.to_numpy()) > ACCURACY_INDEX)]
    if bad.empty:
        return ""
    ks = sorted(set(bad.k1_factor))
    return (
        "outside the resonance band the deviation exceeds 5 % only for k1 × "
        + ", ".join(f"{k:g}" for k in ks)
        + ": a very soft or very stiff primary spring moves "
        "the sprung-mass vehicle frequency into the speed range, where one spring per axle "
        "and the two-stage VBI suspension respond differently"
    )


def _assumptions(config: StudyConfig, bridge: Bridge, train: Train) -> pd.DataFrame:
    car = train.vehicles[0]
    rows = [
        (
            "number of cars",
            f"{config.cars}",
            "not stated; a CRH3C unit has 8 cars (16 in the sensitivity table)",
        ),
        (
            "first frequency",
            f"{config.first_frequency_hz} Hz",
            "§3.1 prints 4.89 Hz; Table 3 implies 4.898 Hz",
        ),
        (
            "bridge mass per metre",
            f"{bridge.mass_kg_per_m:,.0f} kg/m ({bridge.total_mass_kg / 1e3:,.0f} t per span)",
            "not stated; from f1 and EI. Gives the paper's mass ratio ≈ 1/21; its Table 4 vehicle range "
            "26.7-267 t would imply ≈ 1,335 t per span",
        ),
        (
            "damping",
            f"{100 * config.damping_ratio:g} % on every mode",
            "the paper states 2 %, not per mode",
        ),
        (
            "modes",
            f"{config.n_modes_moving_load} (moving load), {config.n_modes_time_stepping} (time-stepped models)",
            "not stated; displacement converged to < 0.2 % (tests)",
        ),
        (
            "acceleration frequency range",
            f"modes up to max(30 Hz, 1.5 f1, f3) = {bridge.acceleration_cutoff_hz():.1f} Hz",
            "not stated; EN 1990 A2.4.4.2.1 (sensitivity shown)",
        ),
        ("time step", "min(1 ms, 1/(20 f_max)) (Newmark average acceleration)", "not stated"),
        (
            "convective terms of eq. (4)",
            "dropped (as the paper)",
            "sensitivity shown for the moving mass",
        ),
        (
            "suspension values",
            f"per side × 2: k1 = {car.primary_stiffness_n_per_m / 1e6:g} MN/m per wheelset, "
            f"k2 = {car.secondary_stiffness_n_per_m / 1e6:g} MN/m per bogie",
            "Table 2 gives per-side values; planar model",
        ),
        (
            "sprung-mass parameters",
            f"M1 = wheelset {car.wheelset_mass_kg:g} kg, M2 = car/4 − M1 = "
            f"{car.total_mass_kg / 4 - car.wheelset_mass_kg:g} kg, k1, c1 of one wheelset",
            "paper §2.3 does not map Table 2 onto M1, M2",
        ),
        (
            "VBI model",
            "planar 10-DOF cars, monolithic coupling each step, no rail irregularity",
            "paper: 'space' (3-D) model, iteration between subsystems; irregularity not mentioned",
        ),
        (
            "axle load",
            f"car mass × g / 4 = {car.static_axle_load_n / 1e3:.3f} kN, g = 9.81 m/s²",
            "not stated",
        ),
        ("free vibration", "2 periods of f1 after the last axle leaves", "not stated"),
        (
            "mass-ratio study",
            "all car masses and inertias scaled; loads follow (m·g); bridge fixed",
            "Table 4",
        ),
        (
            "stiffness study",
            "primary stiffness of both sprung-mass and VBI scaled",
            "Table 5; k0 = k1/k2, k2 = 48EI/L³",
        ),
    ]
    return pd.DataFrame(rows, columns=["assumption", "value used", "note"])
