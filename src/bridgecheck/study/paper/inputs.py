"""The inputs of the paper study: the paper's numbers, the bridge and the train, the settings.

Every value the paper gives is used as printed; every choice it does not state is a field of
:class:`StudyConfig`, with its value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from bridgecheck.analysis.corrected_model import CorrectedModel
from bridgecheck.analysis.resonance import resonance_speeds_kmh
from bridgecheck.errors import StandardDataError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.model.train_library import get_train
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.study.element_size import PAPER_ELEMENT_SIZES_M

__all__ = [
    "ACCURACY_INDEX",
    "MODELS4",
    "PAPER_MASS_RATIOS",
    "PAPER_STIFFNESS_FACTORS",
    "PAPER_TABLE3_KMH",
    "StudyConfig",
    "StudyInputs",
    "grid",
    "load_corrected_model",
    "mass_factor_for_ratio",
    "paper_bridge",
    "paper_train",
    "parametric_grid",
    "scaled_train",
    "study_inputs",
]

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


def grid(lo: float, hi: float, step: float) -> np.ndarray:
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
        [grid(lo, hi, config.coarse_step_kmh), grid(max(lo, a), b, config.fine_step_kmh)]
    )
    return np.unique(np.round(g, 6))


@dataclass(frozen=True)
class StudyInputs:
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


def study_inputs(config: StudyConfig) -> StudyInputs:
    bridge = paper_bridge(config)
    train = paper_train(config)
    if train.characteristic_length_m is None:
        raise StandardDataError(f"train {train.name!r} has no characteristic length (eq. (15))")
    d = float(train.characteristic_length_m)
    return StudyInputs(
        config=config,
        bridge=bridge,
        train=train,
        corrected=load_corrected_model(),
        characteristic_length_m=d,
        v_res_kmh=resonance_speeds_kmh(bridge.first_frequency_hz, d, len(PAPER_TABLE3_KMH)),
        modal=SolverSettings(n_modes=config.n_modes_moving_load),
        stepped=SolverSettings(n_modes=config.n_modes_time_stepping),
    )
