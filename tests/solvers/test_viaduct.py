"""Viaducts of simple spans: each deck is the single span; the vehicle builds up over spans."""

import numpy as np
import pytest

from bridgecheck.model.bridge import Bridge
from bridgecheck.solvers import moving_load as ml
from bridgecheck.solvers import moving_load_segments as mls
from bridgecheck.solvers import solve
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.viaduct import body_acceleration_against_spans

from _support.paper_case import crh3, paper_bridge


def viaduct(n: int) -> Bridge:
    b = paper_bridge()
    return Bridge.from_parameters(
        spans_m=[32.0] * n,
        EI_Nm2=b.ei_nm2,
        mass_kg_per_m=b.mass_kg_per_m,
        continuity="simple",
    )


def test_every_deck_of_a_viaduct_is_the_single_span():
    """Moving loads (exact solution): the history of span k at its midspan is the single span's
    delayed by k·L/v (1e-10 of the peak: both exact), and every span's maxima equal the single
    span's (1e-6: the maxima searches of the two engines refine differently)."""
    one, four = paper_bridge(), viaduct(4)
    t = crh3(3)
    v = 250 / 3.6
    single = ml.solve(one, t, v, SolverSettings(keep_histories=False))
    r = solve(four, t, v, settings=SolverSettings(keep_histories=False))
    assert r.piers == ()  # simple spans carry no hogging moment
    for s in r.spans:
        assert s.point_max_displacement_m[4] == pytest.approx(single.max_displacement_m, rel=1e-6)
        assert s.static_displacement_m == pytest.approx(single.static_displacement_m, rel=1e-9)
    model = mls.girder_model(four, SolverSettings())
    ts = np.linspace(0.0, 4.0, 2001)
    t_free = 2 / one.first_frequency_hz
    w4 = mls.evaluate(model, t, v, t_free, ts + 3 * 32.0 / v, np.array([3 * 32.0 + 16.0]))[0]
    w1 = ml.evaluate_history(one, t, v, ts, [16.0])[0]
    assert np.max(np.abs(w4 - w1)) < 1e-10 * np.max(np.abs(w1))


def test_sprung_mass_runs_over_the_viaduct_carrying_the_vehicle_state():
    """Sprung mass over 3 decks in one run: the decks respond like the single span within 1 %
    (the carried vehicle oscillation changes the contact forces a little) and the car-body
    acceleration on the viaduct exceeds the single-span value (it builds up)."""
    t = crh3(2)
    v = 2.07 * 32.0  # v = f_v L: the suspension is excited once per span
    st_ = SolverSettings(keep_histories=False, envelopes=True)
    one = solve(paper_bridge(), t, v, "sprung_mass", st_)
    three = solve(viaduct(3), t, v, "sprung_mass", st_)
    for s in three.spans:
        assert s.max_displacement_m == pytest.approx(one.spans[0].max_displacement_m, rel=1e-2)
    body1 = np.max(one.info["max_body_acceleration_m_s2"])
    body3 = np.max(three.info["max_body_acceleration_m_s2"])
    assert body3 > body1


@pytest.mark.slow
def test_car_body_acceleration_converges_with_the_number_of_spans():
    """Car-body maximum against the number of spans at v = f_v L (CRH3, f_v = 2.07 Hz, 32 m):
    it grows from one span and converges (change from 8 to 16 spans < 1e-3 relative), while the
    deck maxima do not change (independent decks; 1e-9)."""
    st = body_acceleration_against_spans(
        paper_bridge(n_modes=3), crh3(2), 2.07 * 32.0, "sprung_mass", counts=(1, 2, 4, 8, 16)
    )
    a = np.array(st.max_body_acceleration_m_s2)
    assert a[-1] > 1.1 * a[0]
    assert st.last_change < 1e-3
    assert abs(a[2] - a[1]) > abs(a[-1] - a[-2])
    d = np.array(st.max_deck_displacement_m)
    np.testing.assert_allclose(d, d[0], rtol=1e-9)
