"""Engine: confidence tags flow into results; crashes and wrong returns become ERROR."""

from bridgecheck.packs.en1991_2 import PACK as EN
from bridgecheck.rules import RulePack, registry_from_packs, rule, run_packs
from bridgecheck.rules.results import CheckResult, ClauseRef, Status
from bridgecheck.rules.testing import make_context, pack_data, with_value

C = ClauseRef("EN 1991-2", "2003+AC:2010", "6.4.5.2")


@rule(id="t:phi", clause=C, title="reads Φ data", data=("en1991-2/dynamic_factor.phi3_max",))
def reads(ctx, p):
    return p.check(demand=1.0, capacity=p.value("dynamic_factor.phi3_max"), unit="-")


@rule(id="t:wrong", clause=C, title="returns junk")
def wrong(ctx, p):
    return 42


@rule(id="t:undeclared", clause=C, title="reads an undeclared key")
def undeclared(ctx, p):
    return p.check(demand=1.0, capacity=p.value("en1991-2/dynamic_factor.phi3_max"), unit="-")


@rule(id="t:boom", clause=C, title="raises")
def boom(ctx, p):
    raise RuntimeError("kaputt")


PACK = RulePack(
    name="t", title="test", rules=(boom, reads, wrong, undeclared), data_files=dict(EN.data_files)
)


def test_l_tag_marks_result_unverified_and_others_run():
    data = pack_data(PACK)
    out = run_packs(registry_from_packs([PACK]).packs, make_context(), data)
    by = {r.rule_id: r for r in out.results}
    assert [r.rule_id for r in out.results] == ["t:boom", "t:phi", "t:wrong", "t:undeclared"]
    assert by["t:boom"].status is Status.ERROR and "kaputt" in by["t:boom"].note
    assert "pack 't'" in by["t:boom"].note
    assert by["t:phi"].status is Status.PASS and by["t:phi"].confidence == "H"
    assert not by["t:phi"].unverified
    assert by["t:wrong"].status is Status.ERROR and "not a CheckResult" in by["t:wrong"].note
    assert (
        by["t:undeclared"].status is Status.ERROR and "did not declare" in by["t:undeclared"].note
    )
    assert [d.key for d in out.data_values] == ["en1991-2/dynamic_factor.phi3_max"]
    low = with_value(data, "en1991-2/dynamic_factor.phi3_max", 2.0, confidence="L")
    r = run_packs(registry_from_packs([PACK]).packs, make_context(), low).results[1]
    assert r.status is Status.PASS and r.confidence == "L" and r.unverified
    assert "Unverified" in r.note and "phi3_max" in r.note
    assert r.inputs["data:en1991-2/dynamic_factor.phi3_max"] == 2.0


def test_result_as_dict_is_plain():
    data = pack_data(PACK)
    res = run_packs(registry_from_packs([PACK]).packs, make_context(), data).results
    import json

    json.dumps([r.as_dict() for r in res])
    assert isinstance(res[0], CheckResult)
