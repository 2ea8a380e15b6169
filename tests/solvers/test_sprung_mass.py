"""Sprung-mass model (paper §2.3, eq. (8)–(12)): defaults, overrides, vehicle outputs."""

from __future__ import annotations

import numpy as np
import pytest

from bridgecheck.errors import InputError
from bridgecheck.model.train import Train
from bridgecheck.solvers import sprung_mass
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.sprung_mass import SprungMassParameters

from _support.paper_case import crh3, paper_bridge


def test_defaults_from_vehicle():
    tr = crh3(1)
    sysm = sprung_mass.system(tr)
    # issue #3 defaults: M1 = wheelset 2200 kg, M2 = 58000/4 − 2200 = 12300 kg, k1 = 2·1.04 MN/m,
    # c1 = 2·40 kN s/m (exact arithmetic)
    assert np.all(sysm.wheel_mass_kg == 2200.0)
    assert np.all(sysm.m_uu[:, 0, 0] == 12300.0)
    assert np.all(sysm.k_uu[:, 0, 0] == 2.08e6)
    assert np.all(sysm.c_uu[:, 0, 0] == 8e4)


def test_overrides_and_validation():
    tr = crh3(1)
    sysm = sprung_mass.system(
        tr, SprungMassParameters(stiffness_n_per_m=[1e6, 2e6, 3e6, 4e6], sprung_kg=5000.0)
    )
    assert list(sysm.k_uu[:, 0, 0]) == [1e6, 2e6, 3e6, 4e6]
    assert np.all(sysm.m_uu[:, 0, 0] == 5000.0)
    assert np.all(sysm.wheel_mass_kg == 2200.0)  # not overridden → default
    with pytest.raises(InputError, match="stiffness_n_per_m"):
        sprung_mass.system(tr, SprungMassParameters(stiffness_n_per_m=-1.0))
    with pytest.raises(InputError, match="sprung_kg"):
        sprung_mass.system(tr, SprungMassParameters(sprung_kg=[1.0, 2.0]))
    # HSLM-like axle list without vehicle data: all four values must then be given
    bare = Train.from_axles("axles", [0.0, 3.0], 1.7e5)
    with pytest.raises(InputError, match="vehicles"):
        sprung_mass.system(bare)
    full = SprungMassParameters(
        unsprung_kg=2000.0, sprung_kg=15000.0, stiffness_n_per_m=2e6, damping_ns_per_m=5e4
    )
    assert sprung_mass.system(bare, full).n_units == 2


def test_vehicle_outputs_static_start_and_bounded():
    b, tr = paper_bridge(), crh3(1)
    r = sprung_mass.solve(b, tr, 250 / 3.6, SolverSettings(n_modes=5))
    F = r.vehicle.contact_force_n
    acc = r.vehicle.body_acceleration_m_s2
    assert F.shape == (r.time_s.size, 4) and acc.shape == (r.time_s.size, 4)
    # t = 0: everything in the static state (contact force = axle load, no acceleration)
    assert np.all(F[0] == tr.loads_n) and np.all(acc[0] == 0.0)
    # on this stiff bridge the dynamic contact force stays within ±20 % of the static load and the
    # sprung-mass acceleration below 1 m/s² (plausibility bounds, far from the 0.6 ΔP/P limit)
    assert np.max(np.abs(F / tr.loads_n - 1)) < 0.2
    assert np.max(np.abs(acc)) < 1.0
    assert 0 <= r.info["max_wheel_unloading_ratio"] < 0.2
