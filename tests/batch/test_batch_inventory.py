"""Inventory CSV parsing: good rows, every kind of bad cell, bad headers, the input hash."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.batch.inventory import load_inventory, parse_trains_cell
from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "line_inventory.csv"
HEADER = (
    "id,span_m,EI_Nm2,E_Pa,I_m4,mass_kg_per_m,first_frequency_hz,damping_ratio,track,"
    "max_line_speed_kmh,trains,speeds_kmh,speed_step_kmh,model,cross_check,standards,"
    "n_modes,type"
)
GOOD = {
    "id": "B1",
    "span_m": "20",
    "EI_Nm2": "5e10",
    "E_Pa": "",
    "I_m4": "",
    "mass_kg_per_m": "",
    "first_frequency_hz": "6",
    "damping_ratio": "0.01",
    "track": "ballasted",
    "max_line_speed_kmh": "200",
    "trains": "HSLM-A1..A3",
    "speeds_kmh": "",
    "speed_step_kmh": "",
    "model": "",
    "cross_check": "",
    "standards": "",
    "n_modes": "",
    "type": "",
}


def _csv(
    tmp_path: Path, *rows: dict[str, str], header: str = HEADER, name: str = "inv.csv"
) -> Path:
    cols = header.split(",")
    lines = [header] + [",".join(_q(r.get(c, "")) for c in cols) for r in rows]
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return p


def _q(cell: str) -> str:
    return f'"{cell}"' if ("," in cell or '"' in cell) and not cell.startswith('"') else cell


def test_example_inventory_loads_every_row() -> None:
    inv = load_inventory(EXAMPLE)
    assert inv.errors == ()
    assert [r.id for r in inv.rows] == ["B01", "B02", "B03", "B04", "B05", "B06"]
    spans = [r.project.bridge.span_m for r in inv.rows]
    assert spans == [10.0, 15.0, 20.0, 24.0, 32.0, 40.0]  # exact: parsed from decimal text
    b5 = inv.rows[4].project.bridge
    # E·I of the paper's girder, one float multiplication: exact to the last bit
    assert b5.ei_nm2 == 3.55e10 * 11.092
    # f1 was given: the mass follows from omega1 = (pi/L)^2 sqrt(EI/m), so f1 comes back to
    # round-off (1e-12 relative: two square roots and a division)
    assert b5.frequency_hz(1) == pytest.approx(4.898, rel=1e-12)
    # default speeds: EN 1991-2 6.4.6.2, 144 km/h to 1.2 × 300 = 360 km/h at 1 km/h: 217 speeds
    assert inv.rows[0].project.analysis.speeds[0] == 144.0
    assert inv.rows[0].project.analysis.speeds[-1] == 360.0
    assert inv.rows[0].passages == 10 * 217
    assert [t.name for t in inv.rows[3].project.trains][-1] == "CRH3"
    assert len({r.input_hash for r in inv.rows}) == 6


def test_trains_cell_ranges_lists_and_cars() -> None:
    names = [t["name"] for t in parse_trains_cell("HSLM-A1..A10")]
    assert names == [f"HSLM-A{i}" for i in range(1, 11)]
    assert [t["name"] for t in parse_trains_cell("HSLM-A3..HSLM-A5")] == [
        "HSLM-A3",
        "HSLM-A4",
        "HSLM-A5",
    ]
    assert parse_trains_cell("CRH3:8; ICE2") == [{"name": "CRH3", "cars": 8}, {"name": "ICE2"}]
    for bad in (
        "",
        "CRH3;;ICE2",
        "HSLM-A5..A3",
        "HSLM-A1..B3",
        "1..3",
        "CRH3:x",
        "CRH3:0",
        "HSLM-A1..A200",
    ):
        with pytest.raises(InputError):
            parse_trains_cell(bad)


@settings(max_examples=40, deadline=None)
@given(a=st.integers(1, 10), n=st.integers(0, 9))
def test_trains_range_expands_to_every_name(a: int, n: int) -> None:
    b = a + n
    names = [t["name"] for t in parse_trains_cell(f"HSLM-A{a}..A{b}")]
    assert names == [f"HSLM-A{i}" for i in range(a, b + 1)]


# (column, cell, text that must appear in the message besides row/column/value)
BAD_CELLS = [
    ("span_m", "abc", "a number"),
    ("span_m", "-5", "> 0"),
    ("span_m", "1,5", "decimal point"),
    ("span_m", "nan", "finite"),
    ("span_m", "inf", "finite"),
    ("EI_Nm2", "-1e10", "> 0"),
    ("E_Pa", "35000", "MPa"),  # with I_m4 given: Young's modulus in Pa
    ("first_frequency_hz", "0", "> 0"),
    ("first_frequency_hz", "600", "200"),
    ("mass_kg_per_m", "20", "consistent"),  # with first_frequency_hz: must agree within 1 %
    ("damping_ratio", "2", "fraction of critical"),
    ("damping_ratio", "0.3", "[0, 0.2]"),
    ("damping_ratio", "", "required"),
    ("track", "ballast", "ballasted"),
    ("max_line_speed_kmh", "0", "> 0"),
    ("max_line_speed_kmh", "3000", "km/h"),
    ("trains", "ICE9", "library train"),
    ("trains", "HSLM-A0..A2", "HSLM-A1"),
    ("trains", "CRH3:x", "integer"),
    ("trains", "HSLM-A1;HSLM-A1", "each train once"),
    ("trains", "", "required"),
    ("model", "fem", "corrected_moving_load"),
    ("cross_check", "yes", "vbi"),
    ("standards", "EN1991-2;", "rule pack"),
    ("speeds_kmh", "500..100", "at least"),
    ("speeds_kmh", "a..b", "a number"),
    ("speeds_kmh", "100..", "FROM..TO"),
    ("speed_step_kmh", "0", "> 0"),
    ("n_modes", "2.5", "integer"),
    ("n_modes", "0", "integer in [1, 200]"),
    ("type", "wood", "prestressed_concrete"),
    ("id", "a/b", "letters, digits"),
    ("id", "", "letters, digits"),
]


@pytest.mark.parametrize(
    ("column", "cell", "allowed"), BAD_CELLS, ids=[f"{c}={v!r}" for c, v, _ in BAD_CELLS]
)
def test_every_bad_cell_names_row_column_value_and_what_is_allowed(
    tmp_path: Path, column: str, cell: str, allowed: str
) -> None:
    bad = {**GOOD, "id": "BAD", column: cell}
    if column == "E_Pa":
        bad.update(EI_Nm2="", I_m4="1.4")
    if column == "mass_kg_per_m":
        bad.update(mass_kg_per_m=cell)
    inv = load_inventory(_csv(tmp_path, dict(GOOD, id="OK1"), bad, dict(GOOD, id="OK2")))
    assert [r.id for r in inv.rows] == ["OK1", "OK2"]  # the bad row does not stop the others
    assert len(inv.errors) == 1
    err = inv.errors[0]
    assert err.line == 3
    assert "row 3" in err.error
    assert f"column {column}" in err.error
    # the value as written in the cell (for trains: the one train name at fault)
    tokens = [cell] + [t for t in cell.replace("..", ";").split(";") if t]
    assert any(f"got {t!r}" in err.error for t in tokens) or "got 'HSLM-A0'" in err.error
    assert allowed in err.error
    assert err.column == column


def test_stiffness_and_mass_combinations(tmp_path: Path) -> None:
    rows = [
        dict(GOOD, id="EI_AND_E", E_Pa="3.5e10", I_m4="1.4"),  # both ways: refused
        dict(GOOD, id="E_NO_I", EI_Nm2="", E_Pa="3.5e10"),  # I missing
        dict(GOOD, id="NO_MASS", first_frequency_hz=""),  # no mass, no frequency
        dict(GOOD, id="E_AND_I", EI_Nm2="", E_Pa="3.5e10", I_m4="1.4"),  # fine
        dict(GOOD, id="MASS", first_frequency_hz="", mass_kg_per_m="20000"),  # fine
    ]
    inv = load_inventory(_csv(tmp_path, *rows))
    assert [r.id for r in inv.rows] == ["E_AND_I", "MASS"]
    errs = {e.id: e for e in inv.errors}
    assert errs["EI_AND_E"].column == "EI_Nm2" and "not both" in errs["EI_AND_E"].error
    assert errs["E_NO_I"].column == "I_m4"
    assert errs["NO_MASS"].column in ("mass_kg_per_m", "first_frequency_hz")
    # EI = E·I exactly (one multiplication) and the mass is taken as given
    assert inv.rows[0].project.bridge.ei_nm2 == 3.5e10 * 1.4
    assert inv.rows[1].project.bridge.mass_kg_per_m == 20000.0


def test_duplicate_id_and_short_row(tmp_path: Path) -> None:
    p = _csv(tmp_path, dict(GOOD, id="X"), dict(GOOD, id="x"))
    with p.open("a") as fh:
        fh.write("SHORT,20,5e10\n")
    inv = load_inventory(p)
    assert [r.id for r in inv.rows] == ["X"]
    msgs = [e.error for e in inv.errors]
    assert "unique id (already used on row 2)" in msgs[0]
    assert "row 4" in msgs[1] and "3 cells" in msgs[1]


def test_speeds_columns(tmp_path: Path) -> None:
    rows = [
        dict(GOOD, id="R", speeds_kmh="100..110", speed_step_kmh="2.5"),
        dict(GOOD, id="L", speeds_kmh="150;120;130"),
        dict(GOOD, id="S", speed_step_kmh="10"),
        dict(GOOD, id="BAD", speeds_kmh="150;120", speed_step_kmh="10"),
    ]
    inv = load_inventory(_csv(tmp_path, *rows))
    sp = {r.id: r.project.analysis.speeds for r in inv.rows}
    assert sp["R"] == (100.0, 102.5, 105.0, 107.5, 110.0)
    assert sp["L"] == (120.0, 130.0, 150.0)
    # default range 144 .. 1.2 × 200 = 240 km/h with a 10 km/h step
    assert sp["S"][0] == 144.0 and sp["S"][-1] == 234.0 and len(sp["S"]) == 10
    assert inv.errors[0].column == "speed_step_kmh"


@pytest.mark.parametrize(
    ("header", "allowed"),
    [
        (HEADER.replace("span_m", "span"), "did you mean 'span_m'"),
        (HEADER.replace(",trains", ""), "missing: trains"),
        (HEADER.replace("EI_Nm2,E_Pa,", ""), "EI_Nm2, or E_Pa and I_m4"),
        (
            HEADER.replace("mass_kg_per_m,first_frequency_hz,", ""),
            "mass_kg_per_m or first_frequency",
        ),
        (HEADER + ",track", "each column once"),
    ],
)
def test_bad_header_stops_with_a_clear_error(tmp_path: Path, header: str, allowed: str) -> None:
    p = tmp_path / "inv.csv"
    p.write_text(header + "\n" + "x" * 3 + "\n")
    with pytest.raises(InputError, match="header") as ei:
        load_inventory(p)
    assert allowed in str(ei.value)


def test_unreadable_or_empty_inventory(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="existing CSV"):
        load_inventory(tmp_path / "missing.csv")
    (tmp_path / "empty.csv").write_text("# only a comment\n\n")
    with pytest.raises(InputError, match="header row"):
        load_inventory(tmp_path / "empty.csv")
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00id")
    with pytest.raises(InputError, match="UTF-8"):
        load_inventory(tmp_path / "bin.csv")


def test_input_hash_follows_values_not_formatting(tmp_path: Path) -> None:
    a = load_inventory(_csv(tmp_path, dict(GOOD, span_m="20"), name="a.csv")).rows[0]
    b = load_inventory(_csv(tmp_path, dict(GOOD, span_m="20.000"), name="b.csv")).rows[0]
    c = load_inventory(_csv(tmp_path, dict(GOOD, span_m="20.001"), name="c.csv")).rows[0]
    d = load_inventory(_csv(tmp_path, dict(GOOD, trains="HSLM-A1..A4"), name="d.csv")).rows[0]
    assert a.input_hash == b.input_hash  # the same number written two ways
    assert len({a.input_hash, c.input_hash, d.input_hash}) == 3


def test_input_hash_follows_user_train_file(tmp_path: Path) -> None:
    tf = tmp_path / "mytrain.csv"
    tf.write_text("position_m,load_kn\n0,170\n3,170\n")
    p = _csv(tmp_path, dict(GOOD, trains="mytrain.csv"))
    h1 = load_inventory(p).rows[0].input_hash
    tf.write_text("position_m,load_kn\n0,170\n3,180\n")
    h2 = load_inventory(p).rows[0].input_hash
    assert h1 != h2


@settings(max_examples=30, deadline=None)
@given(
    span=st.floats(5.0, 60.0),
    ei=st.floats(1e9, 1e12),
    f1=st.floats(2.0, 20.0),
    zeta=st.floats(0.005, 0.05),
)
def test_numbers_round_trip_exactly_through_the_csv(
    tmp_path_factory: pytest.TempPathFactory, span: float, ei: float, f1: float, zeta: float
) -> None:
    """repr() of a float parses back to the same float: the CSV path builds the same Bridge as
    Bridge.from_parameters called with the numbers directly (compared with ==, no tolerance)."""
    d = tmp_path_factory.mktemp("rt")
    row = dict(
        GOOD,
        span_m=repr(span),
        EI_Nm2=repr(ei),
        first_frequency_hz=repr(f1),
        damping_ratio=repr(zeta),
    )
    inv = load_inventory(_csv(d, row))
    try:
        ref = Bridge.from_parameters(
            span_m=span, EI_Nm2=ei, first_frequency_hz=f1, damping_ratio=zeta, track="ballasted"
        )
    except InputError:  # the bridge's own sanity limits refuse the draw: so must the CSV path
        assert len(inv.errors) == 1 and not inv.rows
        return
    assert inv.errors == ()
    b = inv.rows[0].project.bridge
    assert (b.span_m, b.ei_nm2, b.mass_kg_per_m, b.damping_ratio) == (
        ref.span_m,
        ref.ei_nm2,
        ref.mass_kg_per_m,
        ref.damping_ratio,
    )


def test_defaults_file_applies_unless_the_row_overrides(tmp_path: Path) -> None:
    from bridgecheck.batch.inventory import load_defaults

    d = tmp_path / "defaults.toml"
    d.write_text(
        '[analysis]\nmodel = "moving_load"\nstandards = ["EN1991-2"]\n[solver]\nn_modes = 3\n'
    )
    rows = [dict(GOOD, id="D"), dict(GOOD, id="OVR", model="moving_mass")]
    inv = load_inventory(_csv(tmp_path, *rows), load_defaults(d))
    by = {r.id: r.project for r in inv.rows}
    assert by["D"].analysis.model == "moving_load" and by["OVR"].analysis.model == "moving_mass"
    assert by["D"].solver.n_modes == 3 and by["D"].analysis.standards == ("EN1991-2",)
    plain = load_inventory(_csv(tmp_path, dict(GOOD, id="D"), name="p.csv")).rows[0]
    assert plain.input_hash != inv.rows[0].input_hash  # the defaults are part of the hash
    d.write_text("[solver]\nn_modes = 0\n")
    inv = load_inventory(_csv(tmp_path, dict(GOOD, id="D")), load_defaults(d))
    assert "defaults file solver.n_modes" in inv.errors[0].error
    d.write_text("[solvr]\nn_modes = 3\n")
    with pytest.raises(InputError, match="did you mean 'solver'"):
        load_defaults(d)


def test_executor_spec_validation() -> None:
    from bridgecheck.runtime.executors import ExecutorSpec

    with pytest.raises(InputError, match="tcp://HOST:8786"):
        ExecutorSpec("dask", scheduler="localhost")
    with pytest.raises(InputError):
        ExecutorSpec("threads")
    with pytest.raises(InputError):
        ExecutorSpec("process", workers=0)
    assert ExecutorSpec("dask", workers=2).describe() == "dask LocalCluster (2 workers, processes)"
