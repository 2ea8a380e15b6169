"""Mass, stiffness and damping bounds (EN 1991-2 6.4.6.3): the cases, the envelope and the
governing case of every check, against closed forms and against the nominal check."""

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import bridgecheck
from bridgecheck.analysis import bounds as B
from bridgecheck.analysis import pipeline
from bridgecheck.model.project import load_project, project_from_mapping
from bridgecheck.rules.quantities import DAMPING
from bridgecheck.rules.results import walk_results

from _support.bounds_projects import NOMINAL_EI, SMALL, beam_f1_hz, with_bounds

ROOT = Path(__file__).resolve().parents[2]
#: HSLM-A1 coach length D [m] (EN 1991-2 Table 6.3): its regular load spacing L_V.
HSLM_A1_D = 18.0
M0 = SMALL["bridge"]["mass_kg_per_m"]


def _numbers(r):
    """What a check decides: id, status and numbers, sub-results included (not the note)."""
    return [
        (x.rule_id, str(x.status), x.demand, x.capacity, x.utilisation)
        for x, _ in walk_results([r])
    ]


def _check(bounds=None, **bridge):
    return bridgecheck.check(project_from_mapping(with_bounds(bounds, **bridge)), executor="serial")


# ------------------------------------------------------------------------------ cases
def test_corners_take_the_lower_damping_only_and_one_at_a_time_needs_two_inputs():
    one = project_from_mapping(with_bounds({"mass_kg_per_m": [15000.0, 19000.0]}))
    names = [c.name for c in B.plan_cases(one, 10)]
    assert names == ["nominal", "lower-bound mass", "upper-bound mass"]
    three = project_from_mapping(
        with_bounds(
            {
                "mass_kg_per_m": [16000.0, 18000.0],
                "EI_Nm2": [2.7e10, 2.8e10],
                "damping_ratio": [0.008, 0.012],
            }
        )
    )
    cases = B.plan_cases(three, 10)
    kinds = [c.kind for c in cases]
    assert kinds.count("corner") == 4 and kinds.count("one-at-a-time") == 5
    corners = [c for c in cases if c.kind == "corner"]
    assert all(c.levels["damping_ratio"] == "lower" and c.damping_ratio == 0.008 for c in corners)
    assert not any(c.levels.get("damping_ratio") == "upper" for c in cases)
    assert {(c.mass_kg_per_m, c.ei_nm2) for c in corners} == {
        (m, e) for m in (16000.0, 18000.0) for e in (2.7e10, 2.8e10)
    }
    assert len({(c.mass_kg_per_m, c.ei_nm2, c.damping_ratio) for c in cases}) == len(cases)


def test_e_bounds_scale_with_the_second_moment_of_area():
    p = project_from_mapping(with_bounds({"E_Pa": [3.0e10, 3.6e10]}))
    lo = next(c for c in B.plan_cases(p, 10) if c.name == "lower-bound E")
    assert lo.ei_nm2 == 3.0e10 * 0.80 and lo.values == {"E_Pa": 3.0e10}


def test_interior_mass_puts_the_resonance_at_the_highest_speed_and_governs_acceleration():
    """Corners are not always enough: with m̄ in [13 000, 19 000] kg/m the lightest deck has
    V_res,1 of HSLM-A1 above 360 km/h. The interior mass that puts it at 360 km/h exactly
    (eq. (15) with f1 ∝ √(EI/m̄)) gives a larger deck acceleration than either corner (the peak
    at resonance goes as 1/m̄)."""
    rep = _check({"mass_kg_per_m": [13000.0, 19000.0]})
    interior = [c for c in rep.bounds.cases if c.kind == "interior"]
    assert len(interior) == 1 and interior[0].levels == {"mass_kg_per_m": "interior"}
    case = interior[0]
    f1 = beam_f1_hz(20.0, NOMINAL_EI, case.mass_kg_per_m)
    assert 3.6 * f1 * HSLM_A1_D == pytest.approx(360.0, rel=1e-12)
    assert "V_res,1 of HSLM-A1 at 360 km/h" in case.reason
    acc = rep.bounds.case_table.set_index("case")["max_acceleration_ms2"]
    assert acc[case.name] > acc["lower-bound mass"] and acc[case.name] > acc["upper-bound mass"]
    gov = rep.bounds.governing["max_acceleration_ms2"]
    assert gov["case"] == case.name and gov["levels"] == {"mass_kg_per_m": "interior"}
    deck = next(r for r in rep.results if r.rule_id == "en1990-a2:A2.4.4.2.1")
    assert deck.governing["case"] == case.name and "governed by mass = " in deck.note


def test_interior_stiffness_puts_the_resonance_at_the_lowest_speed_and_governs_deflection():
    """The softest deck of EI in [2.0, 3.0]·10¹⁰ N·m² has V_res,1 below 280 km/h; the EI that
    puts it at 280 km/h gives a larger deflection than the softest corner (peak ∝ 1/EI)."""
    rep = _check({"EI_Nm2": [2.0e10, 3.0e10]})
    case = next(c for c in rep.bounds.cases if c.kind == "interior")
    f1 = beam_f1_hz(20.0, case.ei_nm2, M0)
    assert 3.6 * f1 * HSLM_A1_D == pytest.approx(280.0, rel=1e-12)
    disp = rep.bounds.case_table.set_index("case")["max_displacement_mm"]
    assert disp[case.name] > disp["lower-bound EI"]
    assert rep.bounds.governing["max_displacement_mm"]["case"] == case.name


# ------------------------------------------------------------------------------ exactness
def test_bounds_equal_to_the_nominal_values_reproduce_the_nominal_check_exactly():
    plain = _check()
    same = _check(
        {
            "mass_kg_per_m": [M0, M0],
            "EI_Nm2": [NOMINAL_EI, NOMINAL_EI],
            "damping_ratio": [0.01, 0.01],
        }
    )
    assert [c.name for c in same.bounds.cases] == ["nominal"]
    ids = [r.rule_id for r in same.results]
    assert ids == [*(r.rule_id for r in plain.results[:1]), "bridgecheck:bounds", *ids[2:]]
    kept = [r for r in same.results if r.rule_id != "bridgecheck:bounds"]
    assert [_numbers(r) for r in kept] == [_numbers(r) for r in plain.results]  # bit for bit
    pd.testing.assert_frame_equal(same.sweeps, plain.sweeps, check_exact=True)
    pd.testing.assert_frame_equal(same.resonance, plain.resonance, check_exact=True)
    design = plain.sweeps[plain.sweeps["model"] == "corrected_moving_load"]
    env = same.bounds.envelope
    np.testing.assert_array_equal(env["daf"].to_numpy(), design["daf"].to_numpy())
    for col in ("max_daf", "max_acceleration_ms2", "max_displacement_mm"):
        assert same.governing[col].tolist() == plain.governing[col].tolist()


def test_a_case_at_the_nominal_values_is_the_nominal_bridge():
    """Without deduplication too: a corner whose bounds equal the nominal values runs the
    nominal bridge object itself, so its results cannot differ by round-off."""
    p = project_from_mapping(with_bounds({"mass_kg_per_m": [M0, M0]}))
    corner = B._corners(p.bridge, p.bounds)[0]
    assert corner.levels == {"mass_kg_per_m": "lower"}
    assert B.case_project(p, corner) is p


# ------------------------------------------------------------------------------ properties
_FACTORS = st.tuples(st.floats(0.75, 1.0), st.floats(1.0, 1.3))


@settings(max_examples=10)
@given(
    mass=_FACTORS,
    ei=st.one_of(st.none(), _FACTORS),
    zeta=st.one_of(st.none(), st.floats(0.3, 1.0)),
)
def test_the_envelope_is_never_below_any_case(mass, ei, zeta):
    bounds = {"mass_kg_per_m": [M0 * mass[0], M0 * mass[1]]}
    if ei is not None:
        bounds["EI_Nm2"] = [NOMINAL_EI * ei[0], NOMINAL_EI * ei[1]]
    if zeta is not None:
        bounds["damping_ratio"] = [0.01 * zeta, 0.012]
    project = project_from_mapping(with_bounds(bounds))
    runs = pipeline.run_cases(project, "serial")
    combined = B.combine(runs)
    out = combined.outcome
    env = out.envelope
    assert len(env) == sum(len(r.tables.design) for r in runs)
    for q, g in out.governing.items():
        assert g["value"] == env[q].max()
        for r in runs:
            assert g["value"] >= r.tables.design[q].max()
    for r in runs:
        g = r.tables.governing.set_index("train")
        for col in ("max_daf", "max_displacement_mm", "max_acceleration_ms2"):
            assert (combined.governing.set_index("train")[col] >= g[col]).all()
    # every check at its governing case is at least as severe as in any case
    per_case = [[*r.rules.method, *r.rules.packs.results] for r in runs]
    governed = [*combined.method[:-1], *combined.packs]
    for k, g in enumerate(governed):
        if g.quantity == DAMPING:
            continue  # evaluated at the least damping (its own test)
        for rs in per_case:
            assert B._rank(g) >= B._rank(rs[k])


def test_the_damping_check_is_evaluated_at_the_least_damping():
    rep = _check({"damping_ratio": [0.005, 0.02]}, type="steel")
    r = next(x for x in rep.results if x.quantity == DAMPING)
    assert r.demand == 0.005 and r.governing["case"] == "lower-bound damping"
    assert "least damping" in r.note


# ------------------------------------------------------------------------------ resonance
def test_resonance_speeds_of_every_case_follow_eq15_with_the_case_frequency():
    rep = _check({"mass_kg_per_m": [14000.0, 19000.0], "EI_Nm2": [2.5e10, 3.0e10]})
    res = rep.bounds.resonance
    assert set(res["case"]) == {c.name for c in rep.bounds.cases}
    for case in rep.bounds.cases:
        f1 = beam_f1_hz(20.0, case.ei_nm2, case.mass_kg_per_m)
        sub = res[res["case"] == case.name]
        np.testing.assert_allclose(sub["frequency_hz"], f1, rtol=1e-12)
        np.testing.assert_allclose(
            sub["speed_kmh"], 3.6 * f1 * HSLM_A1_D / sub["order"], rtol=1e-12
        )  # paper eq. (15): V_res,i = f1·L_V/i
        row = rep.bounds.case_table.set_index("case").loc[case.name]
        assert row["first_frequency_hz"] == pytest.approx(f1, rel=1e-12)


# ------------------------------------------------------------------------------ the paper's girder
@pytest.fixture(scope="module")
def crh3_pm10(tmp_path_factory):
    """examples/crh3_32m.toml (mass from its f1 = 4.898 Hz) with ±10 % mass bounds."""
    example = ROOT / "examples" / "crh3_32m.toml"
    m0 = load_project(example).bridge.mass_kg_per_m
    text = example.read_text(encoding="utf-8")
    text += f"\n[bridge.bounds]\nmass_kg_per_m = [{0.9 * m0!r}, {1.1 * m0!r}]\n"
    path = tmp_path_factory.mktemp("crh3") / "crh3_bounds.toml"
    path.write_text(text, encoding="utf-8")
    project = load_project(path)
    plain = bridgecheck.check(load_project(example), executor="serial")
    return m0, bridgecheck.check(project, executor="serial"), plain


def test_the_paper_girder_with_10_percent_mass_bounds_names_its_governing_case(crh3_pm10):
    _, rep, plain = crh3_pm10
    assert [c.name for c in rep.bounds.cases] == ["nominal", "lower-bound mass", "upper-bound mass"]
    deck = next(r for r in rep.results if r.rule_id == "en1990-a2:A2.4.4.2.1")
    assert deck.governing["case"] == "lower-bound mass"
    assert "governed by lower-bound mass at " in deck.note
    i = rep.results.index(deck)
    assert rep.bounds.governing_case(i) == {"mass_kg_per_m": "lower"}
    nominal_deck = next(r for r in plain.results if r.rule_id == deck.rule_id)
    # at resonance the peak acceleration goes as 1/m̄ (same scaled speed v/f1, modal solution):
    # the 1 km/h grid samples the two peaks at slightly different v/f1 (measured 0.02 %)
    assert deck.demand / nominal_deck.demand == pytest.approx(1 / 0.9, rel=2e-3)
    # the DAF depends on v/f1 only: every case has the same peak up to that sampling
    dafs = rep.bounds.case_table["max_daf"]
    assert dafs.max() / dafs.min() == pytest.approx(1.0, abs=1e-3)
    frequency = next(r for r in rep.results if r.rule_id == "en1991-2:6.4.4-fig6.10")
    assert frequency.governing["case"] == "lower-bound mass"  # highest n0, nearest the upper limit
    tb_frequency = next(r for r in rep.results if r.rule_id == "tb10621:frequency")
    assert tb_frequency.governing["case"] == "upper-bound mass"  # lowest n0 against a lower limit


def test_the_paper_girder_runs_vbi_for_every_case_and_the_histories_of_the_governing_one(crh3_pm10):
    _, rep, _ = crh3_pm10
    cc = rep.bounds.cross_check
    assert set(cc["case"]) == {c.name for c in rep.bounds.cases}
    for case in rep.bounds.cases:  # the VBI speeds follow each case's first resonance
        f1 = beam_f1_hz(32.0, case.ei_nm2, case.mass_kg_per_m)
        v1 = 3.6 * f1 * 26.3  # the paper's 26.3 m car
        sub = cc[(cc["case"] == case.name) & (cc["order"] == 1)]
        assert sub["speed_kmh"].min() >= 0.8 * v1 - 1.0 and sub["speed_kmh"].max() <= 1.2 * v1 + 1
    gov = rep.governing.iloc[0]
    assert any(gov["daf_case"] in label for label in rep.histories)
    assert all(
        "vbi" in set(rep.bounds.sweeps[rep.bounds.sweeps["case"] == c.name]["model"])
        for c in rep.bounds.cases
    )


def test_envelope_api_matches_the_check(crh3_pm10):
    _, rep, _ = crh3_pm10
    table = bridgecheck.bounds.envelope(rep.project)
    cols = ["mass_kg_per_m", "case", "train", "speed_kmh", *B.ENVELOPE_QUANTITIES]
    assert list(table.columns[: len(cols)]) == cols
    pd.testing.assert_frame_equal(table, rep.bounds.envelope, check_exact=True)
    assert table.attrs["governing"] == B.governing_of(table, rep.bounds.cases)
    acc = table.attrs["governing"]["max_acceleration_ms2"]
    assert acc["case"] == "lower-bound mass" and acc["levels"] == {"mass_kg_per_m": "lower"}
    assert not math.isnan(acc["speed_kmh"])


# ------------------------------------------------------------------------------ cost
def test_the_bounds_multiply_the_sweeps_by_the_number_of_cases(monkeypatch):
    """The work is the nominal work once per case and nothing more: every sweep call of the
    nominal check is made once per case (timings are in benchmarks/bench_bounds.py)."""
    calls = []
    real = pipeline._sweep

    def counting(bridge, trains, speeds, model, *a):
        calls.append((model, len(speeds)))
        return real(bridge, trains, speeds, model, *a)

    monkeypatch.setattr(pipeline, "_sweep", counting)
    _check()
    nominal = list(calls)
    calls.clear()
    rep = _check({"mass_kg_per_m": [15000.0, 19000.0], "EI_Nm2": [2.6e10, 2.9e10]})
    n = len(rep.bounds.cases)
    assert n == 9
    assert sorted(calls) == sorted(nominal * n)
