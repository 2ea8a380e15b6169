"""Bridge model against closed forms it did not produce."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.errors import InputError
from bridgecheck.model.bridge import AccelerationCutoff, Bridge
from bridgecheck.model.train import Train

from _support.standards_copy import changed_standards

PAPER = dict(span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898, damping_ratio=0.02)


def paper_bridge() -> Bridge:
    return Bridge.from_parameters(**PAPER)


def test_mass_from_frequency_round_trips():
    b = paper_bridge()
    # m = EI (π/L)^4 / ω1² — hand value 38 622.5 kg/m (EI = 3.93766e11 N m²)
    assert b.ei_nm2 == pytest.approx(3.55e10 * 11.092, rel=1e-15)
    assert b.mass_kg_per_m == pytest.approx(
        3.93766e11 * (math.pi / 32) ** 4 / (2 * math.pi * 4.898) ** 2, rel=1e-12
    )
    assert b.first_frequency_hz == pytest.approx(
        4.898, rel=1e-12
    )  # round trip, float rounding only


def test_modal_frequencies_scale_with_n_squared():
    b = paper_bridge()
    f = b.frequencies_hz(5)
    # uniform SS beam: f_n = n² f1 exactly (closed form (nπ/L)²√(EI/m))
    np.testing.assert_allclose(f, 4.898 * np.arange(1, 6) ** 2, rtol=1e-12)


def test_acceleration_cutoff_en1990_a2():
    b = paper_bridge()
    # max(30, 1.5·4.898, 9·4.898 = 44.082) = 44.082 Hz → modes 1..3
    assert b.acceleration_cutoff_hz() == pytest.approx(44.082, rel=1e-12)
    assert b.modes_below(b.acceleration_cutoff_hz()) == 3


def test_midspan_point_load_is_pl3_over_48ei():
    b = paper_bridge()
    P = 142_245.0
    assert b.static_deflection(16.0, [16.0], [P]) == pytest.approx(
        P * 32**3 / (48 * b.ei_nm2), rel=1e-13
    )


def test_quarter_point_load_closed_form():
    b = paper_bridge()
    # load at a = L/4 deflection at midspan: P b x (L²−b²−x²)/(6EIL), x = L/2 ≤ a? no: x > a,
    # mirrored formula → 11 P L³ / (768 EI)
    assert b.static_deflection(16.0, [8.0], [1.0]) == pytest.approx(
        11 * 32**3 / (768 * b.ei_nm2), rel=1e-13
    )


def test_maxwell_reciprocity():
    b = paper_bridge()
    xs = np.linspace(0.5, 31.5, 9)
    for x in xs:
        for a in xs:
            assert b.influence_deflection(x, [a])[0] == pytest.approx(
                b.influence_deflection(a, [x])[0], rel=1e-12
            )


def test_udl_full_span_is_5ql4_over_384ei():
    b = paper_bridge()
    q = 80e3
    assert b.static_deflection_udl(16.0, q, 0.0, 32.0) == pytest.approx(
        5 * q * 32**4 / (384 * b.ei_nm2), rel=1e-12
    )
    # partial loads add up (Gauss rule exact on each cubic piece)
    parts = b.static_deflection_udl(16.0, q, 0, 10) + b.static_deflection_udl(16.0, q, 10, 32)
    assert parts == pytest.approx(5 * q * 32**4 / (384 * b.ei_nm2), rel=1e-12)


def test_loads_off_span_do_nothing():
    b = paper_bridge()
    assert b.static_deflection(16.0, [-1.0, 33.0], [1e5, 1e5]) == 0.0


def test_max_static_deflection_single_axle_is_central():
    b = paper_bridge()
    t = Train.from_axles("one", [0.0], 1e5)
    val, pos = b.max_static_deflection(t)
    assert val == pytest.approx(1e5 * 32**3 / (48 * b.ei_nm2), rel=1e-12)
    assert pos == pytest.approx(16.0, abs=1e-9)


def test_max_static_deflection_matches_dense_search():
    b = paper_bridge()
    t = Train.from_axles("pair", [0.0, 2.5, 18.0, 20.5], 1e5)
    val, _ = b.max_static_deflection(t)
    s = np.linspace(0, 60, 600001)
    dense = max(b.static_deflection(16.0, x - t.positions_m, t.loads_n) for x in s[::50])
    # exact search must be ≥ any sampled value and within sampling error (0.005 m step)
    assert val >= dense - 1e-15
    assert val == pytest.approx(dense, rel=1e-6)


def test_max_static_moment_single_load():
    b = paper_bridge()
    t = Train.from_axles("one", [0.0], 1e5)
    assert b.max_static_moment(t)[0] == pytest.approx(1e5 * 32 / 4, rel=1e-12)


@pytest.mark.parametrize(
    "kw,field",
    [
        (dict(PAPER, span_m=-32.0), "bridge.span_m"),
        (dict(PAPER, span_m=32000.0), "bridge.span_m"),
        (dict(PAPER, E_Pa=35500.0), "bridge.E_Pa"),
        (dict(PAPER, damping_ratio=2.0), "bridge.damping_ratio"),
        (dict(PAPER, damping_ratio=0.5), "bridge.damping_ratio"),
        (dict(PAPER, first_frequency_hz=float("nan")), "bridge.first_frequency_hz"),
        (dict(PAPER, mass_kg_per_m=10000.0), "bridge.mass_kg_per_m"),
        ({k: x for k, x in PAPER.items() if k != "I_m4"}, "bridge.I_m4"),
        ({k: x for k, x in PAPER.items() if k != "first_frequency_hz"}, "bridge.mass_kg_per_m"),
        (dict(PAPER, EI_Nm2=1e11), "bridge.EI_Nm2"),
    ],
)
def test_bad_bridge_inputs_name_the_field(kw, field):
    with pytest.raises(InputError) as e:
        Bridge.from_parameters(**kw)
    assert e.value.field == field


def test_consistent_mass_and_frequency_accepted():
    b = paper_bridge()
    b2 = Bridge.from_parameters(**PAPER, mass_kg_per_m=b.mass_kg_per_m * 1.005)
    assert b2.mass_kg_per_m == pytest.approx(b.mass_kg_per_m * 1.005)


axle_lists = st.lists(
    st.tuples(st.floats(0.5, 30.0), st.floats(1e3, 3e5)),
    min_size=1,
    max_size=12,
    unique_by=lambda t: round(t[0], 3),
)


@settings(max_examples=60)
@given(axles=axle_lists, scale=st.floats(0.01, 100.0))
def test_static_deflection_is_linear_in_loads(axles, scale):
    b = paper_bridge()
    pos = np.sort([a for a, _ in axles])
    loads = np.array([w for _, w in axles])
    y1 = b.static_deflection(16.0, pos, loads)
    y2 = b.static_deflection(16.0, pos, scale * loads)
    # linear elastic statics: exact up to float rounding (rel 1e-12)
    assert y2 == pytest.approx(scale * y1, rel=1e-12)


@settings(max_examples=60)
@given(
    gaps=st.lists(st.floats(0.5, 20.0), min_size=0, max_size=10),
    loads=st.lists(st.floats(1e3, 3e5), min_size=11, max_size=11),
)
def test_max_static_deflection_unchanged_when_train_mirrored(gaps, loads):
    b = paper_bridge()
    pos = np.concatenate([[0.0], np.cumsum(gaps)])
    t = Train.from_axles("t", pos, loads[: len(pos)])
    # symmetric span: running the train backwards mirrors the response history → same maximum
    assert b.max_static_deflection(t.mirrored())[0] == pytest.approx(
        b.max_static_deflection(t)[0], rel=1e-10
    )


def _piecewise_polyfit_max(b: Bridge, t: Train, x: float, what: str) -> float:
    """The search the vectorised one replaced (kept as its oracle): per piece between the
    positions where an axle enters, passes x or leaves, fit the response through 4 (or 2)
    nodes with np.polyfit, take np.roots of the derivative, evaluate the exact response."""
    infl = b.influence_deflection if what == "deflection" else b.influence_moment
    deg = 3 if what == "deflection" else 1
    p, loads = t.positions_m, t.loads_n

    def response(s: np.ndarray) -> np.ndarray:
        a = s[:, None] - p[None, :]
        return (infl(x, a.ravel()).reshape(a.shape) * loads[None, :]).sum(axis=1)

    breaks = np.unique(np.concatenate([p, p + x, p + b.span_m]))
    nodes = np.linspace(0.0, 1.0, deg + 1)
    best = 0.0
    for s0, s1 in itertools.pairwise(breaks):
        if s1 - s0 <= 1e-12:
            continue
        coef = np.polyfit(nodes, response(s0 + (s1 - s0) * nodes), deg)
        cands = [0.0, 1.0]
        if deg > 1:
            cands += [r.real for r in np.roots(np.polyder(coef)) if abs(r.imag) < 1e-12]
        u = np.array([c for c in cands if 0.0 <= c <= 1.0])
        best = max(best, float(response(s0 + (s1 - s0) * u).max()))
    return best


@pytest.mark.parametrize("name", ["HSLM-A1", "HSLM-A6", "HSLM-A10", "CRH3"])
@pytest.mark.parametrize("frac", [0.5, 1 / 3, 0.1])
def test_static_maxima_of_the_code_trains_equal_the_piecewise_search(name, frac):
    from bridgecheck.model.train_library import get_train

    b, t = paper_bridge(), get_train(name)
    x = frac * b.span_m
    assert b.max_static_deflection(t, x)[0] == pytest.approx(
        _piecewise_polyfit_max(b, t, x, "deflection"), rel=1e-12
    )
    assert b.max_static_moment(t, x)[0] == pytest.approx(
        _piecewise_polyfit_max(b, t, x, "moment"), rel=1e-12
    )


@settings(max_examples=40, deadline=None)
@given(
    gaps=st.lists(st.floats(0.3, 25.0), min_size=0, max_size=12),
    loads=st.lists(st.floats(1e3, 3e5), min_size=13, max_size=13),
    x_frac=st.floats(0.05, 0.95),
    span=st.floats(5.0, 60.0),
)
def test_single_span_static_maxima_equal_the_piecewise_search_and_bound_a_scan(
    gaps, loads, x_frac, span
):
    """Exact maxima over train positions on one span (vectorised over the pieces) against the
    per-piece polyfit search it replaced (1e-12: both are exact up to round-off) and a dense
    scan of positions: never above the exact maximum, and below it by at most one scan step's
    change (the response is Lipschitz in the train position; its maximum can sit at a kink,
    where an axle enters or passes x, so the scan's error is of first order)."""
    b = Bridge.from_parameters(span_m=span, EI_Nm2=4e11, mass_kg_per_m=2e4, damping_ratio=0.01)
    pos = np.concatenate([[0.0], np.cumsum(gaps)])
    t = Train.from_axles("t", pos, loads[: len(pos)])
    x = x_frac * span
    scan = np.linspace(0.0, span + pos[-1], 4001)
    for what, exact_max in (
        ("deflection", b.max_static_deflection(t, x)),
        ("moment", b.max_static_moment(t, x)),
    ):
        val, s_at = exact_max
        assert val == pytest.approx(_piecewise_polyfit_max(b, t, x, what), rel=1e-12)
        infl = b.influence_deflection if what == "deflection" else b.influence_moment
        dense = (infl(x, scan[:, None] - pos[None, :]) * np.asarray(t.loads_n)).sum(axis=1)
        assert dense.max() <= val * (1 + 1e-12)
        assert dense.max() >= val - np.abs(np.diff(dense)).max()
        at = (infl(x, np.array([s_at]) - pos) * np.asarray(t.loads_n)).sum()
        assert at == pytest.approx(val, rel=1e-12)  # the position reported gives the value


def test_acceleration_cutoff_rule_reads_the_en1990_data():
    # the rule's numbers come from standards/en1990-a2 (A2.4.4.2.1(4)P): 30 Hz, 1.5·f1, f3
    rule = AccelerationCutoff.from_data()
    assert (rule.minimum_hz, rule.f1_factor, rule.mode) == (30.0, 1.5, 3)
    assert rule.formula() == "max(30 Hz, 1.5·f₁, f₃)"
    assert "A2.4.4.2.1" in rule.clause


@pytest.mark.parametrize(
    ("key", "value", "expected_hz", "formula"),
    [
        # f3 = 44.082 Hz governs the paper's span; a 60 Hz floor takes over (hand values)
        ("en1990-a2/deck_acceleration.cutoff_min", 60.0, 60.0, "max(60 Hz, 1.5·f₁, f₃)"),
        # 10·f1 = 48.98 Hz > f3
        ("en1990-a2/deck_acceleration.cutoff_f1_factor", 10.0, 48.98, "max(30 Hz, 10·f₁, f₃)"),
        # f4 = 16·f1 = 78.368 Hz
        ("en1990-a2/deck_acceleration.cutoff_mode", 4, 78.368, "max(30 Hz, 1.5·f₁, f₄)"),
    ],
)
def test_acceleration_cutoff_follows_a_changed_standards_file(
    tmp_path, key, value, expected_hz, formula
):
    with changed_standards(tmp_path, {key: value}):
        b = paper_bridge()
        assert b.acceleration_cutoff_hz() == pytest.approx(expected_hz, rel=1e-12)
        assert AccelerationCutoff.from_data().formula() == formula
    assert paper_bridge().acceleration_cutoff_hz() == pytest.approx(44.082, rel=1e-12)


@settings(max_examples=50, deadline=None)
@given(
    f1=st.floats(min_value=0.5, max_value=40.0),
    minimum=st.floats(min_value=1.0, max_value=200.0),
    factor=st.floats(min_value=1.0, max_value=5.0),
    mode=st.integers(min_value=1, max_value=6),
)
def test_acceleration_cutoff_is_the_largest_of_its_three_terms(f1, minimum, factor, mode):
    b = Bridge.from_parameters(span_m=20.0, EI_Nm2=5e10, first_frequency_hz=f1)
    c = AccelerationCutoff(minimum, factor, mode).of(b)
    terms = (minimum, factor * f1, mode**2 * f1)  # f_n = n² f1 for the uniform beam
    assert c == pytest.approx(max(terms), rel=1e-12)
    assert all(c >= t * (1 - 1e-12) for t in terms)
