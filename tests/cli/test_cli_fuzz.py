"""Fuzzing the command line: random argument lists for ``trains show``, ``resonance``,
``sweep`` and ``check`` on small valid and invalid project files → exit status 0, 1 or 2, never a
traceback. In-process (``bridgecheck.cli.main``) for speed, plus subprocess runs of the real
console entry point."""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys
import traceback
from pathlib import Path

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from bridgecheck.cli.app import main

from _support.projects import PROJECT_TOML

TINY = PROJECT_TOML.replace("{ from = 200, to = 220, step = 10 }", "[200, 210]")
VARIANTS = {
    "ok.toml": TINY,
    "vbi.toml": TINY.replace('name = "HSLM-A1"', 'name = "CRH3"\ncars = 1').replace(
        'model = "moving_load"', 'model = "corrected_moving_load"'
    ),
    "bad_damping.toml": TINY.replace("damping_ratio = 0.01", "damping_ratio = 1.5"),
    "bad_toml.toml": TINY.replace("[bridge]", "[bridge"),
    "unknown_key.toml": TINY.replace("span_m = 20.0", "span_m = 20.0\nspan_mm = 3"),
    "empty.toml": "",
    "bad_dt.toml": TINY + "time_step_s = 0.5\n",
}

numbers = st.one_of(
    st.sampled_from(
        ["0", "-1", "nan", "inf", "1e308", "4.898", "26.3", "3", "1e-300", "x", "", "97000"]
    ),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10, 10**6).map(str),
)
speeds = st.one_of(
    st.sampled_from(
        [
            "200:210:10",
            "200:200:1",
            "205:215:5",
            "0:1:1",
            "210:200:5",
            "a:b:c",
            "200:210",
            "nan:1:1",
            "1:900:0.0001",
            "200:210:inf",
        ]
    ),
    st.tuples(numbers, numbers, numbers).map(":".join),
)
train_names = st.sampled_from(
    ["CRH3", "HSLM-A1", "HSLM-A10", "HSLM-B", "crh3", "NOPE", "", "x.csv", "x.toml", "../x.toml"]
)


def _flatten(parts) -> list[str]:
    out: list[str] = []
    for p in parts:
        if isinstance(p, (list, tuple)):
            out.extend(_flatten(p))
        else:
            out.append(p)
    return out


def _setup(tmp: Path) -> None:
    for name, text in VARIANTS.items():
        (tmp / name).write_text(text)
    (tmp / "x.csv").write_text("position_m,load_kn\n0,100\n0,100\n")
    (tmp / "x.toml").write_text("[train]\nname='x'\n[axles]\npositions_m=[0, 3]\nloads_kn=2e6\n")


def run_in_process(argv: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    out = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse: --help or a usage error
            code = exc.code if isinstance(exc.code, int) else 2
        except BaseException:  # any other escape is a defect
            return -1, traceback.format_exc()
    return code, err.getvalue()


@settings(
    max_examples=int(__import__("os").environ.get("BC_FUZZ_N", "120")),
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(data=st.data())
def test_cli_fuzz_in_process(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("cli")
    _setup(tmp)
    projects = st.sampled_from(
        ["ok.toml"] * 6 + ["vbi.toml"] * 2 + sorted(VARIANTS) + ["missing.toml"]
    ).map(lambda n: str(tmp / n))
    good_numbers = st.one_of(st.sampled_from(["4.898", "26.3", "3", "5", "32"]), numbers)
    argv = _flatten(
        data.draw(
            st.one_of(
                st.tuples(
                    st.just("trains"),
                    st.just("show"),
                    train_names,
                    st.lists(
                        st.sampled_from(
                            [
                                ("--cars", "2"),
                                ("--cars", "0"),
                                ("--cars", "x"),
                                ("--n-forces", "10"),
                                ("--spacing", "3.5"),
                                ("--spacing", "nan"),
                                ("--format", "csv"),
                                ("--format", "xml"),
                                ("--bogus",),
                            ]
                        ),
                        max_size=2,
                    ),
                ),
                st.tuples(
                    st.just("resonance"),
                    st.just("--frequency"),
                    good_numbers,
                    st.just("--spacing"),
                    good_numbers,
                    st.lists(
                        st.tuples(
                            st.sampled_from(["--orders", "--span", "--frequency"]), good_numbers
                        ),
                        max_size=2,
                    ),
                ),
                st.tuples(
                    st.just("sweep"),
                    projects,
                    st.just("--out"),
                    st.sampled_from(
                        [str(tmp / "out.csv")] * 4 + [str(tmp), str(tmp / "no" / "o.csv")]
                    ),
                    st.lists(
                        st.one_of(
                            speeds.map(lambda s: ("--speeds", s)),
                            st.sampled_from(
                                [
                                    ("--model", "moving_load"),
                                    ("--model", "moving_mass"),
                                    ("--model", "vbi"),
                                    ("--model", "fe"),
                                    ("--workers", "0"),
                                    ("--quiet",),
                                ]
                            ),
                        ),
                        max_size=2,
                    ),
                ),
                st.tuples(
                    st.just("check"),
                    projects,
                    st.just("--quiet"),
                    st.lists(
                        st.sampled_from(
                            [
                                ("--json", str(tmp / "o.json")),
                                ("--json", "-"),
                                ("--json", str(tmp)),
                                ("--html", str(tmp / "no" / "o.html")),
                                ("--bogus",),
                            ]
                        ),
                        max_size=2,
                    ),
                ),
            ),
            label="argv",
        )
    )
    if argv[0] == "sweep" and "--serial" not in argv:
        argv.append("--serial")  # tiny solves: no process pool per example
    code, err = run_in_process(argv)
    event(f"{argv[0]} exit {code}")
    assert code in (0, 1, 2), (argv, err)
    assert "Traceback" not in err, (argv, err)
    if code == 2:
        assert any("error" in ln for ln in err.splitlines()), (argv, err)


def test_cli_subprocess_smoke(tmp_path):
    """The real console entry point: good run 0/1, bad input 2 with one line, no traceback."""
    _setup(tmp_path)
    exe = [sys.executable, "-m", "bridgecheck.cli"]
    cases = [
        (["resonance", "--frequency", "4.898", "--spacing", "26.3"], {0}),
        (
            [
                "sweep",
                str(tmp_path / "ok.toml"),
                "--serial",
                "--quiet",
                "--out",
                str(tmp_path / "s.csv"),
            ],
            {0},
        ),
        (["check", str(tmp_path / "bad_damping.toml"), "--quiet"], {2}),
        (
            [
                "sweep",
                str(tmp_path / "ok.toml"),
                "--speeds",
                "nan:1:1",
                "--out",
                str(tmp_path / "t.csv"),
            ],
            {2},
        ),
    ]
    for argv, codes in cases:
        r = subprocess.run(exe + argv, capture_output=True, text=True, timeout=120)
        assert r.returncode in codes, (argv, r.stderr)
        assert "Traceback" not in r.stderr, r.stderr
        if r.returncode == 2:
            assert len([ln for ln in r.stderr.splitlines() if "error" in ln]) == 1, r.stderr
    assert (tmp_path / "s.csv").read_text().startswith("train,model,speed_kmh")
    assert not (tmp_path / "t.csv").exists()
