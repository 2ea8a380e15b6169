"""``bridgecheck check`` and ``sweep`` on bridges of several spans: the per-span and per-pier
sweep columns, and every bad span input refused with one line naming the field, exit status 2
and nothing written."""

from __future__ import annotations

import csv
import io

import pytest

from bridgecheck.cli import main

GIRDER = """
[bridge]
name = "three spans"
spans_m = [40, 56, 40]
EI_Nm2 = 3.1e11
mass_kg_per_m = 22000
n_modes = 2

[[trains]]
name = "HSLM-A1"

[analysis]
max_line_speed_kmh = 250
speeds_kmh = { from = 200, to = 220, step = 20 }
model = "moving_load"
standards = ["EN1991-2"]
"""


def _write(tmp_path, text: str) -> str:
    p = tmp_path / "p.toml"
    p.write_text(text, encoding="utf-8")
    return str(p)


def test_sweep_writes_span_and_pier_columns(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main(["sweep", _write(tmp_path, GIRDER), "--serial", "--quiet", "--out", str(out)]) == 0
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert len(rows) == 2
    cols = set(rows[0])
    for k in (1, 2, 3):
        assert {
            f"span_{k}_max_displacement_mm",
            f"span_{k}_daf",
            f"span_{k}_max_acceleration_ms2",
        } <= cols
    assert {"pier_1_max_moment_knm", "pier_2_max_moment_knm"} <= cols
    for r in rows:  # the governing column is the largest span value
        span_max = max(float(r[f"span_{k}_max_displacement_mm"]) for k in (1, 2, 3))
        assert float(r["max_displacement_mm"]) == pytest.approx(span_max, rel=1e-12)


THIRTY_ONE = "[" + ", ".join(["20"] * 31) + "]"
BAD = [
    ("empty", ("spans_m = [40, 56, 40]", "spans_m = []"), "bridge.spans_m"),
    ("zero", ("spans_m = [40, 56, 40]", "spans_m = [40, 0, 40]"), "bridge.spans_m[1]"),
    ("negative", ("spans_m = [40, 56, 40]", "spans_m = [40, -5]"), "bridge.spans_m[1]"),
    ("too-many", ("spans_m = [40, 56, 40]", f"spans_m = {THIRTY_ONE}"), "bridge.spans_m"),
    ("under-1-m", ("spans_m = [40, 56, 40]", "spans_m = [40, 0.5, 40]"), "bridge.spans_m[1]"),
    ("not-a-list", ("spans_m = [40, 56, 40]", "spans_m = 40"), "bridge.spans_m"),
    ("wrong-length-EI", ("EI_Nm2 = 3.1e11", "EI_Nm2 = [3.1e11, 3.1e11]"), "bridge.EI_Nm2"),
    (
        "wrong-length-mass",
        ("mass_kg_per_m = 22000", "mass_kg_per_m = [2e4, 2e4, 2e4, 2e4]"),
        "bridge.mass_kg_per_m",
    ),
    ("continuity", ("n_modes = 2", 'n_modes = 2\ncontinuity = "chain"'), "bridge.continuity"),
    (
        "output-point-off-girder",
        (
            'standards = ["EN1991-2"]',
            'standards = ["EN1991-2"]\n[solver]\noutput_x_m = [10.0, 137.0]',
        ),
        "solver.output_x_m[1]",
    ),
]


@pytest.mark.parametrize("command", ["check", "sweep"])
@pytest.mark.parametrize("change, field", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_span_input_is_one_line_exit_2_nothing_written(
    tmp_path, capsys, command, change, field
):
    text = GIRDER.replace(*change)
    assert text != GIRDER
    out = tmp_path / ("r.pdf" if command == "check" else "s.csv")
    argv = [command, _write(tmp_path, text)]
    argv += ["-o", str(out)] if command == "check" else ["--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err
    assert field + ":" in err, err
    assert not out.exists()
