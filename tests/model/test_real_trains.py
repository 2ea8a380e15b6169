"""Real trains of the library (standards/trains/real/*.toml) against their source tables.

Sources (read with the corpus tools, numbers only):
- [TTB] github DanielCanteroNTNU/TTB-2D @ 2b414dd: TrainProp_AVE_S103_ICE3_Velaro_E_C1.m, _C2367.m,
  _C45.m, _C8.m (Goicolea 2014, oa.upm.es/43946), TrainProp_ShinkansenS300.m (Wu & Yang 2003);
  B43_ModelGeometry.m (how Body.L / Body.Le / Bogie.L place the axles: Le = bogie pivot to car end).
- [XC] github xcfem/xc @ 02e597d: python_modules/actions/railway_traffic/IAPF_rail_load_models.py
  (cargasTrenICE2, cargasTrenTalgo350; IAPF Annex C.2).
- [DW103] de.wikipedia "RENFE-Baureihe 103": Drehzapfenabstand 17 375 mm, Drehgestellachsstand
  2500 mm, Länge über Kupplung ca. 200,3 m.  [DW402] bahn-seminar.info / de.wikipedia Baureihe 402:
  Mittelwagen 26 400 mm, Triebkopf-Achsstand 3000 mm.  [DW102] de.wikipedia "RENFE-Baureihe 102":
  Drehzapfenabstand 11 000 mm, Drehgestellachsstand 2650 mm, Radsatzfahrmasse 17 t.
- [DC6] a summary of the [TTB] AVE data printed to 0.1 kN / 0.1 t (the project's research notes).

Tolerances: source numbers are decimal with at most 3 decimals; sums of them are compared with
1e-9 (float round-off only, the arithmetic is exact in decimal) unless a value is *printed rounded*
in its source, in which case half a unit of the last printed digit is used and said so.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.errors import InputError
from bridgecheck.model.train_library import get_train, list_trains, load_train_file
from bridgecheck.units import GRAVITY_M_S2

REAL = Path(__file__).resolve().parents[2] / "standards" / "trains" / "real"
FILES = {
    "AVE-S103": REAL / "ave_s103_velaro_e.toml",
    "ICE2": REAL / "ice2_iapf.toml",
    "Talgo-350": REAL / "talgo350_iapf.toml",
    "Shinkansen-S300": REAL / "shinkansen_s300.toml",
}
EXACT = 1e-9  # float round-off of exact decimal sums


def ref(name: str) -> dict:
    with open(FILES[name], "rb") as fh:
        return tomllib.load(fh)["reference"]


# ------------------------------------------------------------------ every file
@pytest.mark.parametrize("name", sorted(FILES))
def test_file_parses_and_builds_a_valid_train(name: str) -> None:
    path = FILES[name]
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    assert data["schema"] == 1
    head = data["train"]
    assert head["name"] == name and head["kind"] == "real"
    assert head["confidence"] in ("H", "M", "L")
    # the citation names the repository and the file the numbers were read from
    assert ("TTB-2D" in head["source"]) or ("xcfem/xc" in head["source"])
    assert ".m" in head["source"] or ".py" in head["source"]
    t_file = load_train_file(path)
    t_lib = get_train(name)
    assert t_lib.name == name and t_lib.kind == "real"
    assert t_file.axle_positions_m == t_lib.axle_positions_m
    assert t_file.axle_loads_n == t_lib.axle_loads_n
    assert t_lib.characteristic_length_m == head["characteristic_length_m"]
    assert t_lib.notes and t_lib.source


def test_library_lists_every_real_train_once() -> None:
    names = list_trains()
    for n in FILES:
        assert names.count(n) == 1
    assert len({n.upper() for n in names}) == len(names)


# ------------------------------------------------------------------ AVE S103 / Velaro E
def _ttb_axles(le_front, le_back, body_l, bogie_l):
    """Axle positions from the TTB-2D geometry rule (B43_ModelGeometry.m), written independently of
    Vehicle.axle_offsets_m: a car's axles at [0, b, L, L + b] from its first axle; the next car's
    first axle is b/2 + L + Le_back(prev) + Le_front(next) - b/2 behind the previous car's first."""
    first, pos = 0.0, []
    for k in range(len(le_front)):
        if k > 0:
            first += bogie_l / 2 + body_l + le_back[k - 1] + le_front[k] - bogie_l / 2
        pos += [
            first,
            first + bogie_l,
            first + bogie_l / 2 + body_l - bogie_l / 2,
            first + bogie_l / 2 + body_l + bogie_l / 2,
        ]
    return np.array(pos)


def test_ave_axle_count_and_positions_follow_the_ttb_geometry() -> None:
    r = ref("AVE-S103")
    t = get_train("AVE-S103")
    assert t.n_axles == r["axles"] == 32  # [TTB] 8 files x Wheels.num = 4
    assert len(t.vehicles) == r["cars"] == 8  # [TTB] A01_Train.m: 8-coach configuration
    expected = _ttb_axles(r["body_Le_front_m"], r["body_Le_back_m"], r["body_L_m"], r["bogie_L_m"])
    np.testing.assert_allclose(t.positions_m, expected, rtol=0, atol=EXACT)
    # [TTB] TL = b/2 + L + sum_{k>=2}(Le_back + Le_front + L) + b/2 = 2.5 + 8*17.375 + 7*7.4
    assert math.isclose(t.length_m, 2.5 + 8 * 17.375 + 7 * 7.4, abs_tol=EXACT)
    assert math.isclose(t.length_m, 193.3, abs_tol=EXACT)


def test_ave_car_lengths_against_ttb_and_wikipedia() -> None:
    r = ref("AVE-S103")
    t = get_train("AVE-S103")
    for k, veh in enumerate(t.vehicles):
        # [TTB] car length = Body.Le(1) + Body.L + Body.Le(2)
        lk = r["body_Le_front_m"][k] + r["body_L_m"] + r["body_Le_back_m"][k]
        assert math.isclose(veh.length_m, lk, abs_tol=EXACT)
        assert math.isclose(veh.bogie_spacing_m, 17.375, abs_tol=EXACT)  # [DW103] 17 375 mm
        assert math.isclose(veh.wheelbase_m, 2.5, abs_tol=EXACT)  # [DW103] 2500 mm
        # nose-to-first-axle = Le_front - b/2 (Le is measured from the bogie pivot, [TTB] B43)
        assert math.isclose(
            veh.overhang_m, r["body_Le_front_m"][k] - r["bogie_L_m"] / 2, abs_tol=EXACT
        )
    lengths = [veh.length_m for veh in t.vehicles]
    assert lengths[0] == lengths[-1] == pytest.approx(r["end_car_length_m"], abs=EXACT)  # 25 835 mm
    for x in lengths[1:-1]:
        assert x == pytest.approx(r["middle_car_length_m"], abs=EXACT)  # 24 775 mm
    # [DW103] "ca. 200,3 m" is printed to 0.1 m: tolerance half a digit
    assert abs(sum(lengths) - r["length_over_couplers_m"]) <= 0.05
    assert sum(lengths) == pytest.approx(200.32, abs=EXACT)


def test_ave_vehicle_data_equal_the_ttb_files() -> None:
    r = ref("AVE-S103")
    t = get_train("AVE-S103")
    for k, veh in enumerate(t.vehicles):
        assert veh.body_mass_kg == r["body_m_kg"][k]  # [TTB] Body.m 47800 / 41200
        assert veh.body_pitch_inertia_kgm2 == r["body_I_kgm2"][k]  # [TTB] Body.I 1957888 / 1687552
        assert veh.bogie_mass_kg == r["bogie_m_kg"] == 3500  # [TTB] Bogie.m
        assert veh.bogie_pitch_inertia_kgm2 == r["bogie_I_kgm2"][k]  # [TTB] Bogie.I 1715 / 1372
        assert veh.wheelset_mass_kg == r["wheel_m_kg"] == 1800  # [TTB] Wheels.m
        # planar values: the loader doubles the per-side values; [TTB] doubles Goicolea's 3-D
        # values (1200e3*2, 10e3*2, 350e3*2, 20e3*2). Both must agree exactly.
        assert veh.primary_stiffness_n_per_m == r["prim_k_planar_n_per_m"] == 1200e3 * 2
        assert veh.primary_damping_ns_per_m == r["prim_c_planar_ns_per_m"] == 10e3 * 2
        assert veh.secondary_stiffness_n_per_m == r["sec_k_planar_n_per_m"] == 350e3 * 2
        assert veh.secondary_damping_ns_per_m == r["sec_c_planar_ns_per_m"] == 20e3 * 2
    # car types by position: cars 4, 5 are the light ones ([TTB] _C45.m), others 47.8 t
    assert [v.body_mass_kg for v in t.vehicles] == [47800] * 3 + [41200] * 2 + [47800] * 3


def test_ave_design_codes_summary_values() -> None:
    """[DC6]: 47.8 / 41.2 t, 1.958e6 / 1.688e6 kg m^2 (printed to 4 digits: half-digit tolerance),
    bogie 3.5 t, 1715 / 1372, wheelset 1.8 t, k1 1.2 MN/m, c1 10 kN s/m, k2 0.35 MN/m, c2 20 kN s/m
    per side, bogie spacing 17.375 m."""
    t = get_train("AVE-S103")
    c1, c4 = t.vehicles[0], t.vehicles[3]
    assert c1.body_mass_kg == 47.8e3 and c4.body_mass_kg == 41.2e3
    assert abs(c1.body_pitch_inertia_kgm2 - 1.958e6) <= 0.0005e6
    assert abs(c4.body_pitch_inertia_kgm2 - 1.688e6) <= 0.0005e6
    assert (c1.bogie_pitch_inertia_kgm2, c4.bogie_pitch_inertia_kgm2) == (1715, 1372)
    assert c1.primary_stiffness_n_per_m / 2 == 1.2e6 and c1.primary_damping_ns_per_m / 2 == 10e3
    assert c1.secondary_stiffness_n_per_m / 2 == 0.35e6
    assert c1.secondary_damping_ns_per_m / 2 == 20e3


def test_ave_static_axle_loads_and_train_mass() -> None:
    r = ref("AVE-S103")
    t = get_train("AVE-S103")
    for k in range(8):
        idx = t.car_axles(k)
        loads_kn = t.loads_n[idx] / 1e3
        # [TTB] B47_VehStaticLoads: body centred between bogies -> four equal axle loads
        assert np.ptp(loads_kn) == 0.0
        # [DC6] 152.1 / 135.9 kN printed to 0.1 kN: tolerance half a digit
        assert abs(loads_kn[0] - r["static_axle_load_kn"][k]) <= 0.05
        # exact: (body + 2 bogies + 4 wheelsets) x g / 4 from the raw [TTB] masses
        m = r["body_m_kg"][k] + 2 * r["bogie_m_kg"] + 4 * r["wheel_m_kg"]
        assert loads_kn[0] == pytest.approx(m * GRAVITY_M_S2 / 4 / 1e3, rel=1e-12)
    mass_t = sum(v.total_mass_kg for v in t.vehicles) / 1e3
    assert abs(mass_t - r["train_mass_t"]) <= 0.05  # [DC6] 482.8 t printed to 0.1 t
    assert mass_t == pytest.approx(6 * 62.0 + 2 * 55.4, abs=EXACT)
    assert t.total_load_n == pytest.approx(482800 * GRAVITY_M_S2, rel=1e-12)


def test_ave_source_consistency_checks() -> None:
    """Transcription checks: in [TTB] the body inertia is exactly m * 6.40^2 for both body types,
    and 1715 = 3500 * 0.70^2 (bogie radius of gyration 0.70 m)."""
    for veh in get_train("AVE-S103").vehicles:
        assert veh.body_pitch_inertia_kgm2 == pytest.approx(veh.body_mass_kg * 6.4**2, rel=1e-12)
    assert pytest.approx(1715, rel=1e-12) == 3500 * 0.7**2


def test_ave_is_symmetric_end_to_end() -> None:
    """Car 8 is car 1 turned round ([TTB] Le = [3.7, 4.76] vs [4.76, 3.7]) and cars 4-5 sit in the
    middle, so the reversed train has the same axles and loads (limit check of the geometry)."""
    t = get_train("AVE-S103")
    m = t.mirrored()
    np.testing.assert_allclose(m.positions_m, t.positions_m, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(m.loads_n, t.loads_n)


def test_ave_has_vehicle_data_for_sprung_mass_and_vbi() -> None:
    t = get_train("AVE-S103")
    assert t.has_vehicle_data
    s = t.suspension()
    assert np.all(s.unsprung_kg == 1800)  # [TTB] Wheels.m
    assert np.all(s.stiffness_n_per_m == 2.4e6)  # [TTB] Prim.k = 1200e3*2
    # sprung share per axle = car mass / 4 - wheelset: (62 000 / 4 - 1800) = 13 700 kg, cars 1-3
    assert s.sprung_kg[0] == pytest.approx(62000 / 4 - 1800, abs=EXACT)
    assert s.sprung_kg[12] == pytest.approx(55400 / 4 - 1800, abs=EXACT)  # car 4, axle 13


def test_ave_cars_keyword_is_refused() -> None:
    with pytest.raises(InputError, match="cars"):
        get_train("AVE-S103", cars=4)


# ------------------------------------------------------------------ ICE 2 (IAPF C.2 via [XC])
def test_ice2_against_the_source_list() -> None:
    r = ref("ICE2")
    t = get_train("ICE2")
    p, q = t.positions_m, t.loads_n / 1e3
    assert t.n_axles == r["axles"] == 56  # [XC] 56 pairs
    assert np.count_nonzero(q == 195.0) == r["axles_195kn"] == 8  # [XC] 195e3 entries
    assert np.count_nonzero(q == 112.0) == r["axles_112kn"] == 48  # [XC] 112e3 entries
    assert np.all(q[:4] == 195.0) and np.all(q[-4:] == 195.0)
    assert t.length_m == r["first_to_last_axle_m"] == 350.52  # [XC] last entry
    assert t.total_load_n / 1e3 == pytest.approx(r["total_load_kn"], abs=1e-6)  # 8*195 + 48*112
    # single entries of [XC] cargasTrenICE2 (1-based entry numbers)
    assert p[4] == 19.31 == r["coach_first_axle_m"]  # entry 5
    assert p[28] == 177.71  # entry 29
    assert p[51] == 331.21 == r["last_coach_last_axle_m"]  # entry 52
    assert p[52] == 336.06 == r["last_power_car_first_axle_m"]  # entry 53
    assert list(p[:4]) == [0.0, 3.0, 11.46, 14.46]  # entries 1-4 (power car)


def test_ice2_geometry_is_periodic_and_symmetric() -> None:
    r = ref("ICE2")
    p = get_train("ICE2").positions_m
    coach = p[4:52].reshape(12, 4)
    # every coach: axles at 0, 2.5, 19.0, 21.5 m from its first axle; coaches 26.4 m apart
    # ([DW402] Mittelwagen 26 400 mm). The list is printed to 0.01 m: tolerance 0.005 m.
    np.testing.assert_allclose(coach - coach[:, :1], [[0, 2.5, 19.0, 21.5]] * 12, atol=0.005)
    np.testing.assert_allclose(np.diff(coach[:, 0]), r["coach_spacing_m"], atol=0.005)
    assert get_train("ICE2").characteristic_length_m == r["coach_spacing_m"]
    # power car: wheelbase 3.0 m ([DW402] 3000 mm)
    assert p[1] - p[0] == pytest.approx(3.0, abs=0.005)
    # end-to-end symmetry of the tabulated list
    np.testing.assert_allclose(p + p[::-1], p[-1], atol=0.005)


def test_axle_list_trains_have_no_vehicle_data() -> None:
    for name in ("ICE2", "Talgo-350"):
        t = get_train(name)
        assert not t.has_vehicle_data
        with pytest.raises(InputError):
            t.suspension()
        with pytest.raises(InputError, match="cars"):
            get_train(name, cars=3)


# ------------------------------------------------------------------ Talgo 350 (IAPF C.2 via [XC])
def test_talgo_against_the_source_list() -> None:
    r = ref("Talgo-350")
    t = get_train("Talgo-350")
    p, q = t.positions_m, t.loads_n / 1e3
    assert t.n_axles == r["axles"] == 40  # [XC] 40 pairs
    assert np.all(q == r["axle_load_kn"]) and r["axle_load_kn"] == 170.0  # [XC] all 170e3
    assert t.length_m == r["first_to_last_axle_m"] == 356.05  # [XC] last entry
    assert t.total_load_n / 1e3 == pytest.approx(r["total_load_kn"], abs=1e-6)
    assert p[20] == r["unit_2_first_axle_m"] == 181.60  # [XC] entry 21
    assert list(p[:6]) == [0.0, 2.65, 11.0, 13.65, 19.13, 28.10]  # [XC] entries 1-6
    assert p[15] == 155.33 and p[35] == 336.93  # [XC] entries 16, 36


def test_talgo_geometry() -> None:
    r = ref("Talgo-350")
    p = get_train("Talgo-350").positions_m
    u1, u2 = p[:20], p[20:]
    # the two units are identical, the second shifted by 181.60 m (list printed to 0.01 m)
    np.testing.assert_allclose(u2 - u1, 181.60, atol=0.005)
    # coach axles 28.10 ... 146.36 at the regular 13.14 m step (9 steps)
    np.testing.assert_allclose(np.diff(u1[5:15]), r["coach_axle_spacing_m"], atol=0.005)
    assert get_train("Talgo-350").characteristic_length_m == r["coach_axle_spacing_m"]
    # power car against [DW102]: wheelbase 2650 mm, pivot spacing 11 000 mm
    assert u1[1] - u1[0] == pytest.approx(r["power_car_wheelbase_m"], abs=0.005)
    assert (u1[2] + u1[3]) / 2 - (u1[0] + u1[1]) / 2 == pytest.approx(
        r["power_car_pivot_spacing_m"], abs=0.005
    )
    # each unit is symmetric only to 0.01 m in the table (5.48/8.97 m front, 8.97/5.47 m rear)
    np.testing.assert_allclose(u1 + u1[::-1], u1[-1], atol=0.0100001)
    assert np.max(np.abs(u1 + u1[::-1] - u1[-1])) > 0.005  # the documented 0.01 m asymmetry


# ------------------------------------------------------------------ Shinkansen S300 ([TTB])
def test_s300_vehicle_against_ttb() -> None:
    r = ref("Shinkansen-S300")
    t = get_train("Shinkansen-S300")
    assert len(t.vehicles) == 16 and t.n_axles == 64  # default_cars = 16 (assumption, noted)
    veh = t.vehicles[0]
    assert veh.length_m == r["car_length_m"] == 25.0  # [TTB] Body.Le uses 25
    assert veh.length_m == pytest.approx(r["body_L_m"] + 2 * r["body_Le_m"], abs=EXACT)
    assert veh.bogie_spacing_m == r["body_L_m"] == 17.5  # [TTB] Body.L
    assert veh.wheelbase_m == r["bogie_L_m"] == 2.5  # [TTB] Bogie.L
    assert veh.body_mass_kg == r["body_m_kg"] == 41750  # [TTB] Body.m
    assert veh.body_pitch_inertia_kgm2 == r["body_I_kgm2"] == 2.08e6  # [TTB] Body.I
    assert veh.bogie_mass_kg == r["bogie_m_kg"] == 3040  # [TTB] Bogie.m
    assert veh.bogie_pitch_inertia_kgm2 == r["bogie_I_kgm2"] == 3930  # [TTB] Bogie.I
    assert veh.wheelset_mass_kg == r["wheel_m_kg"] == 1780  # [TTB] Wheels.m
    # [TTB] uses these directly as planar values (no x2 note); loader doubles the halves back
    assert veh.primary_stiffness_n_per_m == pytest.approx(r["prim_k_planar_n_per_m"], rel=1e-12)
    assert veh.primary_damping_ns_per_m == pytest.approx(r["prim_c_planar_ns_per_m"], rel=1e-12)
    assert veh.secondary_stiffness_n_per_m == pytest.approx(r["sec_k_planar_n_per_m"], rel=1e-12)
    assert veh.secondary_damping_ns_per_m == pytest.approx(r["sec_c_planar_ns_per_m"], rel=1e-12)
    # [TTB] B43 geometry: axles 0, 2.5, 17.5, 20.0 in a car; next car 25 m later
    one = get_train("Shinkansen-S300", cars=1)
    assert one.n_axles == r["axles_per_car"] == 4  # [TTB] Wheels.num
    np.testing.assert_allclose(one.positions_m, [0.0, 2.5, 17.5, 20.0], atol=EXACT)
    assert veh.overhang_m == pytest.approx(r["body_Le_m"] - r["bogie_L_m"] / 2, abs=EXACT)
    # axle load from the raw masses: (41750 + 2*3040 + 4*1780) * 9.81 / 4 = 134.765 kN
    m = r["body_m_kg"] + 2 * r["bogie_m_kg"] + 4 * r["wheel_m_kg"]
    assert np.all(t.loads_n == pytest.approx(m * GRAVITY_M_S2 / 4, rel=1e-12))
    assert t.loads_n[0] / 1e3 == pytest.approx(134.765, abs=0.0005)  # printed to 1 N


@settings(max_examples=25, deadline=None)
@given(n=st.integers(min_value=1, max_value=40))
def test_s300_any_number_of_cars(n: int) -> None:
    """n identical 25 m cars with 20 m between a car's end axles: 4n axles, first to last axle
    25 n - 5 m, every gap one of 2.5 / 15.0 / 5.0 m (derived from [TTB] L = 17.5, b = 2.5,
    Le = 3.75)."""
    t = get_train("Shinkansen-S300", cars=n)
    assert t.n_axles == 4 * n
    assert t.length_m == pytest.approx(25.0 * n - 5.0, abs=1e-9)
    gaps = np.diff(t.positions_m)
    assert np.all(np.isclose(gaps[:, None], [2.5, 15.0, 5.0], atol=1e-9).any(axis=1))
