"""The paper study runs end to end on a reduced grid and reproduces what must be exact."""

from dataclasses import replace

import numpy as np
import pytest

from bridgecheck.study.paper import (
    PAPER_TABLE3_KMH,
    StudyConfig,
    mass_factor_for_ratio,
    paper_bridge,
    paper_train,
    run_paper_study,
    scaled_train,
)


@pytest.fixture(scope="module")
def study():
    cfg = replace(
        StudyConfig.quick(),
        step_kmh=25.0,
        coarse_step_kmh=50.0,
        fine_step_kmh=20.0,
        mass_ratios=(1 / 5, 1 / 50),
        stiffness_factors=(1.0, 10.0),
        element_study_step_kmh=150.0,
        n_modes_time_stepping=2,
    )
    return run_paper_study(cfg, executor="serial")


def test_table3_exact(study):
    # eq. (15) with f1 = 4.898 Hz, L_V = 26.3 m reproduces Table 3 to the printed 2 decimals
    assert list(study.table3.bridgecheck_kmh) == list(PAPER_TABLE3_KMH)
    assert study.claims.iloc[0].verdict == "agree"


def test_analytic_matches_fe(study):
    # two independent discretisations of the moving-load model: they agree within 0.5 %
    assert study.analytic_vs_fe.difference_pct.abs().max() < 0.5


def test_mass_ratio_scaling():
    b, t = paper_bridge(), paper_train()
    for r in (1 / 5, 1 / 21.3, 1 / 50):
        tt = scaled_train(t, mass_factor_for_ratio(b, t, r))
        # one car / one span, exactly the asked ratio (float rounding only)
        assert tt.vehicles[0].total_mass_kg / b.total_mass_kg == pytest.approx(r, rel=1e-12)
        # loads follow the masses (m·g/4)
        np.testing.assert_allclose(tt.loads_n, tt.vehicles[0].static_axle_load_n)


def test_claims_cover_abstract_and_conclusions(study):
    refs = " ".join(study.claims.ref)
    for needle in (
        "Table 3",
        "Fig. 5",
        "Fig. 8",
        "Fig. 12",
        "Fig. 13",
        "Fig. 18",
        "Fig. 19",
        "Concl. (2)",
    ):
        assert needle in refs
    assert set(study.claims.verdict) <= {"agree", "partly", "disagree"}


def test_corrected_factors_applied(study):
    c = study.corrected_deviation
    v1 = PAPER_TABLE3_KMH[0]
    inside = (c.speed_kmh >= 0.9 * 463.74 - 1e-6) & (c.speed_kmh <= 1.05 * 463.74 + 1e-6)
    assert np.all(c.factor[inside] == 1.10) and np.all(c.factor[~inside] == 1.05)
    assert v1 == pytest.approx(463.74)


def test_report_renders(study, tmp_path):
    from bridgecheck.reporting.study import build_study_context, write_study_report

    ctx = build_study_context(study)
    assert all(svg.startswith("<svg") for svg in ctx["figs"].values())
    out = write_study_report(study, tmp_path / "study.html", fmt="html")
    html = out.read_text()
    for fig in ("Fig. 5", "Fig. 12", "Fig. 18", "Fig. 19"):
        assert fig in html
