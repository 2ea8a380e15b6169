"""Bad ``[irregularity]`` input through ``bridgecheck check``: exit status 2, exactly one
``error`` line naming the field (and the value or what is allowed), no traceback, nothing
written (neither the JSON nor the PDF, no temporary file left)."""

from __future__ import annotations

import pytest

from bridgecheck.cli.app import main

PROJECT = """
[bridge]
span_m = 32.0
E_Pa = 3.55e10
I_m4 = 11.092
first_frequency_hz = 4.898
damping_ratio = 0.02
[[trains]]
name = "CRH3"
cars = 1
[analysis]
speeds_kmh = { from = 300, to = 320, step = 10 }
max_line_speed_kmh = 300
cross_check = "vbi"
standards = ["EN1990-A2", "TB10621"]
[solver]
serial = true
"""


def _profile(x_m: list[float], r_mm: list[object]) -> str:
    return "x_m,elevation_mm\n" + "".join(f"{x},{r}\n" for x, r in zip(x_m, r_mm, strict=True))


#: A profile long enough for the path of the 1-car train at 320 km/h (≈ −220 … 120 m).
LONG_X = [float(x) for x in range(-600, 601, 1)]
LONG_R = [0.5] * len(LONG_X)

# (id, [irregularity] body, profile CSV text or None, field, fragments of the error line)
CASES = [
    (
        "profile-unsorted-x",
        'profile = "rail.csv"',
        _profile([0, 2, 1, 3], [1, 2, 3, 1]),
        "irregularity.profile.x_m[2]",
        ["decreasing"],
    ),
    (
        "profile-repeated-x",
        'profile = "rail.csv"',
        _profile([0, 1, 1, 2], [1, 2, 3, 1]),
        "irregularity.profile.x_m[2]",
        ["repeated"],
    ),
    (
        "profile-nan",
        'profile = "rail.csv"',
        _profile([0, 1, 2, 3], [1, "nan", 1, 0]),
        "irregularity.profile.elevation_m[1]",
        ["finite"],
    ),
    (
        "profile-unit-slip",
        'profile = "rail.csv"',
        _profile(LONG_X, [*LONG_R[:-1], 150.0]),  # 150 mm = 0.15 m > 0.1 m: a unit slip
        "irregularity.profile.elevation_m[1200]",
        ["got 0.15", "±0.1 m", "in mm?"],
    ),
    (
        "profile-shorter-than-the-path",
        'profile = "rail.csv"',
        _profile([float(x) for x in range(-50, 51)], [0.5] * 101),
        "irregularity.profile",
        ["covering the path of the wheels", "approach_m"],
    ),
    (
        "spectrum-unknown",
        'spectrum = "german-medium"',
        None,
        "irregularity.spectrum",
        ["german-medium", "german-low", "fra-1", "china-ballastless"],
    ),
    (
        "band-outside-the-spectrum",
        'spectrum = "german-low"\nwavelengths_m = [1, 500]',
        None,
        "irregularity.wavelengths_m",
        ["500", "0.5–200"],
    ),
    (
        "samples-zero",
        'spectrum = "german-low"\nsamples = 0',
        None,
        "irregularity.samples",
        ["got 0", "[1, 1000]"],
    ),
    (
        "samples-negative",
        'spectrum = "german-low"\nsamples = -3',
        None,
        "irregularity.samples",
        ["got -3"],
    ),
    (
        "speeds-unknown-rule",
        'spectrum = "german-low"\ncheck_speeds = "all"',
        None,
        "irregularity.check_speeds",
        ["got 'all'", "cross_check"],
    ),
    (
        "speeds-outside-the-range",
        'spectrum = "german-low"\ncheck_speeds = [310, 400]',
        None,
        "irregularity.check_speeds[1]",
        ["got 400", "[300, 320]"],
    ),
]


@pytest.mark.parametrize(
    "body, csv, field, fragments", [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_check_refuses_bad_irregularity(tmp_path, capsys, body, csv, field, fragments):
    (tmp_path / "p.toml").write_text(PROJECT + "[irregularity]\n" + body + "\n")
    if csv is not None:
        (tmp_path / "rail.csv").write_text(csv)
    before = sorted(p.name for p in tmp_path.iterdir())
    out_json, out_pdf = tmp_path / "r.json", tmp_path / "r.pdf"
    code = main(
        ["check", str(tmp_path / "p.toml"), "--quiet", "--json", str(out_json), "-o", str(out_pdf)]
    )
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if "error" in ln]
    assert len(lines) == 1, err
    assert field in lines[0], err
    for frag in fragments:
        assert frag in lines[0], (frag, lines[0])
    assert not out_json.exists() and not out_pdf.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == before
