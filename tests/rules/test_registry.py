"""Rule packs found through the 'bridgecheck.rulepacks' entry-point group: a fake third-party
distribution (dist-info + module under tmp_path), errors naming the distribution."""

import textwrap

import pytest

from bridgecheck.errors import InputError, RulePackError
from bridgecheck.rules.engine import run_packs
from bridgecheck.rules.registry import discover
from bridgecheck.rules.results import Status
from bridgecheck.rules.testing import make_context, pack_data

GOOD_PACK = """
from bridgecheck.rules.results import ClauseRef
from bridgecheck.rules import RulePack, rule

@rule(id="{name}:{rid}", clause=ClauseRef("Fake", "1", "1.1"), title="span limit")
def span_limit(ctx, p):
    return p.check(demand=ctx.bridge.span_m, capacity=100.0, unit="m")

@rule(id="{name}:crash", clause=ClauseRef("Fake", "1", "9.9"), title="crashes")
def crash(ctx, p):
    raise ZeroDivisionError("boom")

PACK = RulePack(name="{name}", title="fake", rules=(span_limit, crash), api_version={api})
"""


def install(
    tmp_path,
    monkeypatch,
    dist="fake_pack",
    mod=None,
    name="fakepack",
    rid="span",
    api=1,
    body=None,
    ep_name=None,
):
    # a module name unique per test: imported modules stay cached in sys.modules
    mod = mod or "fake_pack_" + "".join(c if c.isalnum() else "_" for c in tmp_path.name)
    (tmp_path / mod).mkdir(parents=True, exist_ok=True)
    (tmp_path / mod / "__init__.py").write_text(
        body if body is not None else GOOD_PACK.format(name=name, rid=rid, api=api)
    )
    di = tmp_path / f"{dist}-0.1.dist-info"
    di.mkdir(exist_ok=True)
    (di / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
    (di / "entry_points.txt").write_text(
        textwrap.dedent(f"""
        [bridgecheck.rulepacks]
        {ep_name or name} = {mod}:PACK
        """)
    )
    monkeypatch.syspath_prepend(str(tmp_path))


def test_fake_distribution_is_discovered(tmp_path, monkeypatch):
    install(tmp_path, monkeypatch)
    reg = discover()
    lp = next(p for p in reg.packs if p.pack.name == "fakepack")
    assert (lp.distribution, lp.version, lp.entry_point) == ("fake_pack", "0.1", "fakepack")
    assert {"en1991-2", "en1990-a2", "uic776-2", "tb10621"} <= set(reg.names())
    assert reg.names() == sorted(reg.names())  # deterministic order (ep name)
    assert reg.resolve(["FAKEPACK"])[0] is lp  # case/punctuation-insensitive


def test_crashing_rule_is_error_and_others_still_run(tmp_path, monkeypatch):
    install(tmp_path, monkeypatch)
    reg = discover()
    packs = reg.resolve(["fakepack", "EN1990-A2"])
    data = pack_data(*(p.pack for p in packs))
    out = run_packs(packs, make_context(), data)
    by = {r.rule_id: r for r in out.results}
    assert by["fakepack:crash"].status is Status.ERROR
    assert (
        "ZeroDivisionError" in by["fakepack:crash"].note and "fakepack" in by["fakepack:crash"].note
    )
    assert "fake_pack 0.1" in by["fakepack:crash"].note
    assert by["fakepack:span"].status is Status.PASS and by["fakepack:span"].utilisation == 0.32
    assert by["en1990-a2:A2.4.4.2.3"].status is Status.PASS  # other packs unaffected


def test_import_failure_names_distribution(tmp_path, monkeypatch):
    install(tmp_path, monkeypatch, body="import not_a_module_xyz\n")
    with pytest.raises(RulePackError, match=r"fake_pack\[fakepack\].*failed to import"):
        discover()


def test_unsupported_api_version(tmp_path, monkeypatch):
    install(tmp_path, monkeypatch, api=99)
    with pytest.raises(RulePackError, match=r"fake_pack\[fakepack\].*API version 99"):
        discover()


def test_not_a_pack(tmp_path, monkeypatch):
    install(tmp_path, monkeypatch, body="PACK = 42\n")
    with pytest.raises(RulePackError, match=r"fake_pack\[fakepack\].*not a bridgecheck"):
        discover()


def test_duplicate_rule_ids_name_both_distributions(tmp_path, monkeypatch):
    install(tmp_path / "a", monkeypatch, dist="fake_a", mod="fake_a_dup", name="dup")
    install(
        tmp_path / "b", monkeypatch, dist="fake_b", mod="fake_b_dup", name="dup", ep_name="dup2"
    )
    with pytest.raises(RulePackError) as e:
        discover()
    msg = str(e.value)
    assert "fake_a[dup]" in msg and "fake_b[dup2]" in msg and "rule ids" in msg


def test_duplicate_rule_id_inside_one_pack(tmp_path, monkeypatch):
    body = GOOD_PACK.format(name="fakepack", rid="span", api=1).replace(
        "rules=(span_limit, crash)", "rules=(span_limit, crash, span_limit)"
    )
    install(tmp_path, monkeypatch, body=body)
    with pytest.raises(
        RulePackError, match=r"fake_pack\[fakepack\].*duplicate rule id 'fakepack:span'"
    ):
        discover()


def test_pack_name_clash_with_builtin(tmp_path, monkeypatch):
    install(tmp_path, monkeypatch, name="en1991-2", rid="extra")
    with pytest.raises(
        RulePackError, match=r"fake_pack\[en1991-2\].*already provided by bridgecheck"
    ):
        discover()


def test_rule_id_must_carry_pack_prefix(tmp_path, monkeypatch):
    body = GOOD_PACK.format(name="fakepack", rid="span", api=1).replace(
        'id="fakepack:span"', 'id="other:span"'
    )
    install(tmp_path, monkeypatch, body=body)
    with pytest.raises(RulePackError, match="does not start with the pack name"):
        discover()


def test_unknown_pack_name_did_you_mean():
    with pytest.raises(InputError, match="did you mean 'EN1991-2'"):
        discover().resolve(["EN1991-3"])
    with pytest.raises(InputError, match="installed rule packs"):
        discover().resolve(["xyz"])
