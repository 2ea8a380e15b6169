"""The assumptions of the rerun that the paper does not state, with the values used."""

from __future__ import annotations

import pandas as pd

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.study.paper.inputs import StudyConfig
from bridgecheck.study.paper.sensitivity import PAPER_PRINTED_F1_HZ, SENSITIVITY_CARS
from bridgecheck.units import GRAVITY_M_S2, n_to_kn

__all__ = ["assumptions_table"]


def assumptions_table(config: StudyConfig, bridge: Bridge, train: Train) -> pd.DataFrame:
    car = train.vehicles[0]
    rows = [
        (
            "number of cars",
            f"{config.cars}",
            f"not stated; a CRH3C unit has 8 cars ({SENSITIVITY_CARS} in the sensitivity table)",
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
