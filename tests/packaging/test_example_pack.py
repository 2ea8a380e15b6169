"""The example rule pack (examples/rule_pack) as a third party ships it: built and installed as
its own distribution into a temporary folder, found through its entry point, run by
``bridgecheck check`` from the command line, and its own tests pass with the harness.

Nothing is installed outside the temporary folder: the subprocesses get it on PYTHONPATH, and
this process must not see the pack.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from bridgecheck.rules.registry import discover

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "rule_pack"


def _cli() -> list[str]:
    script = Path(sys.executable).with_name("bridgecheck")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "bridgecheck.cli"]


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str]]:
    """(the copied example folder, an environment that sees the installed pack)."""
    tmp = tmp_path_factory.mktemp("example_pack")
    src = tmp / "rule_pack"
    shutil.copytree(
        EXAMPLE, src, ignore=shutil.ignore_patterns("build", "__pycache__", "*.egg-info")
    )
    site = tmp / "site"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "--no-build-isolation",
            "--no-cache-dir",
            "-q",
            "--target",
            str(site),
            str(src),
        ],
        capture_output=True,
        text=True,
        cwd=tmp,
    )
    assert r.returncode == 0, r.stderr
    env = {k: v for k, v in os.environ.items() if not k.startswith("BRIDGECHECK_")}
    env["PYTHONPATH"] = str(site)
    return src, env


@pytest.mark.slow
def test_installed_pack_runs_through_bridgecheck_check(installed: tuple[Path, dict[str, str]]):
    src, env = installed
    r = subprocess.run(
        [*_cli(), "check", str(src / "project.toml"), "--json", "-", "--quiet"],
        capture_output=True,
        text=True,
        env=env,
        cwd=src.parent,
    )
    assert r.returncode == 0, r.stderr  # both checks of the example project pass
    out = json.loads(r.stdout)
    by_id = {res["rule_id"]: res for res in out["results"]}
    acc, defl = by_id["example-code:5.1"], by_id["example-code:5.2"]
    assert acc["pack"] == defl["pack"] == "example-code"
    assert (acc["quantity"], defl["quantity"]) == ("deck_acceleration", "deck_deflection")
    assert acc["status"] == defl["status"] == "pass"
    assert acc["capacity"] == 3.0  # from the pack's own data file
    assert defl["unverified"] and defl["capacity"] == pytest.approx(20.0)  # L/1000, tagged L
    pack = next(p for p in out["packs"] if p["name"] == "example-code")
    assert (pack["distribution"], pack["version"]) == ("bridgecheck-example-pack", "0.1.0")
    data_keys = {d["key"] for d in out["data_values"]}
    assert "example-code/deck_acceleration.ballasted" in data_keys


@pytest.mark.slow
def test_installed_pack_is_listed_and_its_tests_pass(installed: tuple[Path, dict[str, str]]):
    src, env = installed
    r = subprocess.run(
        [*_cli(), "rules", "list", "--format", "json"],
        capture_output=True,
        text=True,
        env=env,
        cwd=src.parent,
    )
    assert r.returncode == 0, r.stderr
    assert "example-code:5.1" in r.stdout and "bridgecheck-example-pack" in r.stdout
    t = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(src / "tests")],
        capture_output=True,
        text=True,
        env=env,
        cwd=src,
    )
    assert t.returncode == 0, t.stdout + t.stderr
    assert "6 passed" in t.stdout


def test_the_pack_is_not_installed_in_this_environment():
    assert "example-code" not in discover().names()
