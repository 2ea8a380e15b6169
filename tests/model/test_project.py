"""Project loader: the bundled examples load; every bad input names its field."""

import re
from pathlib import Path

import pytest

from bridgecheck.errors import InputError
from bridgecheck.model.project import default_speed_range_kmh, load_project, project_from_mapping

from _support.projects import PAPER_GIRDER
from _support.standards_copy import changed_standards

ROOT = Path(__file__).resolve().parents[2]


def base() -> dict:
    return {
        "bridge": {"name": "b", **PAPER_GIRDER},
        "trains": [{"name": "CRH3", "cars": 8}],
        "analysis": {
            "speeds_kmh": {"from": 50, "to": 500, "step": 1},
            "max_line_speed_kmh": 350,
            "model": "corrected_moving_load",
            "cross_check": "vbi",
            "standards": ["EN1991-2", "EN1990-A2"],
        },
    }


def test_paper_example_loads():
    p = load_project(ROOT / "examples" / "crh3_32m.toml")
    assert p.bridge.span_m == 32.0 and p.bridge.first_frequency_hz == pytest.approx(4.898)
    assert p.trains[0].name == "CRH3" and len(p.trains[0].vehicles) == 8
    assert p.analysis.speeds_kmh[0] == 50 and p.analysis.speeds_kmh[-1] == 500
    assert len(p.analysis.speeds) == 451
    assert p.analysis.cross_check == "vbi"
    assert len(p.input_hash) == 64


def test_all_examples_load():
    for f in sorted((ROOT / "examples").glob("*.toml")):
        load_project(f)


def test_default_speeds_follow_en1991_2():
    d = base()
    del d["analysis"]["speeds_kmh"]
    p = project_from_mapping(d)
    # EN 1991-2 6.4.6.2: from 40 m/s (144 km/h) up to 1.2 × 350 = 420 km/h
    assert p.analysis.speeds_kmh[0] == 144.0 and p.analysis.speeds_kmh[-1] == pytest.approx(420.0)


def test_train_file_relative_to_project(tmp_path):
    (tmp_path / "t.csv").write_text("position_m,load_kn\n0,200\n3,200\n")
    d = base()
    d["trains"] = [{"name": "t.csv"}]
    p = project_from_mapping(d, base_dir=tmp_path)
    assert p.trains[0].n_axles == 2


def _set(d, path, value):
    cur = d
    keys = path.split(".")
    for k in keys[:-1]:
        cur = cur[int(k)] if k.isdigit() else cur[k]
    if value is KeyError:
        del cur[keys[-1]]
    else:
        cur[keys[-1]] = value


BAD = [
    ("bridge.span_m", -1, "bridge.span_m"),
    ("bridge.span_m", KeyError, "bridge.span_m"),
    ("bridge.span_m", "32", "bridge.span_m"),
    ("bridge.spam_m", 3, "did you mean 'span_m'"),
    ("bridge.damping_ratio", 2, "bridge.damping_ratio"),
    ("bridge.track", "ballastd", "did you mean 'ballasted'"),
    ("bridge.first_frequency_hz", 0, "bridge.first_frequency_hz"),
    ("trains", [], "trains"),
    ("trains.0.name", "CRH4", "trains[0].name"),
    ("trains.0.cars", 0, "trains[0].cars"),
    ("trains.0.colour", "red", "trains[0].colour"),
    ("analysis.model", "vbl", "did you mean 'vbi'"),
    ("analysis.cross_check", "fe", "analysis.cross_check"),
    ("analysis.speeds_kmh", {"from": 0, "to": 500, "step": 1}, "analysis.speeds_kmh.from"),
    ("analysis.speeds_kmh", {"from": 100, "to": 50, "step": 1}, "analysis.speeds_kmh.to"),
    ("analysis.speeds_kmh", {"from": 50, "to": 5000, "step": 1}, "analysis.speeds_kmh.to"),
    ("analysis.speeds_kmh", {"from": 50, "to": 500, "step": 0.001}, "analysis.speeds_kmh.step"),
    ("analysis.speeds_kmh", {"from": 50, "to": 500}, "analysis.speeds_kmh.step"),
    ("analysis.speeds_kmh", [], "analysis.speeds_kmh"),
    ("analysis.speeds_kmh", "fast", "analysis.speeds_kmh"),
    ("analysis.max_line_speed_kmh", KeyError, "analysis.max_line_speed_kmh"),
    ("analysis.max_line_speed_kmh", float("nan"), "analysis.max_line_speed_kmh"),
    ("analysis.standards", [], "analysis.standards"),
    ("analysis.speed", 3, "analysis.speed"),
    ("extra", {}, "extra"),
]


@pytest.mark.parametrize("path,value,needle", BAD)
def test_bad_project_inputs(path, value, needle):
    d = base()
    _set(d, path, value)
    with pytest.raises(InputError) as e:
        project_from_mapping(d)
    assert needle in str(e.value)


def test_unreadable_and_invalid_files(tmp_path):
    with pytest.raises(InputError, match=r"an existing \.toml file"):
        load_project(tmp_path / "missing.toml")
    f = tmp_path / "bad.toml"
    f.write_text("[bridge\n")
    with pytest.raises(InputError, match="invalid TOML"):
        load_project(f)


def test_default_speed_range_reads_the_standards_values(tmp_path):
    # EN 1991-2 6.4.6.2 numbers live in standards/en1991-2: change both and the range follows
    changes = {"en1991-2/speeds.min_speed": 45.0, "en1991-2/speeds.design_speed_factor": 1.25}
    d = base()
    del d["analysis"]["speeds_kmh"]
    with changed_standards(tmp_path, changes):
        p = project_from_mapping(d)
        assert default_speed_range_kmh(350.0) == pytest.approx((162.0, 437.5), rel=1e-12)
    # 45 m/s = 162 km/h; 1.25 × 350 = 437.5 km/h, appended as the last speed (1 km/h steps)
    assert p.analysis.speeds_kmh[0] == pytest.approx(162.0, rel=1e-12)
    assert p.analysis.speeds_kmh[-1] == pytest.approx(437.5, rel=1e-12)
    assert default_speed_range_kmh(350.0) == pytest.approx((144.0, 420.0), rel=1e-12)


def test_max_line_speed_limit_and_message_follow_the_design_speed_factor(tmp_path):
    d = base()
    del d["analysis"]["max_line_speed_kmh"]
    with changed_standards(tmp_path, {"en1991-2/speeds.design_speed_factor": 1.25}):
        with pytest.raises(InputError, match=r"checks go to 1\.25×"):
            project_from_mapping(d)
        d["analysis"]["max_line_speed_kmh"] = 577.0  # above 720 / 1.25 = 576 km/h
        with pytest.raises(InputError, match=r"analysis\.max_line_speed_kmh"):
            project_from_mapping(d)
    d["analysis"]["max_line_speed_kmh"] = 577.0  # 577 ≤ 720 / 1.2 = 600: accepted
    assert project_from_mapping(d).analysis.max_line_speed_kmh == 577.0


@pytest.mark.parametrize(
    ("section", "key", "default_key"),
    [
        ("corrected_model", "band_low", "paper/corrected_model.band_high"),
        ("cross_check", "band_low", "paper/cross_check.band_high"),
    ],
)
def test_a_single_band_end_is_checked_against_the_standards_default(
    tmp_path, section, key, default_key
):
    d = base()
    d[section] = {key: 1.3}  # above both built-in upper ends (1.05 and 1.2)
    with pytest.raises(InputError, match=re.escape(f"{section}.band_high")):
        project_from_mapping(d)
    with changed_standards(tmp_path, {default_key: 1.4}):
        assert getattr(project_from_mapping(d), section)[key] == 1.3
