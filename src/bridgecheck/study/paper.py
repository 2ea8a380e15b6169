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
"""

from __future__ import annotations

import contextlib
import itertools
import math
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck.analysis.corrected_model import CorrectedModel
from bridgecheck.analysis.resonance import resonance_speeds_kmh
from bridgecheck.analysis.sweeps import sweep_many
from bridgecheck.errors import StandardDataError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.model.train_library import get_train
from bridgecheck.runtime.executors import use_executor
from bridgecheck.solvers import solve
from bridgecheck.solvers.base import SolverSettings, deviation_rate
from bridgecheck.study.element_size import (
    FE_LOAD_MODELS,
    PAPER_ELEMENT_SIZES_M,
    element_size_study,
)
from bridgecheck.units import GRAVITY_M_S2, kmh_to_ms, n_to_kn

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
    n = math.floor((hi - lo) / step + 1e-9)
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
@dataclass(frozen=True)
class _Inputs:
    """What every stage of the study shares: the paper's bridge and train, the corrected model,
    the resonance speeds (eq. (15)) and the solver settings of the two kinds of model."""

    config: StudyConfig
    bridge: Bridge
    train: Train
    corrected: CorrectedModel
    characteristic_length_m: float
    v_res_kmh: np.ndarray
    modal: SolverSettings  # exact modal moving load
    stepped: SolverSettings  # time-stepped models (moving mass, sprung mass, VBI)

    @property
    def v1(self) -> float:
        """First resonance speed V_res,1 [km/h]."""
        return float(self.v_res_kmh[0])

    def settings(self, model: str) -> SolverSettings:
        return self.modal if model == "moving_load" else self.stepped


def _study_inputs(config: StudyConfig) -> _Inputs:
    bridge = paper_bridge(config)
    train = paper_train(config)
    if train.characteristic_length_m is None:
        raise StandardDataError(f"train {train.name!r} has no characteristic length (eq. (15))")
    d = float(train.characteristic_length_m)
    return _Inputs(
        config=config,
        bridge=bridge,
        train=train,
        corrected=load_corrected_model(),
        characteristic_length_m=d,
        v_res_kmh=resonance_speeds_kmh(bridge.first_frequency_hz, d, len(PAPER_TABLE3_KMH)),
        modal=SolverSettings(n_modes=config.n_modes_moving_load),
        stepped=SolverSettings(n_modes=config.n_modes_time_stepping),
    )


class _Stages:
    """Times the study's stages and reports them through ``progress(stage, done, total)``."""

    TOTAL = 9

    def __init__(self, progress: Callable[[str, int, int], None] | None) -> None:
        self.progress = progress
        self.timings: dict[str, float] = {}

    @contextlib.contextmanager
    def stage(self, name: str) -> Iterator[None]:
        t0 = time.perf_counter()
        yield
        self.timings[name] = time.perf_counter() - t0
        if self.progress is not None:
            self.progress(name, len(self.timings), self.TOTAL)


def run_paper_study(
    config: StudyConfig = StudyConfig(),
    executor: Executor | str | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> PaperStudy:
    """Run the whole study. ``progress(stage, done, total)`` is called as stages complete.

    ``executor``: a :class:`concurrent.futures.Executor` (used, not shut down), ``"serial"``, or
    None → the local process pool (:func:`bridgecheck.runtime.executors.owned_pool`).
    """
    stages = _Stages(progress)
    with use_executor(executor) as ex:
        inp = _study_inputs(config)
        with stages.stage("Table 3"):
            table3 = resonance_table(inp)
        with stages.stage("Fig. 5"):
            es = element_size_comparison(inp)
        with stages.stage("Figs. 6-7"):
            avf = analytic_vs_fe(inp, ex)
            histories = analytic_vs_fe_histories(inp)
        with stages.stage("Figs. 8-9, 12-13"):
            four = _four_models(inp.bridge, [inp.train], _four_model_speeds(config), inp, ex)
            dev = _deviation(four)
        with stages.stage("Figs. 10-11"):
            histories.update(four_model_histories(inp))
        spp = parametric_grid(config, inp.v1)
        with stages.stage("Table 4, Figs. 14-17"):
            mr_dev = mass_ratio_study(inp, spp, ex)
        with stages.stage("Fig. 18"):
            corr = corrected_model_deviation(inp, mr_dev)
        with stages.stage("Table 5, Fig. 19"):
            stiff = stiffness_study(inp, spp, ex)
        with stages.stage("sensitivity"):
            sens = _sensitivity(inp, ex)
    claims = _claims(_ClaimInputs(inp, table3, es, avf, dev, mr_dev, corr, stiff))
    return PaperStudy(
        config=config,
        bridge=inp.bridge,
        train=inp.train,
        corrected=inp.corrected,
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
        assumptions=_assumptions(config, inp.bridge, inp.train),
        timings=stages.timings,
    )


# ---------------------------------------------------------------------------- stages
def resonance_table(inp: _Inputs) -> pd.DataFrame:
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


def element_size_comparison(inp: _Inputs) -> pd.DataFrame:
    """Paper Fig. 5: FE moving load for each element size, nodal and consistent load vectors."""
    cfg = inp.config
    speeds = _grid(cfg.speed_from_kmh, cfg.speed_to_kmh, cfg.element_study_step_kmh)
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


def analytic_vs_fe(inp: _Inputs, ex: Executor | str) -> pd.DataFrame:
    """Paper Fig. 6: max midspan displacement, exact modal solution against 1 m FE elements."""
    speeds = _grid(*_FIG6_SPEEDS_KMH)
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


def analytic_vs_fe_histories(inp: _Inputs) -> dict[str, pd.DataFrame]:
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


def _four_model_speeds(config: StudyConfig) -> np.ndarray:
    return _grid(config.speed_from_kmh, config.speed_to_kmh, config.step_kmh)


def four_model_histories(inp: _Inputs) -> dict[str, pd.DataFrame]:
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


def mass_ratio_study(inp: _Inputs, speeds: np.ndarray, ex: Executor | str) -> pd.DataFrame:
    """Paper Table 4, Figs. 14-17: the four models for each vehicle-to-bridge mass ratio (car
    masses scaled, bridge fixed) and their deviation rates against VBI (eq. (16))."""
    ratios = inp.config.mass_ratios
    variants = [
        scaled_train(
            inp.train, mass_factor_for_ratio(inp.bridge, inp.train, r), name=f"1/{round(1 / r)}"
        )
        for r in ratios
    ]
    mr_dev = _deviation(_four_models(inp.bridge, variants, speeds, inp, ex))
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


def corrected_model_deviation(inp: _Inputs, mr_dev: pd.DataFrame) -> pd.DataFrame:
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


def stiffness_study(inp: _Inputs, speeds: np.ndarray, ex: Executor | str) -> pd.DataFrame:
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


def _four_models(
    bridge: Bridge,
    trains: Sequence[Train],
    speeds: np.ndarray,
    inp: _Inputs,
    ex: Executor | str,
) -> pd.DataFrame:
    frames = [sweep_many(bridge, trains, speeds, m, inp.settings(m), ex) for m in MODELS4]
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


# ---------------------------------------------------------------------------- sensitivity
#: The sensitivity rows: a longer train (cars), the paper's printed f1 [Hz] (§3.1; Table 3
#: implies 4.898 Hz), the modes of the time-stepped models, and the speed band around V_res,1
#: (× V_res,1, step in km/h) where the peaks are taken.
_SENSITIVITY_CARS = 16
PAPER_PRINTED_F1_HZ = 4.89
_SENSITIVITY_MODES = 10
_SENSITIVITY_BAND = (0.9, 1.08, 2.0)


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


def _sensitivity(inp: _Inputs, ex: Executor | str) -> pd.DataFrame:
    """How much the unstated assumptions move the key numbers (peak DAF near V_res,1, the
    speed of that peak, the peak acceleration), each against the same model's baseline."""
    lo, hi, step = _SENSITIVITY_BAND
    band = _grid(lo * inp.v1, min(hi * inp.v1, inp.config.speed_to_kmh), step)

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


def _baseline(inp: _Inputs, model: str) -> _Variant:
    cfg = inp.config
    value = f"{cfg.cars} cars, f1 {cfg.first_frequency_hz} Hz"
    return _Variant("baseline", value, model, inp.bridge, inp.train, inp.settings(model))


def _sensitivity_variants(inp: _Inputs) -> list[_Variant]:
    cfg, b, t = inp.config, inp.bridge, inp.train
    longer = get_train(t.name, cars=_SENSITIVITY_CARS)
    printed_f1 = replace(
        b, mass_kg_per_m=b.mass_kg_per_m * (cfg.first_frequency_hz / PAPER_PRINTED_F1_HZ) ** 2
    )
    return [
        _baseline(inp, "moving_load"),
        _baseline(inp, "vbi"),
        _Variant("number of cars", f"{_SENSITIVITY_CARS}", "moving_load", b, longer, inp.modal),
        _Variant("number of cars", f"{_SENSITIVITY_CARS}", "vbi", b, longer, inp.stepped),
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


# ---------------------------------------------------------------------------- claims
@dataclass(frozen=True)
class _ClaimInputs:
    """The study's tables that the claims are checked against."""

    inp: _Inputs
    table3: pd.DataFrame
    es: pd.DataFrame
    avf: pd.DataFrame
    dev: pd.DataFrame
    mr: pd.DataFrame
    corr: pd.DataFrame
    stiff: pd.DataFrame

    @property
    def v1(self) -> float:
        return self.inp.v1

    @property
    def base(self) -> pd.DataFrame:
        """The deviation table of the paper's own train (the first one)."""
        return self.dev[self.dev.train == self.dev.train.iloc[0]]

    @property
    def speeds(self) -> np.ndarray:
        return self.base.speed_kmh.to_numpy()

    def base_deviation(self, model: str) -> np.ndarray:
        return self.base[f"dev_daf_{model}"].to_numpy()

    def corrected_band(self) -> tuple[float, float]:
        """The band of the corrected model's larger factor, × V_res,1 (paper §3.3)."""
        return self.inp.corrected.band_low, self.inp.corrected.band_high


@dataclass(frozen=True)
class _Claim:
    """A claim of the paper, what bridgecheck computes and the verdict (None: partly)."""

    ref: str
    paper: str
    bridgecheck: str
    agree: bool | None
    cause: str = ""

    def row(self) -> dict[str, str]:
        verdict = "agree" if self.agree else ("partly" if self.agree is None else "disagree")
        return {
            "ref": self.ref,
            "paper": self.paper,
            "bridgecheck": self.bridgecheck,
            "verdict": verdict,
            "likely cause": self.cause,
        }


def _claims(c: _ClaimInputs) -> pd.DataFrame:
    """Each claim of the paper's abstract and conclusions against the rerun, in paper order."""
    return pd.DataFrame([claim(c).row() for claim in _CLAIMS])


def _in_band(speeds: np.ndarray, v1: float, lo: float, hi: float) -> np.ndarray:
    return (speeds >= lo * v1 - 1e-9) & (speeds <= hi * v1 + 1e-9)


def _local_peaks(x: np.ndarray, y: np.ndarray, n: int = 3) -> list[float]:
    idx = [i for i in range(1, len(y) - 1) if y[i] >= y[i - 1] and y[i] >= y[i + 1]]
    idx.sort(key=lambda i: -y[i])
    return [float(x[i]) for i in idx[:n]]


def _pct_range(speeds: np.ndarray, v1: float) -> str:
    """``"a-b km/h (p-q % of V_res,1)"`` of the speeds' extent."""
    lo, hi = speeds.min(), speeds.max()
    return f"{lo:g}-{hi:g} km/h ({100 * lo / v1:.0f}-{100 * hi / v1:.0f} % of V_res,1)"


def _claim_table3(c: _ClaimInputs) -> _Claim:
    cfg = c.inp.config
    return _Claim(
        "Table 3",
        "resonance speeds " + ", ".join(f"{x:.2f}" for x in PAPER_TABLE3_KMH) + " km/h",
        ", ".join(f"{x:.2f}" for x in c.table3.bridgecheck_kmh) + " km/h (eq. (15), f1 = "
        f"{cfg.first_frequency_hz} Hz, L_V = {c.inp.characteristic_length_m:g} m)",
        bool(c.table3.agree.all()),
    )


def _claim_element_size(c: _ClaimInputs) -> _Claim:
    es = c.es

    def max_error(load_model: str, h: float) -> float:
        sel = es[(es.load_model == load_model) & np.isclose(es.element_size_m, h)]
        return float(sel.error_pct.abs().max()) if len(sel) else float("nan")

    sizes = sorted(set(es.element_size_m))
    nodal = [max_error("nodal", h) for h in sizes]
    grows = all(b >= a for a, b in itertools.pairwise(nodal))
    return _Claim(
        "§3.2, Fig. 5",
        "results degrade with element size; 4 m gives larger errors at some speeds, "
        "8 m larger still; 1 m is accurate",
        "max |error| against the exact modal solution, loads split to the nodes: "
        + ", ".join(f"{h:g} m {e:.2g} %" for h, e in zip(sizes, nodal, strict=True))
        + "; with consistent (Hermite) load vectors: "
        + ", ".join(f"{h:g} m {max_error('consistent', h):.2g} %" for h in sizes),
        grows and nodal[-1] > 1.0,
        "the paper's trend appears when point loads are split to the element's nodes (a common "
        "FE simplification, assumed to be the paper's); consistent load vectors converge much "
        "faster, so bridgecheck's FE default does not depend on the element size",
    )


def _claim_analytic_fe(c: _ClaimInputs) -> _Claim:
    worst = c.avf.difference_pct.abs().max()
    return _Claim(
        "§3.2, Figs. 6-7",
        "analytical eq. (3) and FE moving-load results 'meet well', 50-350 km/h",
        f"max |FE − analytic| = {worst:.2g} % of the peak midspan displacement",
        bool(worst < 0.5),
    )


def _claim_peaks(c: _ClaimInputs) -> _Claim:
    v1, third = c.v1, PAPER_TABLE3_KMH[2]
    peaks = _local_peaks(c.speeds, c.base.daf_moving_load.to_numpy(), 50)
    top = peaks[0] if peaks else float("nan")
    p3 = [p for p in peaks if abs(p - third) / third < 0.05]
    if p3:
        third_txt = f"; local peak at {p3[0]:g} km/h (3rd order, eq. (15): {third:.2f})"
    else:
        third_txt = f"; no local peak within ±5 % of {third:.2f} km/h"
    return _Claim(
        "§3.2",
        "a peak at 460 km/h (resonance) and a small peak at 150 km/h",
        f"highest moving-load DAF peak at {top:g} km/h" + third_txt,
        abs(top - v1) / v1 < 0.03 and bool(p3),
    )


def _claim_model_order(c: _ClaimInputs) -> _Claim:
    base = c.base
    order = (
        (base.daf_moving_mass >= base.daf_sprung_mass)
        & (base.daf_sprung_mass >= base.daf_vbi)
        & (base.daf_vbi >= base.daf_moving_load)
    )
    frac = float(order.mean())
    pk = {m: float(base[f"daf_{m}"].max()) for m in MODELS4}
    return _Claim(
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


def _claim_moving_load_deviation(c: _ClaimInputs) -> _Claim:
    d_ml = c.base_deviation("moving_load")
    below = float((d_ml < 0).mean())
    lo, hi = c.corrected_band()
    band = _in_band(c.speeds, c.v1, lo, hi)
    return _Claim(
        "§3.2, Fig. 12; Concl. (2)",
        "moving-load deviation rate < 0 at all speeds (moving load "
        "under-estimates VBI), |D| > 5 % near the resonance speed",
        f"D < 0 at {100 * below:.0f} % of the speeds; min D = {100 * d_ml.min():.1f} %, "
        f"max D = {100 * d_ml.max():.1f} % (in {lo:.2f}-{hi:.2f}·V_res,1: "
        f"{100 * d_ml[band].min():.1f} … {100 * d_ml[band].max():.1f} %)",
        below > 0.95 and np.abs(d_ml[band]).max() > 0.05,
        "see the ordering claim: here the VBI car damps the resonance, so the moving load "
        "over-estimates VBI at and above V_res,1 and under-estimates it slightly elsewhere",
    )


def _cross_check_band() -> tuple[float, float]:
    """The paper's band around V_res,1 where the simplified models deviate (§3.3), × V_res,1."""
    from bridgecheck.rules.data import builtin_value

    return (
        builtin_value("paper/cross_check.band_low").si,
        builtin_value("paper/cross_check.band_high").si,
    )


def _claim_mass_models_deviation(c: _ClaimInputs) -> _Claim:
    s, d_mm, d_sm = c.speeds, c.base_deviation("moving_mass"), c.base_deviation("sprung_mass")
    lo, hi = _cross_check_band()
    out = ~_in_band(s, c.v1, lo, hi)
    band_txt = f"{100 * lo:.0f}-{100 * hi:.0f} % of V_res,1"
    return _Claim(
        "§3.2, Fig. 12; Concl. (3)",
        f"moving mass and sprung mass: |D| ≤ 5 % outside {band_txt}, 5-15 % near resonance",
        f"outside the band max |D|: moving mass {100 * np.abs(d_mm[out]).max():.1f} %, "
        f"sprung mass {100 * np.abs(d_sm[out]).max():.1f} %; inside: moving mass up to "
        f"{100 * np.abs(d_mm[~out]).max():.1f} %, "
        f"sprung mass {100 * np.abs(d_sm[~out]).max():.1f} %",
        _both(np.abs(d_mm[out]).max() <= ACCURACY_INDEX, np.abs(d_sm[out]).max() <= ACCURACY_INDEX),
        "the moving-mass peak outside the band is at "
        f"{s[out][np.argmax(np.abs(d_mm[out]))]:g} km/h: the added mass shifts the resonance to "
        f"lower speeds, so its flank reaches below {lo:.2f}·V_res,1; inside the band this "
        "gives large deviations of both signs",
    )


def _claim_acceleration(c: _ClaimInputs) -> _Claim:
    cols = ["dev_acc_moving_load", "dev_acc_moving_mass", "dev_acc_sprung_mass"]
    acc = np.abs(c.base[cols].to_numpy())
    return _Claim(
        "§3.2, Fig. 13; Concl. (1)",
        "acceleration deviation rates of the three simplified models are relatively large",
        f"max |D_acc|: moving load {100 * acc[:, 0].max():.0f} %, "
        f"moving mass {100 * acc[:, 1].max():.0f} %, sprung mass {100 * acc[:, 2].max():.0f} %",
        bool(acc.max() > 0.10),
    )


def _claim_mass_ratio_stability(c: _ClaimInputs) -> _Claim:
    spread = {}
    for m in ("moving_load", "moving_mass", "sprung_mass"):
        mx = c.mr.groupby("train")[f"dev_daf_{m}"].apply(lambda x: float(np.abs(x).max()))
        spread[m] = (float(mx.min()), float(mx.max()))
    width = {m: b - a for m, (a, b) in spread.items()}
    stable = width["moving_load"] < min(width["moving_mass"], width["sprung_mass"])
    return _Claim(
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


def _claim_moving_load_band(c: _ClaimInputs) -> _Claim:
    speeds = c.mr.speed_kmh.to_numpy()
    lo, hi = c.corrected_band()
    in_b = _in_band(speeds, c.v1, lo, hi)
    bad = np.abs(c.mr.dev_daf_moving_load.to_numpy()) > ACCURACY_INDEX
    if bad.any():
        txt = f"|D| > 5 % for speeds {_pct_range(speeds[bad], c.v1)}"
    else:
        txt = "|D| ≤ 5 % at every speed and mass ratio"
    return _Claim(
        "§3.3, Fig. 14",
        f"moving load: |D| > 5 % within 410-470 km/h ({100 * lo:.0f}-{100 * hi:.0f} % of V_res,1)",
        txt,
        bool(bad.any()) and bool((bad & in_b).sum() >= 0.5 * bad.sum()),
    )


def _claim_corrected(c: _ClaimInputs) -> _Claim:
    dc = c.corr.deviation_corrected.to_numpy()
    miss = c.corr[c.corr.deviation_corrected < 0]
    cm = c.inp.corrected
    if len(miss):
        where = "; ".join(
            f"mass ratio {t}: {g.speed_kmh.min():.0f}-{g.speed_kmh.max():.0f} km/h "
            f"({100 * g.speed_kmh.min() / c.v1:.0f}-{100 * g.speed_kmh.max() / c.v1:.0f} % "
            f"of V_res,1), D down to {100 * g.deviation_corrected.min():.1f} %"
            for t, g in miss.groupby("train", sort=False)
        )
        cause = (
            "does not envelop VBI at " + where + ": the heavy cars lower the coupled "
            f"frequency, so VBI peaks below {cm.band_low:.2f}·V_res,1 where only "
            f"×{cm.factor_elsewhere:.2f} applies"
        )
    else:
        cause = (
            "it envelops VBI everywhere (conservative), with a larger margin than 5 % near "
            "resonance because this VBI damps the resonance more than the paper's"
        )
    return _Claim(
        "§3.3, Fig. 18; Concl. (2)",
        f"corrected moving load (×{cm.factor_in_band:.2f} in "
        f"{100 * cm.band_low:.0f}-{100 * cm.band_high:.0f} % V_res,1, "
        f"×{cm.factor_elsewhere:.2f} elsewhere): every deviation rate positive (envelops VBI) "
        "and below 5 %",
        f"over all mass ratios and speeds: min D = {100 * dc.min():.1f} %, "
        f"max D = {100 * dc.max():.1f} %; not enveloped at {len(miss)} of {len(dc)} points",
        (True if dc.max() <= ACCURACY_INDEX else None) if len(miss) == 0 else False,
        cause,
    )


def _claim_stiffness(c: _ClaimInputs) -> _Claim:
    stiff, v1 = c.stiff, c.v1
    sd = stiff.deviation.to_numpy()
    speeds = stiff.speed_kmh.to_numpy()
    badk = np.abs(sd) > ACCURACY_INDEX
    if badk.any():
        ktxt = (
            f"|D| > 5 % for speeds {_pct_range(speeds[badk], v1)}, "
            f"max |D| {100 * np.abs(sd).max():.1f} %"
        )
    else:
        ktxt = f"|D| ≤ 5 % everywhere (max {100 * np.abs(sd).max():.1f} %)"
    return _Claim(
        "§3.4, Fig. 19",
        "sprung mass vs VBI over k1 = k0/10 … 10·k0: |D| > 5 % within 370-500 km/h "
        "(80.4-119.6 % of V_res,1), good agreement elsewhere",
        ktxt,
        bool(badk.any()) and bool(np.all(_in_band(speeds[badk], v1, *_STIFFNESS_BAND))),
        _stiffness_cause(stiff, v1),
    )


#: Where bridgecheck accepts the paper's 370-500 km/h band of Fig. 19 (× V_res,1).
_STIFFNESS_BAND = (0.78, 1.25)

_CLAIMS: tuple[Callable[[_ClaimInputs], _Claim], ...] = (
    _claim_table3,
    _claim_element_size,
    _claim_analytic_fe,
    _claim_peaks,
    _claim_model_order,
    _claim_moving_load_deviation,
    _claim_mass_models_deviation,
    _claim_acceleration,
    _claim_mass_ratio_stability,
    _claim_moving_load_band,
    _claim_corrected,
    _claim_stiffness,
)


def _both(a: bool, b: bool) -> bool | None:
    """agree when both hold, partly (None) when one does, disagree when neither."""
    return True if (a and b) else (None if (a or b) else False)


def _stiffness_cause(stiff: pd.DataFrame, v1: float) -> str:
    """Which stiffness conditions give the large deviations away from resonance."""
    far = ~_in_band(stiff.speed_kmh.to_numpy(), v1, *_STIFFNESS_BAND)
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
            f"not stated; a CRH3C unit has 8 cars ({_SENSITIVITY_CARS} in the sensitivity table)",
        ),
        (
            "first frequency",
            f"{config.first_frequency_hz} Hz",
            f"§3.1 prints {PAPER_PRINTED_F1_HZ:g} Hz; Table 3 implies 4.898 Hz",
        ),
        (
            "bridge mass per metre",
            f"{bridge.mass_kg_per_m:,.0f} kg/m ({bridge.total_mass_kg / 1e3:,.0f} t per span)",
            (
                "not stated; from f1 and EI. Gives the paper's mass ratio ≈ 1/21; its Table 4 "
                "vehicle range 26.7-267 t would imply ≈ 1,335 t per span"
            ),
        ),
        (
            "damping",
            f"{100 * config.damping_ratio:g} % on every mode",
            "the paper states 2 %, not per mode",
        ),
        (
            "modes",
            (
                f"{config.n_modes_moving_load} (moving load), "
                f"{config.n_modes_time_stepping} (time-stepped models)"
            ),
            "not stated; displacement converged to < 0.2 % (tests)",
        ),
        (
            "acceleration frequency range",
            f"modes up to {_cutoff_rule()} = {bridge.acceleration_cutoff_hz():.1f} Hz",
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
            (
                f"per side × 2: k1 = {car.primary_stiffness_n_per_m / 1e6:g} MN/m per wheelset, "
                f"k2 = {car.secondary_stiffness_n_per_m / 1e6:g} MN/m per bogie"
            ),
            "Table 2 gives per-side values; planar model",
        ),
        (
            "sprung-mass parameters",
            (
                f"M1 = wheelset {car.wheelset_mass_kg:g} kg, M2 = car/4 − M1 = "
                f"{car.total_mass_kg / 4 - car.wheelset_mass_kg:g} kg, k1, c1 of one wheelset"
            ),
            "paper §2.3 does not map Table 2 onto M1, M2",
        ),
        (
            "VBI model",
            "planar 10-DOF cars, monolithic coupling each step, no rail irregularity",
            "paper: 'space' (3-D) model, iteration between subsystems; irregularity not mentioned",
        ),
        (
            "axle load",
            (
                f"car mass × g / 4 = {n_to_kn(car.static_axle_load_n):.3f} kN, "
                f"g = {GRAVITY_M_S2:g} m/s²"
            ),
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


def _cutoff_rule() -> str:
    """The EN 1990 A2.4.4.2.1 frequency range of deck acceleration, from the standards data:
    ``max(30 Hz, 1.5 f1, f3)``."""
    from bridgecheck.rules.data import builtin_value

    def value(name: str) -> float:
        return builtin_value(f"en1990-a2/deck_acceleration.{name}").si

    return (
        f"max({value('cutoff_min'):g} Hz, {value('cutoff_f1_factor'):g} f1, "
        f"f{value('cutoff_mode'):g})"
    )
