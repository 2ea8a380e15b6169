"""The project file's ``[irregularity]`` table: what it gives the pipeline and what it refuses."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from bridgecheck.errors import InputError
from bridgecheck.irregularity import IrregularitySpec, path_range, sample, settling_time_s
from bridgecheck.model.project import load_project, project_from_mapping

from _support.projects import BASE, PROJECT_TOML


def _mapping(irr: dict | None) -> dict:
    m = copy.deepcopy(BASE)
    m["trains"] = [{"name": "CRH3", "cars": 2}]
    if irr is not None:
        m["irregularity"] = irr
    return m


def test_spectrum_section_gives_a_frozen_spec_and_leaves_the_solver_alone():
    p = project_from_mapping(
        _mapping({"spectrum": "german-low", "wavelengths_m": [1, 120], "samples": 12, "seed": 3})
    )
    spec = p.irregularity
    assert isinstance(spec, IrregularitySpec)
    assert (spec.spectrum, spec.wavelengths_m, spec.samples, spec.seed) == (
        "german-low",
        (1.0, 120.0),
        12,
        3,
    )
    assert spec.seeds == tuple(range(3, 15)) and spec.approach_m is None
    assert p.solver.irregularity is None  # the pipeline adds a profile where it runs on one
    with pytest.raises(AttributeError):
        spec.samples = 1  # type: ignore[misc]


def test_defaults_and_no_section():
    assert project_from_mapping(_mapping(None)).irregularity is None
    spec = project_from_mapping(_mapping({"spectrum": "german-high"})).irregularity
    assert spec.wavelengths_m == (1.0, 120.0) and spec.samples == 20 and spec.seed == 0


def _profile_file(tmp_path, x_from=-400.0, x_to=300.0, text=None):
    f = tmp_path / "rail.csv"
    if text is None:
        text = sample("german-low", x_from, x_to, (2.0, 120.0), seed=1).to_csv()
    f.write_text(text)
    return f


def test_profile_section_reads_the_file_relative_to_the_project(tmp_path):
    _profile_file(tmp_path)
    toml = PROJECT_TOML.replace('name = "HSLM-A1"', 'name = "CRH3"\ncars = 2')
    toml += '[irregularity]\nprofile = "rail.csv"\nwavelengths_m = [2, 120]\napproach_m = 60\n'
    (tmp_path / "p.toml").write_text(toml)
    p = load_project(tmp_path / "p.toml")
    spec = p.irregularity
    assert spec.profile is not None and spec.n_samples == 1 and spec.origin == "rail.csv"
    assert spec.profile.shortest_wavelength_m == 2.0 and spec.approach_m == 60.0
    # the profile file is part of the input hash
    h0 = p.input_hash
    _profile_file(tmp_path, text=sample("german-low", -400.0, 300.0, seed=2).to_csv())
    assert load_project(tmp_path / "p.toml").input_hash != h0


def test_a_profile_must_cover_the_path(tmp_path):
    _profile_file(tmp_path, -50.0, 300.0)
    toml = PROJECT_TOML.replace('name = "HSLM-A1"', 'name = "CRH3"\ncars = 2')
    (tmp_path / "p.toml").write_text(toml + '[irregularity]\nprofile = "rail.csv"\n')
    with pytest.raises(InputError, match=r"irregularity\.profile") as e:
        load_project(tmp_path / "p.toml")
    assert "covering the path" in str(e.value)


def test_the_path_is_the_longest_approach_to_the_end_of_the_fastest_run():
    """From the last axle at the start of the longest approach (4τ·v_max) to the first axle at
    the end of the fastest run (deck + train + v_max · 2/f1), 2 m margins."""
    p = project_from_mapping(_mapping(None))
    tr, v = p.trains[0], float(np.max(p.analysis.speeds_m_s))
    spec = IrregularitySpec(spectrum="german-low")
    lo, hi = path_range(p.bridge, tr, p.analysis.speeds_m_s, spec, p.solver)
    assert lo == pytest.approx(-4 * settling_time_s(tr) * v - tr.length_m - 2.0)
    free = 2.0 / p.bridge.first_frequency_hz
    assert hi == pytest.approx(p.bridge.span_m + tr.length_m + v * free + 2.0)


BAD = [
    ({"spectrum": "german-lo"}, "irregularity.spectrum", "german-low"),
    ({"spectrum": "german-low", "profile": "a.csv"}, "irregularity", "either profile"),
    ({"samples": 3}, "irregularity", "either profile"),
    ({"spectrum": "german-low", "samples": 0}, "irregularity.samples", "[1, 1000]"),
    ({"spectrum": "german-low", "samples": 2.5}, "irregularity.samples", "integer"),
    ({"spectrum": "german-low", "seed": -1}, "irregularity.seed", "got -1"),
    ({"spectrum": "china-ballastless"}, "irregularity.wavelengths_m", "2–200 m"),
    (
        {"spectrum": "german-low", "wavelengths_m": [1, 500]},
        "irregularity.wavelengths_m",
        "0.5–200",
    ),
    ({"spectrum": "german-low", "wavelengths_m": [1]}, "irregularity.wavelengths_m", "[min, max]"),
    ({"spectrum": "german-low", "wavelengths_m": [0, 120]}, "irregularity.wavelengths_m[0]", "> 0"),
    ({"spectrum": "german-low", "approach_m": -5}, "irregularity.approach_m", "got -5"),
    ({"spectrum": "german-low", "seeds": 1}, "irregularity.seeds", "did you mean 'seed'?"),
    ({"profile": "missing.csv"}, "irregularity.profile", "an existing CSV file"),
]


@pytest.mark.parametrize("irr, field, fragment", BAD)
def test_bad_sections_are_one_line(irr, field, fragment):
    with pytest.raises(InputError) as e:
        project_from_mapping(_mapping(irr))
    assert e.value.field == field and fragment in str(e.value) and "\n" not in str(e.value)


@pytest.mark.parametrize(
    "text, field, fragment",
    [
        ("x_m,elevation_mm\n0,1\n1,2\n1,3\n2,1\n", "irregularity.profile.x_m[2]", "repeated"),
        ("x_m,elevation_mm\n0,1\n2,2\n1,3\n3,1\n", "irregularity.profile.x_m[2]", "decreasing"),
        (
            "x_m,elevation_mm\n0,1\n1,nan\n2,1\n3,0\n",
            "irregularity.profile.elevation_m[1]",
            "finite",
        ),
        (
            "x_m,elevation_mm\n0,1\n1,2\n2,3e5\n3,0\n",
            "irregularity.profile.elevation_m[2]",
            "in mm?",
        ),
    ],
)
def test_bad_profile_files_name_the_field(tmp_path, text, field, fragment):
    _profile_file(tmp_path, text=text)
    m = _mapping({"profile": "rail.csv"})
    with pytest.raises(InputError) as e:
        project_from_mapping(m, base_dir=tmp_path)
    assert e.value.field == field and fragment in str(e.value)


def test_samples_and_seed_belong_to_a_spectrum(tmp_path):
    _profile_file(tmp_path)
    with pytest.raises(InputError, match="only with spectrum"):
        project_from_mapping(_mapping({"profile": "rail.csv", "samples": 5}), base_dir=tmp_path)
