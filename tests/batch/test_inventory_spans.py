"""Inventory rows of several spans: ``spans_m = 40+56+40`` (and ``continuity``), one line per
bad cell naming row, column and value; a multi-span row runs through the batch."""

from __future__ import annotations

from pathlib import Path

import pytest

from bridgecheck.batch.inventory import load_inventory
from bridgecheck.errors import InputError

HEADER = (
    "id,span_m,spans_m,continuity,EI_Nm2,mass_kg_per_m,damping_ratio,track,"
    "max_line_speed_kmh,trains"
)


def _csv(tmp_path: Path, *rows: str, header: str = HEADER) -> Path:
    p = tmp_path / "inv.csv"
    p.write_text("\n".join([header, *rows]) + "\n", encoding="utf-8")
    return p


def test_spans_m_and_continuity(tmp_path):
    inv = load_inventory(
        _csv(
            tmp_path,
            "C1,,40+56+40,,3.1e11,22000,0.01,ballasted,250,HSLM-A1",
            "V1,,32+32+32,simple,3.9e11,20000,0.02,ballasted,250,HSLM-A1",
            "S1,32,,,3.9e11,20000,0.02,ballasted,250,HSLM-A1",
        )
    )
    assert inv.errors == ()
    c1, v1, s1 = (r.project.bridge for r in inv.rows)
    assert c1.spans == (40.0, 56.0, 40.0) and c1.is_continuous
    assert v1.spans == (32.0, 32.0, 32.0) and v1.continuity == "simple"
    assert s1.is_single_span and s1.span_m == 32.0
    assert len({r.input_hash for r in inv.rows}) == 3


def test_header_without_span_m_is_accepted_with_spans_m(tmp_path):
    header = HEADER.replace("id,span_m,", "id,")
    inv = load_inventory(
        _csv(tmp_path, "C1,40+56,,3.1e11,22000,0.01,ballasted,250,HSLM-A1", header=header)
    )
    assert inv.errors == () and inv.rows[0].project.bridge.spans == (40.0, 56.0)


@pytest.mark.parametrize(
    "row, column, fragment",
    [
        ("B,,40+x+40,,3e11,2e4,0.01,ballasted,250,HSLM-A1", "spans_m", "got 'x'"),
        ("B,,40++40,,3e11,2e4,0.01,ballasted,250,HSLM-A1", "spans_m", "joined by '+'"),
        ("B,,40+0,,3e11,2e4,0.01,ballasted,250,HSLM-A1", "spans_m", "got '40+0'"),
        ("B,,40+56,chain,3e11,2e4,0.01,ballasted,250,HSLM-A1", "continuity", "got 'chain'"),
        ("B,30,40+56,,3e11,2e4,0.01,ballasted,250,HSLM-A1", "span_m", "empty when spans_m"),
        ("B,,,,3e11,2e4,0.01,ballasted,250,HSLM-A1", "span_m", "required column"),
        ("B,," + "+".join(["20"] * 31) + ",,3e11,2e4,0.01,ballasted,250,HSLM-A1", "spans_m", "30"),
    ],
)
def test_bad_spans_cells_name_row_and_column(tmp_path, row, column, fragment):
    inv = load_inventory(_csv(tmp_path, row))
    assert inv.rows == () and len(inv.errors) == 1
    msg = inv.errors[0].error
    assert f"row 2 (id 'B'), column {column}" in msg and fragment in msg, msg
    assert "\n" not in msg


def test_missing_both_span_columns_is_a_header_error(tmp_path):
    header = HEADER.replace("id,span_m,spans_m,", "id,")
    with pytest.raises(InputError, match="span_m"):
        load_inventory(_csv(tmp_path, "B,,3e11,2e4,0.01,ballasted,250,HSLM-A1", header=header))


def test_batch_runs_a_continuous_girder_and_a_viaduct(tmp_path, capsys):
    """A line with a 40+56+40 m girder and a 3 × 32 m viaduct through ``bridgecheck batch``:
    both checked and ranked in the summary (with the longest span)."""
    import csv

    from bridgecheck.cli import main

    header = HEADER + ",speeds_kmh,speed_step_kmh,n_modes,model,standards"
    inv = _csv(
        tmp_path,
        "C1,,40+56+40,,3.1e11,22000,0.01,ballasted,250,HSLM-A1,250..290,40,2,moving_load,EN1991-2",
        "V1,,32+32+32,simple,3.9e11,20000,0.02,ballasted,250,HSLM-A1,250..290,40,2,moving_load,"
        "EN1991-2",
        header=header,
    )
    out = tmp_path / "line"
    argv = ["batch", str(inv), "-o", str(out), "--serial", "-q", "--no-summary-pdf", "--no-report"]
    code = main(argv)
    assert code in (0, 1), capsys.readouterr().err
    rows = list(csv.DictReader((out / "summary.csv").open(encoding="utf-8")))
    assert {r["id"]: r["state"] for r in rows} == {"C1": "ok", "V1": "ok"}
    spans = {r["id"]: float(r["span_m"]) for r in rows}
    assert spans == {"C1": 56.0, "V1": 32.0}  # the longest span
