"""Catalogue of bad inputs: every input path refuses each one with one clear message.

Each row: the input path, a short id, how to build the bad input, the field the error must name
and the fragments (value, what is allowed, hint) its message must contain. Paths:

- ``project``: a change to a small valid project mapping → ``project_from_mapping``;
- ``train_toml`` / ``train_csv``: a train file → ``load_train_file``;
- ``api``: a Python API call (Bridge.from_parameters, Train.from_axles, sweep, solve, check);
- ``cli``: ``bridgecheck.cli.main(argv)`` in-process: exit status 2, exactly one ``error`` line
  on stderr naming field and value, no traceback, and no output file written (a missing target
  stays missing, an existing one keeps its bytes).
"""

from __future__ import annotations

import copy

import pytest

from bridgecheck.analysis.sweeps import sweep
from bridgecheck.cli.app import main
from bridgecheck.errors import BridgecheckError, InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.project import project_from_mapping
from bridgecheck.model.train import Train
from bridgecheck.model.train_library import load_train_file
from bridgecheck.solvers import solve
from bridgecheck.solvers.base import SolverSettings

from _support.projects import BASE, PROJECT_TOML

NAN, INF = float("nan"), float("inf")

PAPER = dict(span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898)


def _mut(path: str, value: object) -> dict:
    d = copy.deepcopy(BASE)
    keys = path.split(".")
    cur = d
    for k in keys[:-1]:
        cur = cur[int(k)] if k.isdigit() else cur.setdefault(k, {})
    if value is KeyError:
        del cur[keys[-1]]
    else:
        cur[keys[-1]] = value
    return d


def _bridge() -> Bridge:
    return Bridge.from_parameters(**PAPER)


def _train() -> Train:
    return Train.from_axles("t", [0.0, 3.0], 170e3)


# (id, mutation path, value, field, fragments)
PROJECT = [
    ("span-zero", "bridge.span_m", 0, "bridge.span_m", ["got 0", "> 0"]),
    ("span-negative", "bridge.span_m", -32.0, "bridge.span_m", ["got -32.0", "> 0 (m)"]),
    ("span-nan", "bridge.span_m", NAN, "bridge.span_m", ["got nan", "finite"]),
    ("span-inf", "bridge.span_m", INF, "bridge.span_m", ["got inf", "finite"]),
    ("span-in-mm", "bridge.span_m", 32000, "bridge.span_m", ["got 32000", "(0, 300]", "in mm?"]),
    ("span-string", "bridge.span_m", "20", "bridge.span_m", ["got '20'", "a number"]),
    ("span-missing", "bridge.span_m", KeyError, "bridge.span_m", ["got None", "> 0"]),
    ("E-in-MPa", "bridge.E_Pa", 34500, "bridge.E_Pa", ["got 34500", "in Pa", "MPa or GPa?"]),
    ("I-zero", "bridge.I_m4", 0.0, "bridge.I_m4", ["got 0.0", "> 0"]),
    ("damping-one", "bridge.damping_ratio", 1.0, "bridge.damping_ratio", ["got 1.0", "[0, 1)"]),
    ("damping-percent", "bridge.damping_ratio", 2, "bridge.damping_ratio", ["got 2", "0.02"]),
    (
        "damping-0.5",
        "bridge.damping_ratio",
        0.5,
        "bridge.damping_ratio",
        ["got 0.5", "[0, 0.2]", "2 % is written 0.02"],
    ),
    ("damping-nan", "bridge.damping_ratio", NAN, "bridge.damping_ratio", ["got nan", "finite"]),
    (
        "mass-contradicts-frequency",
        "bridge.first_frequency_hz",
        6.0,
        "bridge.mass_kg_per_m",
        ["got 17000.0", "within 1 %", "this mass gives f1 = 5"],
    ),
    (
        "frequency-rad-s",
        "bridge.first_frequency_hz",
        0.01,
        "bridge.first_frequency_hz",
        ["got 0.01", "[0.05, 200]", "rad/s"],
    ),
    (
        "unknown-bridge-key",
        "bridge.spam_m",
        3,
        "bridge.spam_m",
        ["(unknown key)", "did you mean 'span_m'?"],
    ),
    ("unknown-top-table", "anlysis", {}, "anlysis", ["did you mean 'analysis'?"]),
    ("track-typo", "bridge.track", "ballastd", "bridge.track", ["did you mean 'ballasted'?"]),
    ("no-trains", "trains", [], "trains", ["a non-empty array"]),
    ("train-typo", "trains.0.name", "HSLM-A11", "trains[0].name", ["HSLM-A11"]),
    ("train-unknown-key", "trains.0.car", 3, "trains[0].car", ["did you mean 'cars'?"]),
    (
        "speed-from-zero",
        "analysis.speeds_kmh",
        {"from": 0, "to": 220, "step": 10},
        "analysis.speeds_kmh.from",
        ["got 0", "> 0 (km/h)"],
    ),
    (
        "speed-list-negative",
        "analysis.speeds_kmh",
        [200, -5],
        "analysis.speeds_kmh[1]",
        ["got -5", "> 0 (km/h)"],
    ),
    (
        "speed-beyond-limit",
        "analysis.speeds_kmh",
        {"from": 200, "to": 97000, "step": 10},
        "analysis.speeds_kmh.to",
        ["got 97000", "(0, 720]", "m/s or m/h?"],
    ),
    (
        "speed-reversed",
        "analysis.speeds_kmh",
        {"from": 220, "to": 200, "step": 10},
        "analysis.speeds_kmh.to",
        ["at least from = 220"],
    ),
    (
        "line-speed-missing",
        "analysis.max_line_speed_kmh",
        KeyError,
        "analysis.max_line_speed_kmh",
        ["got None", "maximum line speed"],
    ),
    (
        "line-speed-nan",
        "analysis.max_line_speed_kmh",
        NAN,
        "analysis.max_line_speed_kmh",
        ["got nan", "finite"],
    ),
    (
        "model-typo",
        "analysis.model",
        "moving_lod",
        "analysis.model",
        ["did you mean 'moving_load'?"],
    ),
    ("time-step-zero", "solver.time_step_s", 0.0, "solver.time_step_s", ["got 0.0", "> 0 (s)"]),
    (
        "time-step-under-resolves",
        "solver.time_step_s",
        0.01,
        "solver.time_step_s",
        ["got 0.01", "at most", "10 steps per period"],
    ),
    ("n-modes-zero", "solver.n_modes", 0, "solver.n_modes", ["got 0", "[1, 200]"]),
    ("n-modes-float", "solver.n_modes", 2.5, "solver.n_modes", ["got 2.5", "an integer"]),
    (
        "element-size-over-span-4",
        "solver.element_size_m",
        6.0,
        "solver.element_size_m",
        ["got 6.0", "(0, 5]", "at least 4 elements"],
    ),
    (
        "output-x-outside-span",
        "solver.output_x_m",
        [10.0, 25.0],
        "solver.output_x_m[1]",
        ["got 25.0", "[0, 20]"],
    ),
    (
        "free-vibration-huge",
        "solver.free_vibration_s",
        1e9,
        "solver.free_vibration_s",
        ["got 1000000000.0", "[0, 60]"],
    ),
    (
        "solver-unknown-key",
        "solver.time_step",
        0.001,
        "solver.time_step",
        ["did you mean 'time_step_s'?"],
    ),
]


@pytest.mark.parametrize(
    "path,value,field,fragments", [r[1:] for r in PROJECT], ids=[r[0] for r in PROJECT]
)
def test_project_refuses(path, value, field, fragments):
    d = _mut(path, value)
    with pytest.raises(InputError) as e:
        project_from_mapping(d)
    assert e.value.field == field, str(e.value)
    for frag in fragments:
        assert frag in str(e.value), (frag, str(e.value))


TRAIN_TOML = [
    (
        "axles-out-of-order",
        "[train]\nname='x'\n[axles]\npositions_m=[0, 5, 3]\nloads_kn=200\n",
        "axles.positions_m[2]",
        ["got 3", "greater than the previous position 5 m", "in order"],
    ),
    (
        "axles-overlap",
        "[train]\nname='x'\n[axles]\npositions_m=[0, 3, 3]\nloads_kn=200\n",
        "axles.positions_m[2]",
        ["got 3", "no two at one place"],
    ),
    (
        "axle-load-in-N",
        "[train]\nname='x'\n[axles]\npositions_m=[0, 3]\nloads_kn=[170000, 170000]\n",
        "axles.loads_kn[0]",
        ["got 170000", "(0, 1000] (kN)", "in N instead of kN?"],
    ),
    (
        "axle-load-zero",
        "[train]\nname='x'\n[axles]\npositions_m=[0, 3]\nloads_kn=0\n",
        "axles.loads_kn[0]",
        ["got 0.0", "> 0 (kN)"],
    ),
    (
        "empty-train",
        "[train]\nname='x'\n[axles]\npositions_m=[]\nloads_kn=[]\n",
        "axles.positions_m",
        ["a non-empty list"],
    ),
    (
        "nan-position",
        "[train]\nname='x'\n[axles]\npositions_m=[0, nan]\nloads_kn=200\n",
        "axles.positions_m[1]",
        ["got nan", "finite"],
    ),
    (
        "unknown-train-key",
        "[train]\nname='x'\nspeed_max=3\n[axles]\npositions_m=[0]\nloads_kn=200\n",
        "train.speed_max",
        ["did you mean"],
    ),
]


TRAIN_CSV = [
    (
        "csv-out-of-order",
        "position_m,load_kn\n0,200\n5,200\n3,200\n",
        "t.csv: position_m[2]",
        ["got 3.0", "greater than the previous position 5 m"],
    ),
    (
        "csv-overlap",
        "position_m,load_kn\n0,200\n0,200\n",
        "t.csv: position_m[1]",
        ["no two at one place"],
    ),
    (
        "csv-load-in-N",
        "position_m,load_kn\n0,170000\n",
        "t.csv: axle 0 load_kn",
        ["got 170000.0", "(0, 1000] (kN)"],
    ),
    (
        "csv-negative-load",
        "position_m,load_kn\n0,-170\n",
        "t.csv: axle 0 load_kn",
        ["got -170.0", "> 0 (kN)"],
    ),
    (
        "csv-inf-position",
        "position_m,load_kn\n0,170\ninf,170\n",
        "t.csv: axle 1 position_m",
        ["got inf", "finite"],
    ),
    ("csv-no-rows", "position_m,load_kn\n", "t.csv", ["(no rows)", "at least one axle"]),
    (
        "csv-wrong-column",
        "position_m,load_kN\n0,170\n",
        "t.csv: columns",
        ["position_m,load_kN", "did you mean 'load_kN'?"],
    ),
]


TRAIN_FILES = [("t.toml", *r) for r in TRAIN_TOML] + [("t.csv", *r) for r in TRAIN_CSV]


@pytest.mark.parametrize(
    "name,text,field,fragments",
    [(r[0], *r[2:]) for r in TRAIN_FILES],
    ids=[r[1] for r in TRAIN_FILES],
)
def test_train_file_refuses(tmp_path, name, text, field, fragments):
    f = tmp_path / name
    f.write_text(text)
    with pytest.raises(InputError) as e:
        load_train_file(f)
    assert e.value.field == field, str(e.value)
    for frag in fragments:
        assert frag in str(e.value), (frag, str(e.value))


API = [
    (
        "bridge-span-mm",
        lambda: Bridge.from_parameters(**{**PAPER, "span_m": 32000.0}),
        "bridge.span_m",
        ["got 32000.0", "in mm?"],
    ),
    (
        "bridge-E-MPa",
        lambda: Bridge.from_parameters(**{**PAPER, "E_Pa": 35500.0}),
        "bridge.E_Pa",
        ["MPa or GPa?"],
    ),
    (
        "bridge-mass-contradicts",
        lambda: Bridge.from_parameters(**PAPER, mass_kg_per_m=40000.0),
        "bridge.mass_kg_per_m",
        ["≈ 38622.5 kg/m", "this mass gives f1"],
    ),
    (
        "bridge-damping-1",
        lambda: Bridge.from_parameters(**PAPER, damping_ratio=1.0),
        "bridge.damping_ratio",
        ["got 1.0", "[0, 1)"],
    ),
    (
        "bridge-no-mass",
        lambda: Bridge.from_parameters(span_m=32.0, E_Pa=3.55e10, I_m4=11.092),
        "bridge.mass_kg_per_m",
        ["mass_kg_per_m or first_frequency_hz"],
    ),
    ("train-empty", lambda: Train.from_axles("t", [], 170e3), "train[t].axles", ["at least one"]),
    (
        "train-load-in-N-x1000",
        lambda: Train.from_axles("t", [0, 3], 170e6),
        "train[t].axle[0].load",
        ["in N where kN was meant?"],
    ),
    (
        "train-out-of-order",
        lambda: Train.from_axles("t", [0, 3, 2], 170e3),
        "train[t].axle[2].position_m",
        ["greater than the previous axle's 3 m"],
    ),
    (
        "train-text-position",
        lambda: Train.from_axles("t", ["a", 3], 170e3),
        "train[t].positions_m",
        ["a sequence of numbers"],
    ),
    (
        "train-load-count",
        lambda: Train.from_axles("t", [0, 3, 6], [1e5, 1e5]),
        "train[t].loads_n",
        ["one load per axle (3 axles)"],
    ),
    (
        "train-2d",
        lambda: Train.from_axles("t", [[0, 3], [6, 9]], 1e5),
        "train[t].positions_m",
        ["1-D"],
    ),
    (
        "sweep-speed-zero",
        lambda: sweep(_bridge(), _train(), [0.0], serial=True),
        "speeds_kmh[0]",
        ["got 0.0", "> 0 (km/h)"],
    ),
    (
        "sweep-speed-m/s*1000",
        lambda: sweep(_bridge(), _train(), [97000.0], serial=True),
        "speeds_kmh[0]",
        ["(0, 720]", "m/s·1000"],
    ),
    (
        "sweep-no-speeds",
        lambda: sweep(_bridge(), _train(), [], serial=True),
        "speeds_kmh",
        ["at least one speed"],
    ),
    (
        "sweep-nan-speed",
        lambda: sweep(_bridge(), _train(), [200.0, NAN], serial=True),
        "speeds_kmh[1]",
        ["got nan", "finite"],
    ),
    (
        "solve-speed-in-kmh",
        lambda: solve(_bridge(), _train(), 300.0),
        "speed_m_s",
        ["got 300.0", "(0, 200] (m/s)", "in km/h"],
    ),
    ("solve-not-a-bridge", lambda: solve(None, _train(), 50.0), "bridge", ["NoneType"]),
    (
        "solve-dt-aliases",
        lambda: solve(_bridge(), _train(), 50.0, "moving_mass", SolverSettings(time_step_s=0.05)),
        "settings.time_step_s",
        ["at most 0.002268 s", "44.08 Hz"],
    ),
    (
        "solve-element-over-span-4",
        lambda: solve(
            _bridge(),
            _train(),
            50.0,
            settings=SolverSettings(discretisation="fe", element_size_m=10.0),
        ),
        "settings.element_size_m",
        ["(0, span/4 = 8]"],
    ),
    (
        "solve-output-x-outside",
        lambda: solve(_bridge(), _train(), 50.0, "moving_mass", SolverSettings(output_x_m=(40.0,))),
        "settings.output_x_m[0]",
        ["got 40.0", "[0, 32]"],
    ),
    (
        "solve-free-vibration-huge",
        lambda: solve(
            _bridge(), _train(), 50.0, "moving_mass", SolverSettings(free_vibration_s=1e9)
        ),
        "settings.free_vibration_s",
        ["at most 5000000 time steps"],
    ),
    (
        "check-not-a-project",
        lambda: __import__("bridgecheck.analysis.pipeline", fromlist=["check"]).check({}),
        "project",
        ["got 'dict'", "load_project"],
    ),
]


@pytest.mark.parametrize("call,field,fragments", [r[1:] for r in API], ids=[r[0] for r in API])
def test_api_refuses(call, field, fragments):
    with pytest.raises(InputError) as e:
        call()
    assert e.value.field == field, str(e.value)
    for frag in fragments:
        assert frag in str(e.value), (frag, str(e.value))


# ------------------------------------------------------------------------------------ CLI
def run_main(argv: list[str]) -> int:
    """``bridgecheck.cli.main`` in-process; argparse errors exit through SystemExit(2)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


# argv built from (tmp dir, project path, missing target, existing target); the run must write
# neither target.
CLI = [
    ("trains-show-unknown", lambda d, p, new, old: ["trains", "show", "CRH4"], "trains.name"),
    (
        "trains-show-cars-zero",
        lambda d, p, new, old: ["trains", "show", "CRH3", "--cars", "0"],
        "--cars: got 0",
    ),
    (
        "trains-show-hslm-b-nan",
        lambda d, p, new, old: ["trains", "show", "HSLM-B", "--n-forces", "10", "--spacing", "nan"],
        "hslm_b.spacing_m: got nan",
    ),
    (
        "resonance-frequency-negative",
        lambda d, p, new, old: ["resonance", "--frequency", "-1", "--spacing", "26.3"],
        "--frequency: got -1.0",
    ),
    (
        "resonance-span-inf",
        lambda d, p, new, old: [
            "resonance",
            "--frequency",
            "4.9",
            "--spacing",
            "26.3",
            "--span",
            "inf",
        ],
        "--span: got inf",
    ),
    (
        "resonance-not-a-number",
        lambda d, p, new, old: ["resonance", "--frequency", "x", "--spacing", "26.3"],
        "invalid float",
    ),
    (
        "sweep-speeds-step-zero",
        lambda d, p, new, old: ["sweep", p, "--speeds", "200:220:0", "--serial", "--out", new],
        "--speeds STEP: got 0.0",
    ),
    (
        "sweep-speeds-m/s*1000",
        lambda d, p, new, old: ["sweep", p, "--speeds", "200:97000:10", "--serial", "--out", old],
        "--speeds TO: got 97000.0",
    ),
    (
        "sweep-out-is-folder",
        lambda d, p, new, old: ["sweep", p, "--serial", "--out", d],
        "--out: got",
    ),
    (
        "sweep-out-missing-folder",
        lambda d, p, new, old: ["sweep", p, "--serial", "--out", d + "/nope/x.csv"],
        "a file in an existing folder",
    ),
    (
        "sweep-workers-zero",
        lambda d, p, new, old: ["sweep", p, "--workers", "0", "--out", new],
        "--workers: got 0",
    ),
    (
        "check-json-missing-folder",
        lambda d, p, new, old: ["check", p, "--quiet", "--json", d + "/nope/x.json", "--html", new],
        "--json: got",
    ),
    (
        "check-html-is-folder",
        lambda d, p, new, old: ["check", p, "--quiet", "--json", old, "--html", d],
        "--html: got",
    ),
    (
        "check-missing-project",
        lambda d, p, new, old: ["check", d + "/none.toml", "--json", new],
        "an existing .toml file",
    ),
    (
        "check-bad-project",
        lambda d, p, new, old: ["check", d + "/bad.toml", "--quiet", "--json", old, "-o", new],
        "bridge.damping_ratio: got 2",
    ),
]


@pytest.mark.parametrize("argv,needle", [r[1:] for r in CLI], ids=[r[0] for r in CLI])
def test_cli_refuses(tmp_path, capsys, argv, needle):
    proj = tmp_path / "p.toml"
    proj.write_text(PROJECT_TOML)
    (tmp_path / "bad.toml").write_text(
        PROJECT_TOML.replace("damping_ratio = 0.01", "damping_ratio = 2")
    )
    new = tmp_path / "new.out"
    old = tmp_path / "old.out"
    old.write_bytes(b"previous results\n")
    before = sorted(p.name for p in tmp_path.iterdir())
    code = run_main(argv(str(tmp_path), str(proj), str(new), str(old)))
    err = capsys.readouterr().err
    assert code == 2
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if "error" in ln]
    assert len(lines) == 1, err
    assert needle in lines[0], err
    assert not new.exists()
    assert old.read_bytes() == b"previous results\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # no temporary files left


def test_catalogue_size():
    """At least 40 bad inputs, each with its message."""
    n = len(PROJECT) + len(TRAIN_TOML) + len(TRAIN_CSV) + len(API) + len(CLI)
    assert n >= 40, n


def test_input_error_survives_a_process_pool():
    """An InputError raised in a worker reaches the caller as itself (it used to break the pool:
    the default pickling passed only the message to InputError.__init__)."""
    import pickle

    e = InputError("a.b", 3, "x", "hint")
    e2 = pickle.loads(pickle.dumps(e))
    assert (type(e2), e2.field, e2.value, e2.allowed, e2.hint, str(e2)) == (
        InputError,
        "a.b",
        3,
        "x",
        "hint",
        str(e),
    )
    assert issubclass(InputError, BridgecheckError)
    hslm = project_from_mapping(copy.deepcopy(BASE)).trains[0]  # no vehicle data
    with pytest.raises(InputError, match="vehicle data"):
        sweep(_bridge(), hslm, [100.0, 110.0], model="sprung_mass", max_workers=2, chunk_size=1)
