"""Standards data: schema, units, provenance, NA overlays, and no orphan keys either way."""

import textwrap

import pytest

from bridgecheck.analysis import corrected_model as corrected
from bridgecheck.analysis import cross_check as crosscheck
from bridgecheck.errors import InputError, StandardDataError
from bridgecheck.model import bounds as mass_bounds
from bridgecheck.rules.data import apply_overlay, load_document, load_standards
from bridgecheck.rules.registry import discover
from bridgecheck.runtime.resources import standards_dir

BUILTIN = ("en1991-2", "en1990-a2", "uic776-2", "tb10621")


def _builtin_packs():
    return [lp for lp in discover().packs if lp.distribution == "bridgecheck"]


def test_every_declared_key_exists_and_every_key_is_used():
    packs = _builtin_packs()
    assert sorted(lp.pack.name for lp in packs) == sorted(BUILTIN)
    files = {}
    for lp in packs:
        files.update(lp.pack.data_paths())
    files["paper"] = standards_dir() / "paper/corrected_model.toml"
    data = load_standards(files)
    declared = {k for lp in packs for r in lp.pack.rules for k in r.data}
    declared |= set(corrected.DATA_KEYS.values()) | set(crosscheck.DATA_KEYS.values())
    declared |= set(mass_bounds.DATA_KEYS.values())  # read by [bridge.bounds] (ballast form)
    present = set(data.all_keys())
    assert declared - present == set(), "declared by a rule but missing in standards/"
    assert present - declared == set(), "orphan values in standards/ used by no rule"
    # every standards file of a built-in document is loaded (no forgotten file); trains/ and
    # irregularity/ have their own loaders (and tests: tests/model, tests/irregularity)
    own = ("trains", "irregularity")
    on_disk = {p.parent.name for p in standards_dir().glob("*/*.toml") if p.parent.name not in own}
    assert on_disk == set(files)


def test_every_value_has_unit_clause_source_and_tag():
    for f in standards_dir().glob("*/*.toml"):
        if f.parent.name in ("trains", "irregularity"):  # own loaders, own tests
            continue
        d = load_document(f)
        for v in d.values.values():
            assert v.confidence in ("H", "M", "L") and v.source and v.unit
            assert v.clause, v.key


def test_si_conversion_and_provenance():
    d = load_document(standards_dir() / "en1991-2/2003+AC-2010.toml")
    v = d.values["lm71.axle_load"]
    assert (v.value, v.unit, v.si, v.si_unit) == (250.0, "kN", 250e3, "N")
    assert d.values["flow_chart.speed_threshold"].si == pytest.approx(200 / 3.6)
    assert d.values["damping.prestressed_base"].si == pytest.approx(0.01)
    assert d.values["flow_chart.long_span"].unverified
    tb = load_document(standards_dir() / "tb10621/2014.toml")
    assert tb.values["car_body.vertical_acceleration"].confidence == "L"
    assert tb.values["zk_load.axle_load"].confidence == "M"


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(textwrap.dedent(text), encoding="utf-8")
    return p


GOOD = """
[document]
id = "demo"
document = "Demo"
schema = 1
source = "test"
[grp]
clause = "1.1"
na_overridable = ["a"]
a = { value = 3.5, unit = "m/s2", confidence = "H" }
b = { value = 2.0, unit = "mm", confidence = "L" }
"""


@pytest.mark.parametrize(
    "bad, match",
    [
        (GOOD.replace("schema = 1", "schema = 2"), "schema"),
        (GOOD.replace('unit = "mm"', 'unit = "furlong"'), "unknown unit"),
        (GOOD.replace(', confidence = "L"', ""), "confidence"),
        (GOOD.replace('confidence = "L"', 'confidence = "X"'), "confidence"),
        (GOOD.replace("value = 2.0", "value = true"), "boolean"),
        (GOOD.replace('na_overridable = ["a"]', 'na_overridable = ["zz"]'), "na_overridable"),
        (GOOD.replace("[document]", "[doc]"), "document"),
        (GOOD + "\nc = 5\n", "must be a table"),
        (GOOD.replace('source = "test"', ""), "no source"),
        ("not toml = = =", "not valid TOML"),
    ],
)
def test_schema_errors(tmp_path, bad, match):
    p = _write(tmp_path, "demo/x.toml", bad)
    with pytest.raises(StandardDataError, match=match):
        load_document(p)


def test_na_overlay_allowed_and_refused(tmp_path):
    base = _write(tmp_path, "demo/x.toml", GOOD)
    _write(
        tmp_path,
        "demo/na/zz.toml",
        """
        [document]
        base = "demo"
        national_annex = "ZZ"
        schema = 1
        source = "ZZ National Annex (test)"
        [grp]
        a = { value = 3.0, unit = "m/s2", confidence = "M" }
        """,
    )
    data = load_standards({"demo": base}, national_annex="zz")
    a = data.get("demo/grp.a")
    assert a.si == 3.0 and a.overridden_by.startswith("NA ZZ") and a.confidence == "M"
    assert data.get("demo/grp.b").si == pytest.approx(2e-3)
    bad = _write(
        tmp_path,
        "demo/na/yy.toml",
        """
        [document]
        base = "demo"
        schema = 1
        [grp]
        b = { value = 1.0, unit = "mm", confidence = "M" }
        """,
    )
    with pytest.raises(StandardDataError, match="may not be changed"):
        apply_overlay(load_document(base), bad)
    wrong_unit = _write(
        tmp_path,
        "demo/na/ww.toml",
        """
        [document]
        base = "demo"
        schema = 1
        [grp]
        a = { value = 1.0, unit = "mm", confidence = "M" }
        """,
    )
    with pytest.raises(StandardDataError, match="not compatible"):
        apply_overlay(load_document(base), wrong_unit)
    with pytest.raises(InputError, match="national_annex"):
        load_standards({"demo": base}, national_annex="nowhere")


def test_missing_key_message_names_file(tmp_path):
    base = _write(tmp_path, "demo/x.toml", GOOD)
    data = load_standards({"demo": base})
    with pytest.raises(StandardDataError, match=r"no value 'grp\.zz'"):
        data.get("demo/grp.zz")
    with pytest.raises(StandardDataError, match="no standards document"):
        data.get("other/grp.a")
