"""``bridgecheck modes PROJECT``: frequencies and dominant spans; bad input exits 2."""

import csv
import io
import math

import pytest

from bridgecheck.cli import main

GIRDER = """
[bridge]
name = "three spans"
spans_m = [40, 56, 40]
EI_Nm2 = 2e11
mass_kg_per_m = 25000

[[trains]]
name = "HSLM-A1"

[analysis]
max_line_speed_kmh = 250
"""


def _write(tmp_path, text):
    p = tmp_path / "p.toml"
    p.write_text(text, encoding="utf-8")
    return str(p)


def test_modes_csv(tmp_path, capsys):
    assert main(["modes", _write(tmp_path, GIRDER), "--count", "4", "--format", "csv"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert [r["mode"] for r in rows] == ["1", "2", "3", "4"]
    f = [float(r["frequency_hz"]) for r in rows]
    assert f == sorted(f)
    assert rows[0]["dominant_span"] == "2"  # the long centre span carries mode 1


def test_modes_table_of_a_single_span(tmp_path, capsys):
    text = GIRDER.replace("spans_m = [40, 56, 40]", "span_m = 32")
    assert main(["modes", _write(tmp_path, text), "--count", "3"]) == 0
    out = capsys.readouterr().out
    f1 = (math.pi / 32) ** 2 * math.sqrt(2e11 / 25000) / (2 * math.pi)
    assert f"{f1:.6g}" in out and f"{4 * f1:.6g}" in out
    assert "dominant_span" in out


@pytest.mark.parametrize(
    "args, text, field",
    [
        (["--count", "0"], GIRDER, "--count"),
        ([], GIRDER.replace("[40, 56, 40]", "[40, -1]"), "bridge.spans_m[1]"),
        (
            [],
            GIRDER.replace("spans_m = [40, 56, 40]", 'spans_m = [40, 56]\ncontinuity = "x"'),
            "bridge.continuity",
        ),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, text, field):
    assert main(["modes", _write(tmp_path, text), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and field in err
