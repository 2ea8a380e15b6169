"""Library trains against their source tables."""

import tomllib

import numpy as np
import pytest

from bridgecheck.errors import InputError
from bridgecheck.model.train import Train, Vehicle
from bridgecheck.model.train_library import get_train, hslm_b, list_trains, load_train_file
from bridgecheck.runtime.resources import standards_dir
from bridgecheck.units import GRAVITY_M_S2

# EN 1991-2 Table 6.3 ([EN1991-2], confidence H): N, D, d, P, axles, length, ΣP
HSLM_TABLE = {
    "HSLM-A1": (18, 18, 2.0, 170, 50, 397.525, 8500),
    "HSLM-A2": (17, 19, 3.5, 200, 48, 398.525, 9600),
    "HSLM-A3": (16, 20, 2.0, 180, 46, 397.525, 8280),
    "HSLM-A4": (15, 21, 3.0, 190, 44, 394.525, 8360),
    "HSLM-A5": (14, 22, 2.0, 170, 42, 389.525, 7140),
    "HSLM-A6": (13, 23, 2.0, 180, 40, 382.525, 7200),
    "HSLM-A7": (13, 24, 2.0, 190, 40, 397.525, 7600),
    "HSLM-A8": (12, 25, 2.5, 190, 38, 387.525, 7220),
    "HSLM-A9": (11, 26, 2.0, 210, 36, 375.525, 7560),
    "HSLM-A10": (11, 27, 2.0, 210, 36, 388.525, 7560),
}


@pytest.mark.parametrize("name", list(HSLM_TABLE))
def test_hslm_a_against_table(name):
    N, D, _d, P, axles, length, total = HSLM_TABLE[name]
    t = get_train(name)
    assert t.n_axles == axles == 2 * N + 14
    # lengths are sums of the tabulated gaps: exact to float rounding (1e-9 m)
    assert t.length_m == pytest.approx(length, abs=1e-9)
    assert t.length_m == pytest.approx(37.525 + (N + 2) * D, abs=1e-9)
    assert t.total_load_n == pytest.approx(total * 1e3, rel=1e-12)
    assert np.all(t.loads_n == P * 1e3)
    assert t.characteristic_length_m == D
    # symmetric layout
    np.testing.assert_allclose(t.positions_m, t.length_m - t.positions_m[::-1], atol=1e-9)


def test_hslm_a1_first_axles_match_caldintav():
    # [EN1991-2] Figure 6.13 layout: 0, 3, 14, 17, 20.525, 22.525, 35.7625, 37.7625, 53.7625
    # (CALDINTAV a01.def)
    p = get_train("HSLM-A1").positions_m[:9]
    np.testing.assert_allclose(
        p, [0, 3, 14, 17, 20.525, 22.525, 35.7625, 37.7625, 53.7625], atol=1e-9
    )


def test_hslm_b():
    t = hslm_b(12, 3.0)
    assert t.n_axles == 12 and t.length_m == pytest.approx(33.0)
    assert np.all(t.loads_n == 170e3)
    assert "Figure 6.14" in t.source
    with pytest.raises(InputError):
        get_train("HSLM-B")


def test_crh3_paper_vehicle_table2():
    t = get_train("CRH3")
    assert len(t.vehicles) == 8 and t.n_axles == 32
    v = t.vehicles[0]
    # paper Table 2, per side values doubled for the planar model
    assert (v.length_m, v.bogie_spacing_m, v.wheelbase_m) == (26.3, 18.0, 2.5)
    assert (v.wheelset_mass_kg, v.bogie_mass_kg, v.bogie_pitch_inertia_kgm2) == (2200, 3400, 6800)
    assert (v.body_mass_kg, v.body_pitch_inertia_kgm2) == (42400, 2.74e6)
    assert v.primary_stiffness_n_per_m == 2 * 1.04e6 and v.primary_damping_ns_per_m == 2 * 40e3
    assert v.secondary_stiffness_n_per_m == 2 * 0.4e6 and v.secondary_damping_ns_per_m == 2 * 45e3
    # axle load = car mass × g / 4 = 58 000 × 9.81 / 4
    assert v.total_mass_kg == 58000
    np.testing.assert_allclose(t.loads_n, 58000 * GRAVITY_M_S2 / 4)
    # geometry: first car axles at 0, 2.5, 18, 20.5; next car starts 26.3 m later
    np.testing.assert_allclose(
        t.positions_m[:8], [0, 2.5, 18, 20.5, 26.3, 28.8, 44.3, 46.8], atol=1e-12
    )
    assert t.length_m == pytest.approx(7 * 26.3 + 20.5)
    assert t.characteristic_length_m == 26.3
    assert "paper" in t.notes.lower()


def test_crh3_reference_values_of_the_file():
    """The [reference] table of crh3_paper.toml (car mass and axle load derived from the paper's
    Table 2, printed to 1 N) against the built train: mass exact, load to half a printed digit."""
    with open(standards_dir() / "trains" / "crh3_paper.toml", "rb") as fh:
        r = tomllib.load(fh)["reference"]
    one = get_train("CRH3", cars=1)
    assert one.vehicles[0].total_mass_kg == r["car_mass_kg"]
    assert one.n_axles == r["axles_per_car"]
    np.testing.assert_allclose(one.loads_n, r["static_axle_load_kn"] * 1e3, rtol=0, atol=0.5)


def test_crh3_cars_configurable():
    assert get_train("CRH3", cars=3).n_axles == 12
    with pytest.raises(InputError) as e:
        get_train("CRH3", cars=0)
    assert e.value.field == "trains.cars"


def test_suspension_defaults():
    s = get_train("CRH3", cars=1).suspension()
    np.testing.assert_allclose(s.unsprung_kg, 2200)
    np.testing.assert_allclose(s.sprung_kg, 58000 / 4 - 2200)
    np.testing.assert_allclose(s.stiffness_n_per_m, 2.08e6)
    with pytest.raises(InputError):
        get_train("HSLM-A1").suspension()


def test_unknown_train_suggests():
    with pytest.raises(InputError) as e:
        get_train("HSLM-A11")
    assert "HSLM-A1" in str(e.value)


def test_library_lists_every_kind():
    names = list_trains()
    assert "CRH3" in names and "HSLM-A10" in names and "HSLM-B" in names


def test_mirrored_train():
    t = get_train("CRH3", cars=2)
    m = t.mirrored()
    np.testing.assert_allclose(m.positions_m, t.length_m - t.positions_m[::-1], atol=1e-12)
    assert m.mirrored().axle_positions_m == pytest.approx(t.axle_positions_m)


# ------------------------------------------------------------------ user files
def test_user_csv(tmp_path):
    f = tmp_path / "mine.csv"
    f.write_text("# my train\naxle,position_m,load_kn\n1,0,200\n2,3.0,200\n3,15,180\n")
    t = load_train_file(f)
    assert t.n_axles == 3 and t.loads_n[2] == 180e3


def test_user_toml_vehicle(tmp_path):
    f = tmp_path / "car.toml"
    f.write_text("""schema = 1
[train]
name = "my car"
characteristic_length_m = 25.0
[vehicles.c]
length_m = 25.0
bogie_spacing_m = 17.5
wheelbase_m = 2.5
body_mass_kg = 40000
body_pitch_inertia_kgm2 = 2.0e6
bogie_mass_kg = 3000
bogie_pitch_inertia_kgm2 = 2000
wheelset_mass_kg = 1800
primary_stiffness_per_side_n_per_m = 1.0e6
primary_damping_per_side_ns_per_m = 1.0e4
secondary_stiffness_per_side_n_per_m = 3.0e5
secondary_damping_per_side_ns_per_m = 2.0e4
[formation]
cars = ["c", "c"]
""")
    t = load_train_file(f)
    assert t.n_axles == 8 and t.has_vehicle_data


BAD_CSV = [
    ("position_m,load\n0,1\n", "columns"),
    ("position_m,load_kn\n0,100\n0,100\n", "position_m"),
    ("position_m,load_kn\n0,100\n5,-3\n", "load_kn"),
    ("position_m,load_kn\n0,abc\n", "load_kn"),
    ("position_m,load_kn\n", "(no rows)"),
    ("position_m,load_kn\n0,100\n4,200000\n", "load_kn"),
    ("position_m,load_kn\n3,100\n1,100\n", "position_m"),
]


@pytest.mark.parametrize("text,needle", BAD_CSV)
def test_bad_csv_trains(tmp_path, text, needle):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(InputError) as e:
        load_train_file(f)
    assert needle in str(e.value)


BAD_TOML = [
    ("schema = 2\n[train]\nname='x'\n[axles]\npositions_m=[0]\nloads_kn=[1]\n", "schema"),
    ("[train]\nname='x'\n", "exactly one of"),
    ("[train]\nname='x'\n[axles]\npositions_m=[0, 1]\nloads_kn=[1]\n", "axles.loads_kn"),
    ("[train]\nname='x'\n[axles]\npositons_m=[0]\nloads_kn=[1]\n", "did you mean 'positions_m'"),
    (
        "[train]\nname='x'\nconfidence='Z'\n[axles]\npositions_m=[0]\nloads_kn=[1]\n",
        "train.confidence",
    ),
    ("[train]\nname='x'\n[axles]\npositions_m=[]\nloads_kn=[]\n", "positions_m"),
    ("[train\nname='x'\n", "invalid TOML"),
    ("[train]\nname='x'\n[vehicles.a]\nlength_m=25\n[formation]\nrepeat='a'\n", "bogie_spacing_m"),
    (
        "[train]\nname='x'\n[vehicles.a]\n"
        + "\n".join(
            f"{k}={x}"
            for k, x in dict(
                length_m=25,
                bogie_spacing_m=17.5,
                wheelbase_m=2.5,
                body_mass_kg=4e4,
                body_pitch_inertia_kgm2=2e6,
                bogie_mass_kg=3e3,
                bogie_pitch_inertia_kgm2=2e3,
                wheelset_mass_kg=1.8e3,
                primary_stiffness_per_side_n_per_m=1e6,
                primary_damping_per_side_ns_per_m=1e4,
                secondary_stiffness_per_side_n_per_m=3e5,
                secondary_damping_per_side_ns_per_m=2e4,
            ).items()
        )
        + "\n[formation]\nrepeat='b'\n",
        "formation.repeat",
    ),
]


@pytest.mark.parametrize("text,needle", BAD_TOML)
def test_bad_toml_trains(tmp_path, text, needle):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(InputError) as e:
        load_train_file(f)
    assert needle in str(e.value)


def test_vehicle_geometry_validation():
    with pytest.raises(InputError) as e:
        Vehicle("v", 20.0, 18.0, 2.5, 1, 1, 1, 1, 1, 1, 0, 1, 0)
    assert "length_m" in e.value.field


def test_train_validation():
    with pytest.raises(InputError):
        Train(name="t", axle_positions_m=(0.0, -1.0), axle_loads_n=(1.0, 1.0))
    with pytest.raises(InputError):
        Train(name="t", axle_positions_m=(), axle_loads_n=())
    with pytest.raises(InputError):
        Train(name="t", axle_positions_m=(0.0,), axle_loads_n=(float("inf"),))
