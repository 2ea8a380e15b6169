"""The input hash recipe and the default speed range, which batch reads from standards/."""

from __future__ import annotations

import hashlib
import json
import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest

from bridgecheck import __version__
from bridgecheck.batch import hashing
from bridgecheck.batch.inventory import default_speed_range_kmh, load_inventory
from bridgecheck.rules.data import clear_caches
from bridgecheck.runtime.resources import standards_dir

HEADER = "id,span_m,EI_Nm2,first_frequency_hz,damping_ratio,track,max_line_speed_kmh,trains"


def _inventory(tmp_path: Path, row: str, extra_header: str = "") -> Path:
    p = tmp_path / "inv.csv"
    p.write_text(f"{HEADER}{extra_header}\n{row}\n", encoding="utf-8")
    return p


def test_input_hash_is_the_documented_recipe(tmp_path: Path) -> None:
    """SHA-256 of the canonical JSON of data, version, schema 1, standards digest, train file
    digests and the check function's name, ``bridgecheck.check`` for the default check: a
    change of any of these names or of the layout would redo every bridge of every line."""
    row = load_inventory(_inventory(tmp_path, "B1,20,5e10,6,0.01,ballasted,200,HSLM-A1;CRH3")).rows[
        0
    ]
    library = standards_dir() / "trains"
    trains = [
        hashlib.sha256((library / "hslm.toml").read_bytes()).hexdigest(),
        hashlib.sha256((library / "crh3_paper.toml").read_bytes()).hexdigest(),
    ]
    doc = {
        "data": row.data,
        "engine": "bridgecheck.check",
        "schema": 1,
        "standards": hashing.standards_digest(),
        "trains": trains,
        "version": __version__,
    }
    text = json.dumps(doc, sort_keys=True, indent=1, ensure_ascii=False, allow_nan=False) + "\n"
    assert row.input_hash == hashlib.sha256(text.encode()).hexdigest()


@pytest.fixture
def edited_standards(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A copy of standards/ that the test edits, used through BRIDGECHECK_STANDARDS_PATH."""
    copy = tmp_path / "standards"
    shutil.copytree(standards_dir(), copy)
    monkeypatch.setenv("BRIDGECHECK_STANDARDS_PATH", str(copy))
    clear_caches()
    yield copy
    monkeypatch.delenv("BRIDGECHECK_STANDARDS_PATH")
    clear_caches()


def test_default_speed_range_follows_the_standards_data(edited_standards: Path) -> None:
    # EN 1991-2 6.4.6.2 as shipped: 40 m/s = 144 km/h to 1.2 × the line speed
    assert default_speed_range_kmh(300.0) == (144.0, 360.0)
    doc = edited_standards / "en1991-2" / "2003+AC-2010.toml"
    text = doc.read_text(encoding="utf-8")
    for old, new in (
        ("design_speed_factor = { value = 1.2,", "design_speed_factor = { value = 1.25,"),
        ("min_speed = { value = 40.0,", "min_speed = { value = 45.0,"),
    ):
        assert old in text
        text = text.replace(old, new)
    doc.write_text(text, encoding="utf-8")
    clear_caches()
    # 45 m/s = 162 km/h (exact in binary: 45 × 3.6); 1.25 × 200 = 250 km/h
    assert default_speed_range_kmh(200.0) == (162.0, 250.0)
    row = load_inventory(
        _inventory(
            edited_standards.parent, "B1,20,5e10,6,0.01,ballasted,200,HSLM-A1,2", ",speed_step_kmh"
        )
    ).rows[0]
    speeds = row.project.analysis.speeds
    assert speeds[0] == 162.0 and speeds[-1] == 250.0 and len(speeds) == 45
