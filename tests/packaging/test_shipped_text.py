"""Shipped text points only to things that ship: no paths outside the repository, no notes of
the development machine, no issue numbers, and every ``[Key]`` citation defined in
docs/sources.md.

Shipped = src/, standards/, templates/, docs/, examples/ and README.md (what a user of a clone, an
sdist or a wheel reads, directly or through CLI output and reports). Each file is one case, so a
failure names the file, the line and what was found.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SHIPPED_DIRS = ("src", "standards", "templates", "docs", "examples")
SOURCES = ROOT / "docs" / "sources.md"

#: What shipped text must not contain, with the reason shown on failure.
FORBIDDEN: tuple[tuple[re.Pattern[str], str], ...] = (
    (re.compile(r"\.\.[/\\]shared"), "a path outside the repository"),
    (re.compile(r"(?<![\w.])/(?:work|home|root)/"), "an absolute path of a machine"),
    (re.compile(r"design-codes\.md|peers-and-data\.md"), "a development note that does not ship"),
    (re.compile(r"architecture guide", re.I), "a development note that does not ship"),
    (re.compile(r"\bissues?\s*#?\d+", re.I), "an issue number"),
    (
        re.compile(r"\bS\d{1,2}\s*[–-]\s*S\d{1,2}\b"),
        "a bare source label (cite a docs/sources.md key)",
    ),
)

#: ``[Key]``: a capitalised token in square brackets, not indexing (``x[0]``, ``list[Train]``) and
#: not a Markdown link (``[text](url)``).
CITATION = re.compile(r"(?<![\w\]\[`])\[([A-Z][A-Za-z0-9]*(?:[-.][A-Za-z0-9]+)*)\](?![(\[])")
#: Square brackets that hold a unit or a code token, not a citation.
NOT_CITATIONS = frozenset({"Hz", "N", "Pa", "None", "Z", "PREFIX", "A-Za-z"})


def shipped_files() -> list[str]:
    out = [
        p.relative_to(ROOT).as_posix()
        for d in SHIPPED_DIRS
        for p in sorted((ROOT / d).rglob("*"))
        if p.is_file() and "__pycache__" not in p.parts and "build" not in p.parts
    ]
    return [*out, "README.md"]


def defined_keys() -> set[str]:
    return set(re.findall(r"^- \*\*\[([^\]]+)\]\*\*", SOURCES.read_text(encoding="utf-8"), re.M))


def problems(rel: str, text: str, keys: set[str]) -> list[str]:
    """Every forbidden mention and undefined citation in ``text`` (the file ``rel``)."""
    found = []
    for n, line in enumerate(text.splitlines(), start=1):
        for pattern, why in FORBIDDEN:
            m = pattern.search(line)
            if m:
                found.append(f"{rel}:{n}: {why}: {m.group(0)!r}")
        for m in CITATION.finditer(line):
            key = m.group(1)
            if key not in keys and key not in NOT_CITATIONS:
                found.append(f"{rel}:{n}: [{key}] is not defined in docs/sources.md")
    return found


@pytest.mark.parametrize("rel", shipped_files())
def test_shipped_text_points_only_to_what_ships(rel: str) -> None:
    try:
        text = (ROOT / rel).read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return  # fonts, images: no text to read
    found = problems(rel, text, defined_keys())
    assert not found, "\n".join(found)


def test_the_checks_find_what_they_look_for() -> None:
    """Each pattern fires on an example and stays quiet on legitimate text (units, indexing)."""
    keys = {"EN1991-2"}
    bad = [
        "see ../shared/reference/x",
        "from /work/shared/seed",
        "design-codes.md §2.3",
        "architecture guide §9",
        "fixed in issue #4",
        "sources S1–S4",
        "the limit [S5]",
        "after [Guo2012]",
    ]
    good = [
        "EN 1991-2 [EN1991-2]",
        "f [Hz], loads [N]",
        "x = positions[0]; list[Train]",
        "[a link](https://example.org)",
        "an issue of the journal",
    ]
    for line in bad:
        assert problems("x", line, keys), line
    for line in good:
        assert not problems("x", line, keys), line


def test_sources_define_keys_once() -> None:
    text = SOURCES.read_text(encoding="utf-8")
    keys = re.findall(r"^- \*\*\[([^\]]+)\]\*\*", text, re.M)
    assert len(keys) == len(set(keys)) and len(keys) > 20
    for k in keys:
        assert CITATION.fullmatch(f"[{k}]"), f"key {k!r} does not have the citation form"
