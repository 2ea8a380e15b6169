"""standards/ and templates/ are found from the editable install and from a built wheel."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from bridgecheck.runtime.resources import standards_dir, templates_dir

ROOT = Path(__file__).resolve().parents[2]


def test_editable_install_finds_data():
    assert (standards_dir() / "trains" / "hslm.toml").is_file()
    assert templates_dir().is_dir()


@pytest.mark.slow
def test_wheel_contains_data_and_finds_it(tmp_path):
    wheel_dir = tmp_path / "wheel"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(wheel_dir),
            str(ROOT),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    (whl,) = wheel_dir.glob("bridgecheck-*.whl")
    names = set(zipfile.ZipFile(whl).namelist())
    assert "bridgecheck/_data/standards/trains/hslm.toml" in names
    assert "bridgecheck/_data/standards/trains/crh3_paper.toml" in names
    assert "bridgecheck/py.typed" in names
    assert any(n.startswith("bridgecheck/_data/templates/") for n in names)
    # install the wheel into a private folder and import from there, not from the checkout
    target = tmp_path / "site"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "-q",
            "--target",
            str(target),
            str(whl),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    code = (
        "import bridgecheck, bridgecheck.runtime.resources as r; "
        "from bridgecheck.model.train_library import get_train; "
        "print(bridgecheck.__file__); print(r.standards_dir()); print(get_train('HSLM-A3').n_axles)"
    )
    env = {k: v for k, v in os.environ.items() if not k.startswith("BRIDGECHECK_")}
    env["PYTHONPATH"] = str(target)
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path
    )
    assert out.returncode == 0, out.stderr
    mod, std, axles = out.stdout.split()
    assert mod.startswith(str(target)) and std.startswith(str(target))
    assert axles == "46"
