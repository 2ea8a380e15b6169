"""The built-in packs as the architecture wants them: every rule declares what it checks, titles
carry no number the data can change, data files come from the one list of built-in documents,
no rule looks up another pack's rule, conversions go through bridgecheck.units."""

from __future__ import annotations

import io
import re
import tokenize
from pathlib import Path

import pytest

from bridgecheck.packs.en1990_a2 import PACK as EN1990
from bridgecheck.packs.en1991_2 import PACK as EN1991
from bridgecheck.packs.tb10621 import PACK as TB
from bridgecheck.packs.uic776_2 import PACK as UIC
from bridgecheck.rules.data import BUILTIN_DOCUMENTS
from bridgecheck.rules.engine import run_packs
from bridgecheck.rules.quantities import KNOWN_QUANTITIES
from bridgecheck.rules.registry import registry_from_packs
from bridgecheck.rules.testing import design_frame, make_context, pack_data, vbi_frame

PACKS = (EN1991, EN1990, UIC, TB)
SRC = Path(__file__).resolve().parents[2] / "src" / "bridgecheck"
RULES = [(pack, r) for pack in PACKS for r in pack.rules]


@pytest.mark.parametrize("pack, r", RULES, ids=[r.id for _, r in RULES])
def test_every_rule_declares_a_known_quantity(pack, r):
    assert r.quantity in KNOWN_QUANTITIES, r.id


def test_results_carry_the_quantity_of_their_rule():
    ctx = make_context(
        design=design_frame("T", [300.0, 350.0], [1.2, 1.4], [1.0, 2.0]),
        vbi=vbi_frame("T", [300.0, 350.0], [0.5, 0.8]),
        bridge_type="prestressed_concrete",
    )
    out = run_packs(registry_from_packs(PACKS).packs, ctx, pack_data(*PACKS))
    rules = {r.id: r for _, r in RULES}
    for res in out.results:
        assert res.quantity == rules[res.rule_id].quantity
        assert res.as_dict()["quantity"] == res.quantity


def _numbers(text: str) -> set[float]:
    """Stand-alone numbers of a text (not parts of clause numbers such as 6.4.6.2 or of names
    such as LM71)."""
    return {float(m) for m in re.findall(r"(?<![\w.])\d+(?:\.\d+)?(?![\w.])", text)}


def _flat(v):
    if isinstance(v, (list, tuple)):
        for x in v:
            yield from _flat(x)
    elif isinstance(v, (int, float)):
        yield float(v)


@pytest.mark.parametrize("pack, r", RULES, ids=[r.id for _, r in RULES])
def test_titles_embed_no_data_value(pack, r):
    """A National Annex may change every value: a title that prints one would contradict the
    check. The numbers belong in the result (capacity, note), built from the values used."""
    data = pack_data(*PACKS)
    values = {x for key in r.data for x in _flat(data.get(key).value)}
    values |= {x for key in r.data for x in _flat(data.get(key).si)}
    assert not (_numbers(r.title) & values), (r.id, r.title)


def test_data_files_come_from_the_builtin_document_list():
    for pack in PACKS:
        for doc, rel in pack.data_files.items():
            assert BUILTIN_DOCUMENTS[doc] == rel, (pack.name, doc)


def _py_files(*parts: str) -> list[Path]:
    return sorted(p for part in parts for p in (SRC / part).rglob("*.py"))


def test_no_rule_looks_up_another_packs_rule_or_guesses_from_titles():
    names = [p.name for p in PACKS]
    for f in _py_files("rules", "packs"):
        text = f.read_text(encoding="utf-8")
        own = next((n for n in names if f"/{n.replace('-', '_')}/" in f.as_posix()), None)
        for n in names:
            if n != own:
                assert not re.search(rf"[\"']{re.escape(n)}:", text), (f.name, n)
        assert not re.search(r"title\)?\.lower\(", text), f.name


def _number_tokens(path: Path) -> list[str]:
    toks = tokenize.generate_tokens(io.StringIO(path.read_text(encoding="utf-8")).readline)
    return [t.string for t in toks if t.type == tokenize.NUMBER]


@pytest.mark.parametrize(
    "path",
    [*_py_files("packs"), *_py_files("rules"), SRC / "model" / "train_library.py"],
    ids=lambda p: p.relative_to(SRC).as_posix(),
)
def test_unit_conversions_go_through_units(path):
    """No literal km/h ↔ m/s or kN ↔ N factor in code: bridgecheck.units / to_unit convert."""
    found = [t for t in _number_tokens(path) if t in ("3.6", "1e3", "1e-3", "0.001")]
    if path.name == "data.py":  # the unit table of the data loader defines "mm"
        found = [t for t in found if t != "1e-3"]
    assert not found, found
