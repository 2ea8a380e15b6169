"""TB 10621 and UIC 776-2 packs: every value L → results unverified; worked / limit / n/a / bad."""

import pandas as pd
import pytest

from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.tb10621 import PACK as TB
from bridgecheck.packs.tb10621.limits import deflection_ratio
from bridgecheck.packs.uic776_2 import PACK as UIC
from bridgecheck.rules.results import Status
from bridgecheck.rules.testing import design_frame, make_context, paper_bridge, run


def _vbi(body, unload):
    return pd.DataFrame(
        {
            "train": "T",
            "speed_kmh": [450.0],
            "daf": 2.0,
            "max_acceleration_ms2": 1.0,
            "max_body_acceleration_ms2": [body],
            "max_wheel_unloading": [unload],
        }
    )


@pytest.mark.parametrize(
    "pack, rid", [(TB, "tb10621:deck-acceleration"), (UIC, "uic776-2:deck-acceleration")]
)
def test_deck_acceleration(pack, rid):
    r = run(pack, rid, make_context(design=design_frame("T", [460], [2.0], [1.4])))
    assert r.status is Status.PASS and r.utilisation == pytest.approx(0.4)
    assert r.unverified and r.confidence == "L" and "Unverified" in r.note
    at = run(pack, rid, make_context(design=design_frame("T", [460], [2.0], [3.5])))
    assert at.status is Status.PASS and at.utilisation == 1.0
    assert run(pack, rid, make_context()).status is Status.NOT_APPLICABLE
    bad = run(
        pack,
        rid,
        make_context(design=design_frame("T", [460], [2.0], [1.0])),
        overrides={f"{pack.name}/deck_acceleration.ballasted": -3.5},
    )
    assert bad.status is Status.ERROR


@pytest.mark.parametrize(
    "rid, key, col, limit",
    [
        ("tb10621:car-body-acceleration", "tb10621/car_body.vertical_acceleration", 0, 1.3),
        ("tb10621:wheel-unloading", "tb10621/wheel_unloading.ratio_limit", 1, 0.6),
    ],
)
def test_vbi_limits(rid, key, col, limit):
    """Smooth-track VBI only: a lower bound, so WARN within the limit and FAIL over it."""
    vals = [0.5, 0.3]
    r = run(TB, rid, make_context(vbi=_vbi(*vals)))
    assert (
        r.status is Status.WARN and r.demand == vals[col] and r.capacity == limit and r.unverified
    )
    assert r.note.startswith("smooth track: lower bound")
    at_vals = list(vals)
    at_vals[col] = limit
    assert run(TB, rid, make_context(vbi=_vbi(*at_vals))).utilisation == pytest.approx(1.0)
    over = list(vals)
    over[col] = limit * 1.01
    assert run(TB, rid, make_context(vbi=_vbi(*over))).status is Status.FAIL
    assert run(TB, rid, make_context()).status is Status.NOT_APPLICABLE
    assert run(TB, rid, make_context(vbi=_vbi(*vals)), overrides={key: 0.0}).status is Status.ERROR


def test_tb_deflection_worked_limit_na():
    ctx = make_context()
    r = run(TB, "tb10621:deflection", ctx)
    # ZK = 0.8 × LM71 (same geometry) → δ_ZK = 0.8 δ_LM71 exactly; 350 km/h, L ≤ 40 m → L/1600
    d_lm = F.load_model_effects(ctx.bridge, 250e3, 4, 1.6, 80e3, 0.8)["deflection_m"]
    assert r.demand == pytest.approx(0.8 * d_lm * 1e3, rel=1e-9)
    assert r.capacity == pytest.approx(32 / 1600 * 1e3) and r.status is Status.PASS and r.unverified
    assert (
        run(TB, "tb10621:deflection", make_context(max_line_speed_kmh=400)).status
        is Status.NOT_APPLICABLE
    )
    ratios = ((1400.0, 1400.0, 1000.0), (1500.0, 1600.0, 1100.0), (1600.0, 1900.0, 1500.0))
    n_at = 32e3 / r.demand
    at = run(
        TB,
        "tb10621:deflection",
        ctx,
        overrides={"tb10621/deflection.span_ratios": ((0, 0, 0), (0, 0, 0), (n_at, 0, 0))},
    )
    assert at.status is Status.PASS and at.utilisation == pytest.approx(1.0, abs=1e-12)
    assert deflection_ratio(300, 40.0, (250, 300, 350), (40, 80), ratios) == 1500
    assert deflection_ratio(260, 60.0, (250, 300, 350), (40, 80), ratios) == 1600
    assert deflection_ratio(350, 90.0, (250, 300, 350), (40, 80), ratios) == 1500
    assert deflection_ratio(200, 30.0, (250, 300, 350), (40, 80), ratios) is None


def test_tb_frequency_worked_limit_warn_na():
    r = run(TB, "tb10621:frequency", make_context())
    assert r.status is Status.PASS and r.capacity == pytest.approx(150 / 32) and r.unverified
    at = run(
        TB, "tb10621:frequency", make_context(bridge=paper_bridge(first_frequency_hz=150 / 32))
    )
    assert at.status is Status.PASS and at.utilisation == pytest.approx(1.0, abs=1e-12)
    low = run(TB, "tb10621:frequency", make_context(bridge=paper_bridge(first_frequency_hz=4.0)))
    assert low.status is Status.WARN and "coupling analysis" in low.note
    na = run(TB, "tb10621:frequency", make_context(bridge=paper_bridge(span_m=24.0)))
    assert na.status is Status.NOT_APPLICABLE and "check the printed table" in na.note


def test_uic_frequency():
    r = run(UIC, "uic776-2:frequency-limits", make_context())
    assert r.status is Status.PASS and r.unverified
    assert r.capacity == pytest.approx(94.76 * 32**-0.748)
    na = run(
        UIC,
        "uic776-2:frequency-limits",
        make_context(bridge=paper_bridge(span_m=150.0, I_m4=900.0)),
    )
    assert na.status is Status.NOT_APPLICABLE
    bad = run(
        UIC,
        "uic776-2:frequency-limits",
        make_context(),
        overrides={"uic776-2/frequency_limits.lower_long_coefficient": 1e6},
    )
    assert bad.status is Status.ERROR
