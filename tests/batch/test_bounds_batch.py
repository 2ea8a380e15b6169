"""Batch with mass, stiffness and damping bounds: the ``<key>_lo`` / ``<key>_hi`` inventory
columns, their errors (one per bad row, naming the column) and the summary's governing case."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from bridgecheck.batch.inventory import BOUNDS_COLUMNS, load_inventory
from bridgecheck.batch.runner import run_batch
from bridgecheck.batch.summary import CSV_COLUMNS
from bridgecheck.runtime.executors import SerialExecutor

HEADER = (
    "id,span_m,E_Pa,I_m4,mass_kg_per_m,damping_ratio,track,max_line_speed_kmh,trains,"
    "speeds_kmh,speed_step_kmh,model,standards,"
    "mass_kg_per_m_lo,mass_kg_per_m_hi,E_Pa_lo,E_Pa_hi,damping_ratio_lo,damping_ratio_hi"
)
BASE = "20,3.45e10,0.8,17000,0.01,ballasted,300,HSLM-A1,280..360,20,moving_load,EN1990-A2"
ROWS = [
    f"B1,{BASE},15000,19000,,,,",
    f"B2,{BASE},,,3.2e10,3.6e10,0.008,0.01",
    f"B3,{BASE},,,,,,",
]


def _inv(d: Path, rows: list[str]) -> Path:
    p = d / "inv.csv"
    p.write_text("\n".join([HEADER, *rows]) + "\n", encoding="utf-8")
    return p


def test_bound_columns_become_the_project_bounds(tmp_path: Path) -> None:
    inv = load_inventory(_inv(tmp_path, ROWS))
    assert not inv.errors, inv.errors
    b1, b2, b3 = (r.project for r in inv.rows)
    assert (b1.bounds.mass.lower, b1.bounds.mass.upper) == (15000.0, 19000.0)
    assert b1.bounds.keys == ("mass_kg_per_m",)
    assert b2.bounds.keys == ("E_Pa", "damping_ratio")
    assert b2.bounds.stiffness.scale == 0.8
    assert b3.bounds is None
    # passages count every case: B1 nominal + 2 corners; B2 nominal + 2 corners (E at each
    # bound, damping lower) + 3 one-at-a-time
    n = len(b1.trains) * len(b1.analysis.speeds)
    assert [r.passages for r in inv.rows] == [3 * n, 6 * n, n]
    assert set(BOUNDS_COLUMNS) == {
        f"{k}_{e}"
        for k in ("mass_kg_per_m", "EI_Nm2", "E_Pa", "damping_ratio")
        for e in ("lo", "hi")
    }


@pytest.mark.parametrize(
    "row,column,fragment",
    [
        (f"B4,{BASE},15000,,,,,", "mass_kg_per_m_hi", "with mass_kg_per_m_lo"),
        (f"B5,{BASE},19000,15000,,,,", "mass_kg_per_m_lo", "lower ≤ upper"),
        (f"B6,{BASE},17500,19000,,,,", "mass_kg_per_m_lo", "contain the nominal mass"),
        (f"B7,{BASE},,,,,0.02,0.03", "damping_ratio_lo", "contain the nominal damping"),
        (f"B8,{BASE},15000,1.9e4x,,,,", "mass_kg_per_m_hi", "a number (kg/m)"),
    ],
)
def test_a_bad_bound_is_one_row_error_naming_its_column(
    tmp_path: Path, row: str, column: str, fragment: str
) -> None:
    inv = load_inventory(_inv(tmp_path, [ROWS[2], row]))
    assert [r.id for r in inv.rows] == ["B3"]  # the other row still runs
    (err,) = inv.errors
    assert err.column == column and fragment in err.error and "\n" not in err.error


def test_the_summary_names_the_governing_case_of_each_bridge(tmp_path: Path) -> None:
    inv = _inv(tmp_path, ROWS)
    out = tmp_path / "out"
    s = run_batch(inv, out, executor=SerialExecutor(), report_format=None, summary_pdf=False)
    assert [o.state for o in s.outcomes] == ["checked"] * 3, [o.error for o in s.outcomes]
    assert "governing_case" in CSV_COLUMNS
    with open(tmp_path / "out" / "summary.csv", encoding="utf-8") as fh:
        rows = {r["id"]: r for r in csv.DictReader(fh)}
    for rid in ("B1", "B2"):
        doc = json.loads((tmp_path / "out" / rid / "result.json").read_text(encoding="utf-8"))
        gov = next(r for r in doc["results"] if r["rule_id"] == doc["summary"]["governing_rule"])
        assert rows[rid]["governing_case"] == gov["governing"]["case"] != ""
    assert rows["B1"]["governing_case"] in ("lower-bound mass", "upper-bound mass", "nominal")
    assert rows["B3"]["governing_case"] == ""  # no bounds
