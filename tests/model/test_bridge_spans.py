"""Bridges of several spans: construction, the one-span case, project keys and bad input."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.project import load_project
from bridgecheck.model.train_library import get_train

EI, M = 2.0e11, 2.5e4


def test_one_span_list_is_the_single_span_bridge():
    """spans_m = [L] builds exactly today's single span (equal objects, equal numbers)."""
    a = Bridge.from_parameters(span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898)
    b = Bridge.from_parameters(
        spans_m=[32.0], E_Pa=[3.55e10], I_m4=11.092, first_frequency_hz=4.898
    )
    assert a == b and b.is_single_span and b.spans == (32.0,)
    t = get_train("HSLM-A2")
    assert a.max_static_deflection(t) == b.max_static_deflection(t)
    np.testing.assert_array_equal(a.frequencies_hz(5), b.frequencies_hz(5))


def test_girder_properties():
    b = Bridge.from_parameters(spans_m=[40, 56, 40], EI_Nm2=EI, mass_kg_per_m=M, n_modes=4)
    assert b.n_spans == 3 and b.length_m == 136.0 and b.span_m == 56.0
    np.testing.assert_array_equal(b.support_x_m, [0, 40, 96, 136])
    np.testing.assert_array_equal(b.pier_x_m, [40, 96])
    assert b.reference_x_m == 68.0 and b.n_modes_total == 12
    assert b.total_mass_kg == pytest.approx(M * 136.0, rel=1e-15)
    f = b.frequencies_hz(6)
    assert np.all(np.diff(f) > 0) and b.first_frequency_hz == f[0]
    assert b.modes_below(float(f[3]) * 1.000001) == 4
    # the generalised mass of the unit-peak mode shape: 1 / peak² of the mass-normalised one
    md = b.modes(1)
    x = np.linspace(0, 136, 2721)
    peak = np.abs(md.shape(x)[:, 0]).max()
    assert b.generalised_mass_kg(1) == pytest.approx(1 / peak**2, rel=1e-4)
    assert np.max(np.abs(b.mode_shape(1, x))) == pytest.approx(1.0, abs=1e-4)


def test_mass_from_first_frequency_round_trips():
    b = Bridge.from_parameters(spans_m=[40, 56, 40], EI_Nm2=[EI, 1.3 * EI, EI], mass_kg_per_m=M)
    c = Bridge.from_parameters(
        spans_m=[40, 56, 40], EI_Nm2=[EI, 1.3 * EI, EI], first_frequency_hz=b.first_frequency_hz
    )
    assert c.mass_kg_per_m == pytest.approx(M, rel=1e-12)
    assert c.first_frequency_hz == pytest.approx(b.first_frequency_hz, rel=1e-12)
    with pytest.raises(InputError, match=r"bridge\.mass_kg_per_m"):
        Bridge.from_parameters(
            spans_m=[40, 56, 40], EI_Nm2=EI, mass_kg_per_m=M, first_frequency_hz=9.0
        )


def test_per_span_values_and_scaling():
    b = Bridge.from_parameters(
        spans_m=[30, 45], E_Pa=[3.5e10, 3.6e10], I_m4=[8.0, 9.0], mass_kg_per_m=[2e4, 2.2e4]
    )
    np.testing.assert_allclose(b.ei_per_span_nm2, [2.8e11, 3.24e11])
    assert b.ei_nm2 == pytest.approx(3.24e11) and b.mass_kg_per_m == 2.2e4  # the longest span
    s = b.scaled(ei_factor=2.0, mass_factor=0.5)
    np.testing.assert_allclose(s.ei_per_span_nm2, 2 * b.ei_per_span_nm2)
    np.testing.assert_allclose(s.mass_per_span_kg_per_m, 0.5 * b.mass_per_span_kg_per_m)
    # ω ∝ √(EI/m): ×2
    assert s.first_frequency_hz == pytest.approx(2.0 * b.first_frequency_hz, rel=1e-10)
    with pytest.raises(InputError, match=r"bridge\.mass_kg_per_m"):
        replace(b, mass_kg_per_m=1.0e4)  # inconsistent with the per-span values


def test_viaduct_of_simple_spans():
    b = Bridge.from_parameters(
        spans_m=[32, 24, 32], EI_Nm2=EI, mass_kg_per_m=M, continuity="simple", n_modes=3
    )
    decks = b.decks()
    f = sorted(np.concatenate([d.frequencies_hz(3) for d in decks]))
    np.testing.assert_allclose(b.frequencies_hz(9), f, rtol=1e-13)
    assert b.acceleration_cutoff_hz() == max(d.acceleration_cutoff_hz() for d in decks)
    # each deck is independent: a load on span 1 leaves span 2 at rest
    assert b.influence_deflection(44.0, [16.0])[0] == 0.0
    assert b.influence_deflection(16.0, [16.0])[0] == pytest.approx(
        decks[0].influence_deflection(16.0, [16.0])[0], rel=1e-12
    )
    t = get_train("HSLM-A4")
    assert b.max_static_hogging(t, 32.0)[0] == 0.0


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(spans_m=[]), "bridge.spans_m"),
        (dict(spans_m=[40, -3]), "bridge.spans_m[1]"),
        (dict(spans_m=[40, 0.5]), "bridge.spans_m[1]"),
        (dict(spans_m=[40] * 31), "bridge.spans_m"),
        (dict(spans_m="40+56"), "bridge.spans_m"),
        (dict(spans_m=[40, 56], span_m=40), "bridge.spans_m"),
        (dict(spans_m=[40, 56], EI_Nm2=[EI, EI, EI]), "bridge.EI_Nm2"),
        (dict(spans_m=[40, 56], mass_kg_per_m=[M] * 3), "bridge.mass_kg_per_m"),
        (dict(spans_m=[40, 56], continuity="hinged"), "bridge.continuity"),
        (dict(spans_m=[40, 56], EI_Nm2=[EI, -1.0]), "bridge.EI_Nm2[1]"),
        (dict(span_m=None), "bridge.span_m"),
    ],
)
def test_bad_girders_name_the_field(kwargs, field):
    base = dict(EI_Nm2=EI, mass_kg_per_m=M)
    base.update(kwargs)
    with pytest.raises(InputError) as exc:
        Bridge.from_parameters(**base)
    assert exc.value.field == field
    assert "\n" not in str(exc.value)


PROJECT = """
[bridge]
name = "girder"
{bridge}

[[trains]]
name = "HSLM-A1"

[analysis]
max_line_speed_kmh = 250
{solver}
"""


def _project(tmp_path: Path, bridge: str, solver: str = "") -> Path:
    p = tmp_path / "p.toml"
    p.write_text(PROJECT.format(bridge=bridge, solver=solver), encoding="utf-8")
    return p


def test_project_keys(tmp_path):
    p = _project(
        tmp_path,
        "spans_m = [40, 56, 40]\nEI_Nm2 = [2e11, 2.6e11, 2e11]\nmass_kg_per_m = 25000\n"
        'continuity = "continuous"',
        "[solver]\noutput_x_m = [20.0, 40.0, 120.0]",
    )
    pr = load_project(p)
    assert pr.bridge.spans == (40.0, 56.0, 40.0) and pr.bridge.is_continuous
    assert pr.bridge.span_ei_nm2 == (2e11, 2.6e11, 2e11)
    assert pr.solver.output_x_m == (20.0, 40.0, 120.0)
    v = load_project(
        _project(
            tmp_path,
            'spans_m = [32, 32]\nEI_Nm2 = 1e11\nmass_kg_per_m = 2e4\ncontinuity = "simple"',
        )
    ).bridge
    assert v.continuity == "simple" and v.n_spans == 2


@pytest.mark.parametrize(
    "bridge, solver, field",
    [
        ("spans_m = []\nEI_Nm2 = 1e11\nmass_kg_per_m = 2e4", "", "bridge.spans_m"),
        ("spans_m = 40\nEI_Nm2 = 1e11\nmass_kg_per_m = 2e4", "", "bridge.spans_m"),
        ("spans_m = [40, 0]\nEI_Nm2 = 1e11\nmass_kg_per_m = 2e4", "", "bridge.spans_m[1]"),
        (
            "spans_m = [40, 50]\nEI_Nm2 = [1e11]\nmass_kg_per_m = [2e4, 2e4, 2e4]",
            "",
            "bridge.mass_kg_per_m",
        ),
        ("span_m = 40\nEI_Nm2 = [1e11, 1e11]\nmass_kg_per_m = 2e4", "", "bridge.EI_Nm2"),
        (
            'spans_m = [40, 50]\nEI_Nm2 = 1e11\nmass_kg_per_m = 2e4\ncontinuity = "gerber"',
            "",
            "bridge.continuity",
        ),
        (
            "spans_m = [40, 50]\nEI_Nm2 = 1e11\nmass_kg_per_m = 2e4",
            "[solver]\noutput_x_m = [95.0]",
            "solver.output_x_m[0]",
        ),
        ("EI_Nm2 = 1e11\nmass_kg_per_m = 2e4", "", "bridge.span_m"),
    ],
)
def test_bad_project_keys_name_the_field(tmp_path, bridge, solver, field):
    with pytest.raises(InputError) as exc:
        load_project(_project(tmp_path, bridge, solver))
    assert exc.value.field == field


def test_continuous_girder_frequency_is_above_the_simple_spans():
    """Continuity stiffens: f1 of a continuous girder ≥ f1 of its longest span alone (mode 1
    of equal spans is exactly the simple-span mode: λ = π)."""
    b = Bridge.from_parameters(spans_m=[40, 56, 40], EI_Nm2=EI, mass_kg_per_m=M)
    alone = (math.pi / 56.0) ** 2 * math.sqrt(EI / M) / (2 * math.pi)
    assert b.first_frequency_hz > alone
    e = Bridge.from_parameters(spans_m=[40, 40, 40], EI_Nm2=EI, mass_kg_per_m=M)
    assert e.first_frequency_hz == pytest.approx(
        (math.pi / 40) ** 2 * math.sqrt(EI / M) / (2 * math.pi), rel=1e-12
    )
