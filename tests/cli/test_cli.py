"""CLI: commands run, bad input exits 2 with one line and no traceback."""

import subprocess
import sys

import pytest

from bridgecheck.cli.app import main


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "bridgecheck.cli", *args], capture_output=True, text=True
    )


def test_help_everywhere(capsys):
    for args in (
        ["--help"],
        ["trains", "--help"],
        ["trains", "show", "--help"],
        ["resonance", "--help"],
    ):
        with pytest.raises(SystemExit) as e:
            main(args)
        assert e.value.code == 0
    assert "resonance" in capsys.readouterr().out


def test_trains_show_csv(capsys):
    assert main(["trains", "show", "HSLM-A1", "--format", "csv"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "axle,position_m,load_kn"
    assert len(out) == 51 and out[-1].startswith("50,397.5250,170.000")


def test_trains_list(capsys):
    assert main(["trains", "list"]) == 0
    assert "CRH3" in capsys.readouterr().out


def test_resonance_table3(capsys):
    assert main(["resonance", "--frequency", "4.898", "--spacing", "26.3"]) == 0
    out = capsys.readouterr().out
    for s in ("463.74", "231.87", "154.58", "115.94", "92.75"):
        assert s in out


@pytest.mark.parametrize(
    "args,needle",
    [
        (["resonance", "--frequency", "-1", "--spacing", "26.3"], "--frequency"),
        (["resonance", "--frequency", "x", "--spacing", "26.3"], "invalid float"),
        (["trains", "show", "NOPE"], "trains.name"),
        (["trains", "show", "CRH3", "--cars", "0"], "--cars"),
        (["trains", "show", "HSLM-B"], "n_forces"),
    ],
)
def test_bad_input_exit_2_one_line(args, needle):
    r = run(*args)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert needle in r.stderr
    assert len([ln for ln in r.stderr.splitlines() if "error" in ln]) == 1
