"""What a rule checks, named so that the core and the report never need a rule id.

A rule declares the quantity it checks (``@rule(..., quantity=DECK_ACCELERATION)``); the engine
copies it onto every :class:`~bridgecheck.rules.results.CheckResult`. The pipeline and the report
then ask for results by quantity — e.g. the deck-acceleration figure draws the capacity of every
result whose quantity is :data:`DECK_ACCELERATION`, whichever pack produced it. A third-party pack
may use any of these names or its own (lower-case words joined by ``_``); only the names below have
a meaning to the core and the report.

Each constant's comment gives the unit of ``demand``/``capacity`` a result of that quantity uses.
"""

from __future__ import annotations

import re

__all__ = [
    "CAR_BODY_ACCELERATION",
    "COMFORT_SPAN_FACTOR",
    "DAF",
    "DAMPING",
    "DECK_ACCELERATION",
    "DECK_DEFLECTION",
    "DYNAMIC_ANALYSIS_NEED",
    "DYNAMIC_FACTOR",
    "DYNAMIC_LOAD_EFFECT",
    "FIRST_FREQUENCY",
    "KNOWN_QUANTITIES",
    "QUANTITY_RE",
    "RIDE_INDEX",
    "SPEED_RANGE",
    "TRAIN_SELECTION",
    "WHEEL_UNLOADING",
    "is_quantity_name",
]

DECK_ACCELERATION = "deck_acceleration"  # peak vertical deck acceleration [m/s²]
DECK_DEFLECTION = "deck_deflection"  # vertical deflection [mm or m, see the result's unit]
DAF = "daf"  # dynamic amplification of a load effect, dynamic/static [-]
DYNAMIC_FACTOR = "dynamic_factor"  # code dynamic factor Φ, φ′dyn envelopes [-]
DYNAMIC_LOAD_EFFECT = "dynamic_load_effect"  # dynamic load effect against Φ·LM71 [kN·m]
FIRST_FREQUENCY = "first_frequency"  # first bending frequency n0 against code limits [Hz]
DAMPING = "damping"  # damping ratio against the code's lower bound [-]
DYNAMIC_ANALYSIS_NEED = "dynamic_analysis_need"  # whether a dynamic analysis is required [-]
CAR_BODY_ACCELERATION = "car_body_acceleration"  # vertical car-body acceleration b_v [m/s²]
WHEEL_UNLOADING = "wheel_unloading"  # wheel-load reduction ΔP/P [-]
RIDE_INDEX = "ride_index"  # Sperling ride index Wz [-]
SPEED_RANGE = "speed_range"  # checked speeds against the speeds the code requires [km/h]
TRAIN_SELECTION = "train_selection"  # the trains checked against the ones the code requires [-]
COMFORT_SPAN_FACTOR = "comfort_span_factor"  # factor on the L/δ comfort limits for the spans [-]

KNOWN_QUANTITIES: frozenset[str] = frozenset(
    {
        DECK_ACCELERATION,
        DECK_DEFLECTION,
        DAF,
        DYNAMIC_FACTOR,
        DYNAMIC_LOAD_EFFECT,
        FIRST_FREQUENCY,
        DAMPING,
        DYNAMIC_ANALYSIS_NEED,
        CAR_BODY_ACCELERATION,
        WHEEL_UNLOADING,
        RIDE_INDEX,
        SPEED_RANGE,
        TRAIN_SELECTION,
        COMFORT_SPAN_FACTOR,
    }
)

QUANTITY_RE = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")


def is_quantity_name(name: str) -> bool:
    """True for a well-formed quantity name (lower-case words joined by ``_``)."""
    return bool(QUANTITY_RE.match(name))
