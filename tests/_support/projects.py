"""Small valid projects that the tests change one field at a time (mapping and TOML)."""

import copy
from typing import Any

BASE = {
    "bridge": {
        "name": "b",
        "span_m": 20.0,
        "E_Pa": 3.45e10,
        "I_m4": 0.80,
        "mass_kg_per_m": 17000.0,
        "damping_ratio": 0.01,
        "track": "ballasted",
    },
    "trains": [{"name": "HSLM-A1"}],
    "analysis": {
        "speeds_kmh": {"from": 200, "to": 220, "step": 10},
        "max_line_speed_kmh": 200,
        "model": "moving_load",
        "standards": ["EN1991-2", "EN1990-A2"],
    },
    "solver": {"serial": True},
}

PROJECT_TOML = """
[bridge]
span_m = 20.0
E_Pa = 3.45e10
I_m4 = 0.80
mass_kg_per_m = 17000.0
damping_ratio = 0.01
[[trains]]
name = "HSLM-A1"
[analysis]
speeds_kmh = { from = 200, to = 220, step = 10 }
max_line_speed_kmh = 200
model = "moving_load"
standards = ["EN1991-2", "EN1990-A2"]
[solver]
serial = true
"""


def variant(base: dict[str, Any] | None = None, **sections: dict[str, Any]) -> dict[str, Any]:
    """A deep copy of ``base`` (default :data:`BASE`) whose sections are updated key by key:
    ``variant(bridge={"type": "steel"}, analysis={"model": "vbi"})``."""
    m = copy.deepcopy(BASE if base is None else base)
    for name, keys in sections.items():
        m.setdefault(name, {}).update(keys)
    return m


#: The paper's 32 m box girder (Table 1) as a ``[bridge]`` table.
PAPER_GIRDER = {
    "span_m": 32.0,
    "E_Pa": 3.55e10,
    "I_m4": 11.092,
    "first_frequency_hz": 4.898,
    "damping_ratio": 0.02,
    "track": "ballasted",
}

#: A reduced paper case for the irregular-track VBI: the 32 m girder, a 2-car CRH3, 300–500 km/h
#: with the cross-check of order 1, and 3 samples of German low (2–120 m) at two speeds.
IRREGULAR_SPEEDS_KMH = [400.0, 440.0]
IRREGULAR_BASE = {
    "bridge": dict(PAPER_GIRDER),
    "trains": [{"name": "CRH3", "cars": 2}],
    "analysis": {
        "speeds_kmh": {"from": 300, "to": 500, "step": 20},
        "max_line_speed_kmh": 350,
        "cross_check": "vbi",
        "standards": ["EN1990-A2", "TB10621"],
    },
    "cross_check": {"step_kmh": 20, "orders": 1},
    "solver": {"serial": True},
    "irregularity": {
        "spectrum": "german-low",
        "wavelengths_m": [2, 120],
        "samples": 3,
        "seed": 5,
        "check_speeds": IRREGULAR_SPEEDS_KMH,
    },
}
