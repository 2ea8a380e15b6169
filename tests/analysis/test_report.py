"""CheckReport displays well in Jupyter and as a DataFrame; user text stays text."""

from bridgecheck.analysis.report import CheckReport
from bridgecheck.rules.results import CheckResult, ClauseRef, Status


def _report():
    r1 = CheckResult.from_demand_capacity(
        rule_id="x:1",
        clause=ClauseRef("EN 1990", "2002", "A2.4.4.2.1"),
        title="deck <b>acc</b>",
        demand=1.0,
        capacity=3.5,
        unit="m/s2",
    )
    sub = CheckResult.not_applicable(
        rule_id="x:2.a", clause=ClauseRef("EN"), title="sub", reason="r"
    )
    r2 = CheckResult(
        rule_id="x:2",
        clause=ClauseRef("EN"),
        title="comp",
        status=Status.WARN,
        sub_results=(sub,),
        unverified=True,
    )

    class P:
        name = "<img src=x>"

    return CheckReport(
        project=P(), results=(r1, r2), sweeps=None, resonance=None, cross_check=None, governing=None
    )


def test_summary_frame_includes_sub_results():
    df = _report().summary()
    assert list(df.rule_id) == ["x:1", "x:2", "  x:2.a"]
    assert df.utilisation.iloc[0] == 1.0 / 3.5


def test_html_escapes_user_text():
    html = _report()._repr_html_()
    assert "<img src=x>" not in html and "&lt;img src=x&gt;" in html
    assert "deck &lt;b&gt;acc&lt;/b&gt;" in html
    assert "warn (unverified)" in html
    assert "WARN" in repr(_report())
