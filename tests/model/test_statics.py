"""Exact statics of continuous girders against an independent library (pycba) and closed forms.

pycba (ccaprani/pycba, AGPL) is a test-only dependency: it is imported here and nowhere in
bridgecheck. Its moments come from the exact element solution; its deflections integrate the
curvature on ``npts`` stations per span (1000 here), which limits their agreement to ~1e-6.
"""

import numpy as np
import pycba  # test-only dependency (AGPL): the [test] extra installs it
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.statics import GirderStatics, max_over_positions
from bridgecheck.model.train import Train
from bridgecheck.model.train_library import get_train

SPANS = [40.0, 56.0, 40.0]
EIS = [2.0e11, 2.6e11, 2.0e11]


def girder() -> Bridge:
    return Bridge.from_parameters(spans_m=SPANS, EI_Nm2=EIS, mass_kg_per_m=2.5e4)


def _pycba(loads: list[tuple[float, float]], spans=SPANS, eis=EIS, npts=1000):
    """pycba results (x, M, D) for point loads (position, load) along the whole girder."""
    edges = np.concatenate([[0.0], np.cumsum(spans)])
    lm = []
    for a, p in loads:
        k = min(int(np.searchsorted(edges, a, side="right")) - 1, len(spans) - 1)
        if 0.0 <= a <= edges[-1]:
            lm.append([k + 1, 2, p, a - edges[k]])
    restraints = [-1, 0] * (len(spans) + 1)
    ba = pycba.BeamAnalysis(list(spans), list(eis), restraints, lm)
    ba.analyze(npts=npts)
    r = ba.beam_results.results
    return np.asarray(r.x), np.asarray(r.M), np.asarray(r.D)


def test_influence_lines_equal_pycba():
    """Moment influence lines at span points and piers: 1e-9 of the largest ordinate (both
    exact); deflection influence lines: 1e-5 of the largest (pycba integrates curvature)."""
    b = girder()
    il = pycba.InfluenceLines(SPANS, EIS, [-1, 0] * 4)
    il.create_ils(step=0.5)
    for x in (12.0, 20.0, 40.0, 68.0, 96.0, 116.0):
        pos, eta = il.get_il(x, "M")
        ours = b.influence_moment(x, pos)
        assert np.max(np.abs(ours - eta)) < 1e-9 * np.max(np.abs(eta))
    for a in (10.0, 55.0, 90.0, 130.0):  # deflection line of one load = IL by Maxwell
        x, _, d = _pycba([(a, 1.0e6)])
        keep = np.r_[True, np.diff(x) > 0]
        ours = 1.0e6 * b.statics.influence_deflection(x[keep], [a])[0]
        # pycba deflections are upward positive
        assert np.max(np.abs(ours + d[keep])) < 1e-5 * np.max(np.abs(d))


@pytest.mark.parametrize("train_name", ["HSLM-A1", "HSLM-A5", "LM71-axles"])
def test_train_deflections_and_pier_moments_equal_pycba(train_name):
    """A train at several positions: deflections along the girder and pier moments equal
    pycba's (moments 1e-9; deflections 2e-5 of the peak: with tens of loads between its 2000
    stations per span pycba's curvature integration is good to ~1e-5). LM71-axles: the four
    250 kN axles 1.6 m apart of EN 1991-2 Fig. 6.1 (the distributed part is checked by the
    UDL closed form below)."""
    if train_name == "LM71-axles":
        t = Train.from_axles("LM71", [0.0, 1.6, 3.2, 4.8], [250e3] * 4)
    else:
        t = get_train(train_name)
    b = girder()
    for s in (30.0, 75.0, 130.0, 260.0):
        pos = s - t.positions_m
        if not np.any((pos >= 0) & (pos <= b.length_m)):
            continue
        x, m_ref, d_ref = _pycba(list(zip(pos, t.loads_n, strict=True)), npts=2000)
        keep = np.r_[True, np.diff(x) > 0]
        on = (pos >= 0) & (pos <= b.length_m)
        m = (b.statics.influence_moment(x[keep], pos[on]) * t.loads_n[on, None]).sum(axis=0)
        d = (b.statics.influence_deflection(x[keep], pos[on]) * t.loads_n[on, None]).sum(axis=0)
        assert np.max(np.abs(m - m_ref[keep])) < 1e-9 * np.max(np.abs(m_ref))
        assert np.max(np.abs(d + d_ref[keep])) < 2e-5 * np.max(np.abs(d_ref))
        piers = (b.statics.influence_moment(b.pier_x_m, pos[on]) * t.loads_n[on, None]).sum(0)
        for xp, mp in zip(b.pier_x_m, piers, strict=True):
            j = int(np.argmin(np.abs(x - xp)))
            assert mp == pytest.approx(m_ref[j], rel=1e-9, abs=1e-6)


def test_two_equal_spans_udl_closed_forms():
    """Two equal spans under a UDL q: pier moment −qL²/8; reaction-free deflection at the
    point of maximum 0.4215 L (propped cantilever) qL⁴/(185 EI) — printed digits."""
    L, ei, q = 30.0, 1.0e11, 80e3
    b = Bridge.from_parameters(spans_m=[L, L], EI_Nm2=ei, mass_kg_per_m=1e4)
    g, w = np.polynomial.legendre.leggauss(3)  # the moment influence line is cubic per span
    m = 0.0
    for lo in (0.0, L):
        a = lo + 0.5 * L * (g + 1)
        m += 0.5 * L * float(np.dot(w, b.influence_moment(L, a)))
    assert q * m == pytest.approx(-q * L**2 / 8, rel=1e-12)
    x = 0.4215 * L
    assert b.static_deflection_udl(x, q, 0.0, 2 * L) == pytest.approx(
        q * L**4 / (185 * ei), rel=2e-3
    )


def test_one_span_statics_equal_the_closed_forms():
    """A one-span GirderStatics and the single-span Bridge closed forms agree (1e-12)."""
    b = Bridge.from_parameters(span_m=32.0, EI_Nm2=3.9e11, mass_kg_per_m=3.8e4)
    gs = GirderStatics(np.array([32.0]), np.array([3.9e11]))
    a = np.linspace(-2.0, 34.0, 73)
    for x in (3.0, 16.0, 25.0):
        np.testing.assert_allclose(
            gs.influence_deflection(x, a)[:, 0],
            b.influence_deflection(x, a),
            rtol=1e-12,
            atol=1e-22,
        )
        np.testing.assert_allclose(
            gs.influence_moment(x, a)[:, 0], b.influence_moment(x, a), rtol=1e-12, atol=1e-12
        )


def test_train_maxima_bound_a_dense_scan():
    """The exact piecewise-cubic maximum over train positions is ≥ every value of a 5 cm scan,
    and a 0.1 mm scan around the position found does not exceed it (1e-10: round-off)."""
    b = girder()
    t = get_train("HSLM-A3")
    for x, kind in ((20.0, "deflection"), (68.0, "moment"), (40.0, "hogging")):
        st_ = b.statics
        infl = st_.influence_deflection if kind == "deflection" else st_.influence_moment
        sign = -1.0 if kind == "hogging" else 1.0
        best, where = max_over_positions(
            lambda a, f=infl, xx=x, sg=sign: sg * f(np.array([xx]), a),
            st_.breakpoints(x),
            t.positions_m,
            t.loads_n,
        )

        def scan(s, f=infl, xx=x, sg=sign):
            a = s[:, None] - t.positions_m[None, :]
            return sg * (f(np.array([xx]), a.ravel())[:, 0].reshape(a.shape) * t.loads_n).sum(1)

        coarse = scan(np.arange(0.0, t.length_m + b.length_m, 0.05))
        fine = scan(where[0] + np.linspace(-0.1, 0.1, 2001))
        assert best[0] >= coarse.max() * (1 - 1e-12)
        assert fine.max() <= best[0] * (1 + 1e-10)
        assert best[0] == pytest.approx(fine.max(), rel=1e-10)
    env = b.static_envelope(t, [20.0, 40.0, 68.0])
    assert env.hogging_nm[1] == pytest.approx(b.max_static_hogging(t, 40.0)[0], rel=1e-12)
    assert env.deflection_down_m[0] == pytest.approx(b.max_static_deflection(t, 20.0)[0], rel=1e-12)


spans_st = st.lists(st.floats(5.0, 80.0), min_size=2, max_size=6)


@settings(max_examples=30, deadline=None)
@given(spans_st, st.data())
def test_maxwell_reciprocity_and_linearity(spans, data):
    """w(x; load at a) = w(a; load at x) on any girder (1e-10 of the largest ordinate), and the
    response of two loads is the sum of each (superposition, 1e-12)."""
    ei = data.draw(st.lists(st.floats(1e10, 1e12), min_size=len(spans), max_size=len(spans)))
    gs = GirderStatics(np.array(spans), np.array(ei))
    pts = np.array(data.draw(st.lists(st.floats(0.0, sum(spans)), min_size=2, max_size=6)))
    w = gs.influence_deflection(pts, pts)  # (load, point)
    assert np.max(np.abs(w - w.T)) <= 1e-10 * np.max(np.abs(w)) + 1e-30
    two = gs.influence_deflection(pts, pts[:2]) * np.array([[2.0], [3.0]])
    both = 2.0 * gs.influence_deflection(pts, pts[:1]) + 3.0 * gs.influence_deflection(
        pts, pts[1:2]
    )
    np.testing.assert_allclose(two.sum(0), both[0], rtol=1e-12, atol=1e-24)
