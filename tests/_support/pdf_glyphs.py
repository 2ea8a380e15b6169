"""Which glyphs a PDF shows, from which embedded font, for which characters (pypdf + fontTools).

For every text-showing operator of every page (fonts with ``Identity-H`` encoding, as weasyprint
writes them: two bytes per glyph id), the glyph ids used per font; the characters each glyph
stands for (the font's ``ToUnicode`` map); the embedded font program (fontTools). A glyph is
*missing* when its id is 0 (``.notdef``), beyond the font's glyphs, or stands for a character
the font's own character map does not have (drawn from a font that has no such character).
"""

from __future__ import annotations

import io
import re
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fontTools.ttLib import TTFont
from pypdf import PdfReader
from pypdf.generic import ContentStream

_HEX = re.compile(rb"<([0-9A-Fa-f]+)>")


@dataclass(frozen=True)
class Missing:
    font: str
    glyph_id: int
    text: str
    why: str


def _string_bytes(item: Any) -> bytes | None:
    if isinstance(item, (bytes, str)):
        raw = getattr(item, "original_bytes", None)
        return (
            bytes(raw)
            if raw is not None
            else bytes(item, "latin-1")
            if isinstance(item, str)
            else bytes(item)
        )
    return None


def used_glyphs(reader: PdfReader) -> tuple[dict[str, set[int]], dict[str, Any]]:
    """(base font name -> glyph ids shown, base font name -> its font dictionary)."""
    used: dict[str, set[int]] = defaultdict(set)
    fonts: dict[str, Any] = {}
    for page in reader.pages:
        resources = page["/Resources"]["/Font"]
        current = ""
        for operands, op in ContentStream(page.get_contents(), reader).operations:
            if op == b"Tf":
                font = resources[operands[0]].get_object()
                current = str(font["/BaseFont"])
                fonts[current] = font
            elif op in (b"Tj", b"TJ", b"'", b'"'):
                items = operands[0] if op == b"TJ" else [operands[-1]]
                for item in items:
                    data = _string_bytes(item)
                    if data is not None:
                        used[current].update(
                            int.from_bytes(data[i : i + 2], "big") for i in range(0, len(data), 2)
                        )
    return dict(used), fonts


def to_unicode(font: Any) -> dict[int, str]:
    """Glyph id -> text, from the font's ToUnicode CMap (bfchar and bfrange entries)."""
    if "/ToUnicode" not in font:
        return {}
    cmap = font["/ToUnicode"].get_object().get_data()
    out: dict[int, str] = {}
    for block in re.findall(rb"beginbfchar(.*?)endbfchar", cmap, re.S):
        codes = _HEX.findall(block)
        for src, dst in zip(codes[::2], codes[1::2], strict=True):
            out[int(src, 16)] = bytes.fromhex(dst.decode()).decode("utf-16-be")
    for block in re.findall(rb"beginbfrange(.*?)endbfrange", cmap, re.S):
        codes = _HEX.findall(block)
        for lo, hi, dst in zip(codes[::3], codes[1::3], codes[2::3], strict=True):
            first = int(dst, 16)
            for k, code in enumerate(range(int(lo, 16), int(hi, 16) + 1)):
                out[code] = chr(first + k)
    return out


def font_program(font: Any) -> TTFont:
    descendant = font["/DescendantFonts"][0].get_object()
    descriptor = descendant["/FontDescriptor"].get_object()
    for key in ("/FontFile2", "/FontFile3", "/FontFile"):
        if key in descriptor:
            return TTFont(io.BytesIO(descriptor[key].get_object().get_data()), fontNumber=0)
    raise AssertionError(f"{font['/BaseFont']}: no embedded font program")


def missing_glyphs(pdf: Path) -> list[Missing]:
    """Every glyph of ``pdf`` that its font does not have (see the module docstring)."""
    reader = PdfReader(pdf)
    used, fonts = used_glyphs(reader)
    problems: list[Missing] = []
    for name, gids in used.items():
        program = font_program(fonts[name])
        n_glyphs = len(program.getGlyphOrder())
        chars = program.getBestCmap() or {}
        text_of = to_unicode(fonts[name])
        for gid in sorted(gids):
            text = text_of.get(gid, "")
            if gid == 0 or gid >= n_glyphs:
                problems.append(Missing(name, gid, text, f"no glyph {gid} (font has {n_glyphs})"))
            elif len(text) == 1 and text.isprintable() and ord(text) not in chars:
                problems.append(Missing(name, gid, text, "the font has no such character"))
    return problems


def pdf_text(pdf: Path) -> str:
    return "\n".join(page.extract_text() for page in PdfReader(pdf).pages)
