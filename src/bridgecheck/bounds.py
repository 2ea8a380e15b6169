"""``bridgecheck.bounds``: mass, stiffness and damping bounds (EN 1991-2 6.4.6.3), the public
entry.

``envelope(project)`` runs every case of a project's ``[bridge.bounds]`` and returns the design
values of every case, train and speed as a pandas DataFrame; the governing case of each design
quantity is in ``DataFrame.attrs["governing"]`` (and ``governing_of(table)`` recomputes it from
the table alone)::

    import bridgecheck.bounds

    table = bridgecheck.bounds.envelope(bridgecheck.load_project("bridge.toml"))
    table.attrs["governing"]["max_acceleration_ms2"]
    # {'value': 2.08, 'case': 'lower-bound mass', 'train': 'CRH3', 'speed_kmh': 495.0,
    #  'levels': {'mass_kg_per_m': 'lower'}}

The implementation is :mod:`bridgecheck.analysis.bounds` (the cases and why they suffice) and
:mod:`bridgecheck.model.bounds` (the ``[bridge.bounds]`` keys); ``bridgecheck.check`` runs the
same cases with the rules and names the governing case of every check.
"""

from __future__ import annotations

from bridgecheck.analysis.bounds import (
    ENVELOPE_QUANTITIES,
    LEVELS,
    SUFFICIENCY,
    BoundsOutcome,
    Case,
    envelope,
    governing_of,
    plan_cases,
)
from bridgecheck.model.bounds import Bound, BridgeBounds

__all__ = [
    "ENVELOPE_QUANTITIES",
    "LEVELS",
    "SUFFICIENCY",
    "Bound",
    "BoundsOutcome",
    "BridgeBounds",
    "Case",
    "envelope",
    "governing_of",
    "plan_cases",
]
