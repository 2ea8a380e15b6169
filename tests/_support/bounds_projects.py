"""Small projects with ``[bridge.bounds]`` for the bounds tests (mapping form), and the first
frequency of a simply supported beam written out by hand (independent of ``Bridge``)."""

import copy
import math

from _support.projects import variant

#: 20 m prestressed span, HSLM-A1, corrected moving load at nine speeds around V_res,1 = 324 km/h.
SMALL = variant(
    bridge={"type": "prestressed_concrete"},
    analysis={
        "speeds_kmh": {"from": 280, "to": 360, "step": 10},
        "max_line_speed_kmh": 300,
        "model": "corrected_moving_load",
    },
)
NOMINAL_EI = 3.45e10 * 0.80


def with_bounds(bounds=None, base=SMALL, **bridge):
    """A deep copy of ``base`` with ``[bridge.bounds] = bounds`` and other ``[bridge]`` keys."""
    m = copy.deepcopy(base)
    m["bridge"].update(bridge)
    if bounds is not None:
        m["bridge"]["bounds"] = bounds
    return m


def beam_f1_hz(span_m, ei_nm2, mass_kg_per_m):
    """f1 = (π/L)²·√(EI/m̄)/(2π) of a simply supported Euler–Bernoulli beam."""
    return (math.pi / span_m) ** 2 * math.sqrt(ei_nm2 / mass_kg_per_m) / (2 * math.pi)
