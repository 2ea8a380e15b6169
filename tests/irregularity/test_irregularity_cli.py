"""``bridgecheck irregularity``: sample, show, spectra; bad input is one line, exit 2, no file."""

from __future__ import annotations

import numpy as np
import pytest

from bridgecheck.cli.app import main
from bridgecheck.irregularity import Profile, sample


def test_sample_writes_the_profile_of_the_seed(tmp_path, capsys):
    out = tmp_path / "profile.csv"
    argv = ["irregularity", "sample", "--spectrum", "german-low", "--from", "-300", "--to", "400"]
    assert main([*argv, "--seed", "1", "--out", str(out)]) == 0
    text = out.read_text()
    assert text.startswith("# bridgecheck irregularity sample: german-low, 1–120 m, seed 1")
    p = Profile.from_csv(out)
    ref = sample("german-low", -300.0, 400.0, seed=1)
    assert p.x_min_m == -300.0 and p.x_max_m >= 400.0
    np.testing.assert_allclose(p.elevations_m, ref.elevations_m, atol=1e-12)
    assert "wrote" in capsys.readouterr().out


def test_sample_with_a_step_and_a_band(tmp_path):
    out = tmp_path / "p.csv"
    argv = ["irregularity", "sample", "--spectrum", "china-ballastless", "--from", "0", "--to"]
    argv += ["100", "--wavelengths", "2", "200", "--step", "0.25", "--out", str(out)]
    assert main(argv) == 0
    p = Profile.from_csv(out)
    assert np.allclose(np.diff(p.x_m), 0.25) and p.x_m.size == 401


def test_show_prints_sigma_per_band_and_writes_the_figure(tmp_path, capsys):
    f = tmp_path / "p.csv"
    f.write_text(sample("german-low", -300.0, 700.0, seed=2).to_csv())
    fig = tmp_path / "fig.svg"
    code = main(["irregularity", "show", str(f), "--spectrum", "german-low", "-o", str(fig)])
    assert code == 0
    out = capsys.readouterr().out
    assert "1–120" in out and "2.570" in out and "3–25" in out
    svg = fig.read_text()
    assert svg.startswith("<?xml") and "<svg" in svg and "<script" not in svg


def test_show_flags_bands_the_profile_cannot_resolve(tmp_path, capsys):
    f = tmp_path / "p.csv"
    f.write_text(sample("german-low", 0.0, 200.0, seed=2).to_csv())
    assert main(["irregularity", "show", str(f), "--bands", "1", "120"]) == 0
    assert "shorter than 4 × 120 m" in capsys.readouterr().out


def test_spectra_lists_every_preset(capsys):
    assert main(["irregularity", "spectra"]) == 0
    out = capsys.readouterr().out
    for name in ("german-low", "german-high", "fra-1", "fra-6", "china-ballastless"):
        assert name in out
    assert "2.570" in out and "1.220" in out


BAD = [
    (["sample", "--spectrum", "german-lo", "--from", "0", "--to", "10"], "--spectrum: got"),
    (["sample", "--spectrum", "china-ballastless", "--from", "0", "--to", "10"], "2–200 m"),
    (["sample", "--spectrum", "german-low", "--from", "10", "--to", "0"], "--to: got"),
    (["sample", "--spectrum", "german-low", "--from", "0", "--to", "9", "--seed", "-1"], "--seed"),
    (["sample", "--spectrum", "german-low", "--from", "0", "--to", "9", "--step", "0"], "--step"),
    (["sample", "--spectrum", "german-low", "--from", "0", "--to", "nan"], "--to: got nan"),
    (["show", "{bad}"], "x_m[2]"),
    (["show", "{mm}"], "is the value in mm?"),
    (["show", "{nan}"], "elevation_m[1]"),
    (["show", "{good}", "--spectrum", "nope"], "--spectrum: got 'nope'"),
    (["show", "{good}", "--bands", "1"], "--bands"),
    (["show", "{good}", "-o", "{dir}"], "--output: got"),
    (["show", "{dir}/missing.csv"], "an existing CSV file"),
]


@pytest.mark.parametrize("argv, needle", BAD)
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, argv, needle):
    files = {
        "bad": "x_m,elevation_mm\n0,1\n1,2\n1,3\n2,1\n",
        "mm": "x_m,elevation_mm\n0,1\n1,2\n2,300000\n3,0\n",
        "nan": "x_m,elevation_mm\n0,1\n1,nan\n2,1\n3,0\n",
        "good": "x_m,elevation_mm\n0,1\n1,2\n2,1\n3,0\n4,1\n",
    }
    paths = {"dir": str(tmp_path)}
    for k, text in files.items():
        (tmp_path / f"{k}.csv").write_text(text)
        paths[k] = str(tmp_path / f"{k}.csv")
    out = tmp_path / "new.csv"
    full = ["irregularity", *(a.format(**paths) for a in argv)]
    if full[1] == "sample":
        full += ["--out", str(out)]
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(full) == 2
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if "error" in ln]
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
