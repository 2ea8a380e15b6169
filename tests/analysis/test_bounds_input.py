"""``[bridge.bounds]``: its keys, the ballast form, bad inputs (one line naming the field, CLI exit
status 2) and the ``check --json`` additions (``cases``, ``governing_case``)."""

import copy
import json

import pytest

from bridgecheck.analysis.bounds import LEVELS
from bridgecheck.cli.app import main
from bridgecheck.errors import InputError
from bridgecheck.model import bounds as MB
from bridgecheck.model.project import project_from_mapping
from bridgecheck.rules.data import builtin_value
from bridgecheck.units import GRAVITY_M_S2

from _support.bounds_projects import SMALL, with_bounds

M0 = SMALL["bridge"]["mass_kg_per_m"]

#: The same project as SMALL, as TOML, for the CLI.
TOML = """
[bridge]
span_m = 20.0
E_Pa = 3.45e10
I_m4 = 0.80
mass_kg_per_m = 17000.0
damping_ratio = 0.01
type = "prestressed_concrete"
[bridge.bounds]
{bounds}
[[trains]]
name = "HSLM-A1"
[analysis]
speeds_kmh = {{ from = 280, to = 360, step = 10 }}
max_line_speed_kmh = 300
standards = ["EN1991-2", "EN1990-A2"]
[solver]
serial = true
"""


# ------------------------------------------------------------------------------ ballast form
def test_ballast_bounds_follow_the_share_density_and_depth():
    """m = m̄(1 − s) + m̄·s·(ρ/ρ₀)(h/h₀): lower (ρ_lo, (1 − 0.3)h₀), upper (ρ_hi, (1 + 0.3)h₀ +
    lift), with ρ₀ = 20 kN/m³ / g and the ±30 % depth from standards (both tagged L)."""
    b = {
        "ballast_share": 0.4,
        "ballast_density_kg_m3": [1700.0, 2100.0],
        "ballast_depth_m": 0.5,
        "track_lift_m": 0.1,
    }
    p = project_from_mapping(with_bounds(b))
    rho0 = 20e3 / GRAVITY_M_S2
    lower = M0 * 0.6 + M0 * 0.4 * (1700.0 / rho0) * 0.7
    upper = M0 * 0.6 + M0 * 0.4 * (2100.0 / rho0) * (1.3 + 0.1 / 0.5)
    assert p.bounds.mass.lower == pytest.approx(lower, rel=1e-14)
    assert p.bounds.mass.upper == pytest.approx(upper, rel=1e-14)
    assert p.bounds.mass.nominal == M0
    assert {d.key for d in p.bounds.data_values} == set(MB.DATA_KEYS.values())
    assert p.bounds.confidence == "L"  # recalled values: shown as unverified
    assert builtin_value(MB.DATA_KEYS["ballast_depth_deviation"]).si == pytest.approx(0.3)


def test_ballast_form_without_densities_varies_the_depth_only_and_may_set_its_own_numbers():
    p = project_from_mapping(with_bounds({"ballast_share": 0.5, "ballast_depth_deviation": 0.2}))
    assert (p.bounds.mass.lower, p.bounds.mass.upper) == pytest.approx((0.9 * M0, 1.1 * M0))
    assert p.bounds.data_values == ()  # nothing read from standards


# ------------------------------------------------------------------------------ bad inputs
#: (id, [bridge.bounds], the key the error names ("" for the table itself), message fragment)
BAD = [
    ("lower-above-upper", {"mass_kg_per_m": [19000.0, 15000.0]}, "mass_kg_per_m", "lower ≤ upper"),
    (
        "nominal-outside",
        {"mass_kg_per_m": [17500.0, 19000.0]},
        "mass_kg_per_m",
        "contain the nominal mass 17000",
    ),
    ("ei-outside", {"EI_Nm2": [3.0e10, 3.5e10]}, "EI_Nm2", "contain the nominal"),
    ("damping-outside", {"damping_ratio": [0.012, 0.02]}, "damping_ratio", "contain the nominal"),
    ("damping-percent", {"damping_ratio": [1, 2]}, "damping_ratio", "[0, 0.2]"),
    ("one-number", {"mass_kg_per_m": 17000.0}, "mass_kg_per_m", "[lower, upper]"),
    ("three-numbers", {"EI_Nm2": [1e10, 2e10, 3e10]}, "EI_Nm2", "[lower, upper]"),
    (
        "unknown-key",
        {"mass_kg_per_m": [15000.0, 19000.0], "damping": [0.005, 0.01]},
        "damping",
        "did you mean 'damping_ratio'?",
    ),
    ("no-input", {}, "", "at least one of"),
    ("both-stiffness", {"EI_Nm2": [2e10, 3e10], "E_Pa": [3e10, 4e10]}, "E_Pa", "not both"),
    (
        "mass-and-ballast",
        {"mass_kg_per_m": [15000.0, 19000.0], "ballast_share": 0.3},
        "ballast_share",
        "not both",
    ),
    (
        "ballast-no-share",
        {"ballast_density_kg_m3": [1700.0, 2100.0]},
        "ballast_share",
        "share of the nominal mass",
    ),
    (
        "density-outside",
        {"ballast_share": 0.3, "ballast_density_kg_m3": [2100.0, 2300.0]},
        "ballast_density_kg_m3",
        "contain the nominal ballast density",
    ),
    (
        "lift-no-depth",
        {"ballast_share": 0.3, "track_lift_m": 0.1},
        "ballast_depth_m",
        "track_lift_m",
    ),
    (
        "f1-outside",
        {"mass_kg_per_m": [15000.0, 19000.0], "first_frequency_hz": [4.9, 5.1]},
        "first_frequency_hz",
        "the bounds give 4.733 … 5.327 Hz",
    ),
]


@pytest.mark.parametrize("bounds,field,fragment", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_bounds_name_the_field(bounds, field, fragment):
    field = "bridge.bounds" + (f".{field}" if field else "")
    with pytest.raises(InputError) as e:
        project_from_mapping(with_bounds(bounds))
    assert e.value.field == field
    assert fragment in str(e.value) and "\n" not in str(e.value)


def test_e_bounds_need_e_and_i_in_the_bridge():
    m = with_bounds({"E_Pa": [3e10, 4e10]})
    for k in ("E_Pa", "I_m4"):
        del m["bridge"][k]
    m["bridge"]["EI_Nm2"] = 2.76e10
    with pytest.raises(InputError, match=r"bridge\.bounds\.E_Pa: .*bound EI_Nm2 instead"):
        project_from_mapping(m)


def test_the_first_frequency_range_rule_accepts_f1_within_one_percent():
    """Every bound combination's f1 within the stated range, widened by 1 % (the [bridge]
    mass–frequency tolerance): 4.733 … 5.327 Hz fits [4.75, 5.3]."""
    p = project_from_mapping(
        with_bounds({"mass_kg_per_m": [15000.0, 19000.0], "first_frequency_hz": [4.75, 5.3]})
    )
    assert p.bounds.first_frequency_hz == (4.75, 5.3)


def test_a_too_coarse_time_step_for_the_stiffest_case_is_refused():
    """The time-step rule of [solver] applies to the fastest bound combination: 1 ms is fine
    for the nominal bridge (f3 = 45 Hz), not with EI × 100 (f3 = 450 Hz)."""
    plain = copy.deepcopy(SMALL)
    plain["solver"]["time_step_s"] = 0.001
    project_from_mapping(plain)
    bounded = with_bounds({"EI_Nm2": [2.0e10, 2.76e12]}, base=plain)
    with pytest.raises(InputError, match=r"solver\.time_step_s"):
        project_from_mapping(bounded)


@pytest.mark.parametrize("bounds,field", [(b[1], b[2]) for b in BAD[:4] + BAD[7:8] + BAD[-1:]])
def test_the_cli_refuses_bad_bounds_in_one_line_with_exit_status_2(tmp_path, capsys, bounds, field):
    field = f"bridge.bounds.{field}"
    text = "\n".join(f"{k} = {json.dumps(val)}" for k, val in bounds.items())
    path = tmp_path / "p.toml"
    path.write_text(TOML.format(bounds=text), encoding="utf-8")
    out = tmp_path / "r.json"
    code = main(["check", str(path), "--quiet", "--json", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and field + ":" in lines[0], err
    assert not out.exists()


# ------------------------------------------------------------------------------ JSON
def _json(tmp_path, bounds_text):
    path = tmp_path / "p.toml"
    text = TOML.format(bounds=bounds_text)
    if not bounds_text:
        text = text.replace("[bridge.bounds]\n", "")
    path.write_text(text, encoding="utf-8")
    out = tmp_path / "r.json"
    assert main(["check", str(path), "--quiet", "--json", str(out)]) in (0, 1)
    return json.loads(out.read_text(encoding="utf-8"))


def _all_results(results):
    for r in results:
        yield r
        yield from _all_results(r["sub_results"])


def test_json_lists_the_cases_and_every_result_carries_its_governing_case(tmp_path):
    d = _json(tmp_path, "mass_kg_per_m = [15000.0, 19000.0]\nE_Pa = [3.2e10, 3.6e10]")
    names = [c["name"] for c in d["cases"]]
    assert names[0] == "nominal" and len(names) == len(set(names)) >= 9
    assert {c["kind"] for c in d["cases"]} >= {"nominal", "corner", "one-at-a-time"}
    for r in _all_results(d["results"]):
        assert set(r["governing_case"]) == {"mass_kg_per_m", "E_Pa"}, r["rule_id"]
        assert set(r["governing_case"].values()) <= set(LEVELS)
    deck = next(r for r in d["results"] if r["rule_id"] == "en1990-a2:A2.4.4.2.1")
    case = next(c for c in d["cases"] if c["name"] == deck["governing"]["case"])
    assert case["levels"] == deck["governing_case"]
    assert {row["case"] for row in d["envelope"]} == set(names)
    assert set(d["envelope_governing"]) == {"daf", "max_displacement_mm", "max_acceleration_ms2"}


def test_json_without_bounds_has_the_nominal_case_only(tmp_path):
    d = _json(tmp_path, "")
    assert [c["name"] for c in d["cases"]] == ["nominal"]
    assert all(r["governing_case"] == {} for r in _all_results(d["results"]))
    assert "envelope" not in d
