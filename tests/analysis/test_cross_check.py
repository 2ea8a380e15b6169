"""VBI cross-check: bands, table, deviation rate (paper eq. 16), non-enveloping case caught."""

import numpy as np
import pandas as pd
import pytest

from bridgecheck.analysis import cross_check as xc
from bridgecheck.errors import InputError
from bridgecheck.rules.results import Status
from bridgecheck.rules.testing import simple_train

T = simple_train()
F1 = 4.898
V1 = 3.6 * F1 * 26.3


def _frames(speeds, daf_ml, daf_vbi):
    ml = pd.DataFrame(
        {"train": "T", "speed_kmh": speeds, "daf": daf_ml, "max_acceleration_ms2": 1.0}
    )
    vb = pd.DataFrame(
        {"train": "T", "speed_kmh": speeds, "daf": daf_vbi, "max_acceleration_ms2": 0.8}
    )
    return ml, vb


def test_bands_inside_range_only():
    s = xc.CrossCheckSettings()
    b = xc.bands(T, F1, (50.0, 500.0), s)
    inc = [x for x in b if x.included]
    assert [x.order for x in inc] == [1, 2, 3, 4]
    assert inc[0].low_kmh == pytest.approx(0.8 * V1) and inc[0].high_kmh == 500.0  # clipped
    assert all(not x.included and "orders" in x.reason for x in b if x.order > 4)
    b2 = xc.bands(T, F1, (50.0, 300.0), s)
    assert not b2[0].included and "outside" in b2[0].reason
    sp = xc.plan_speeds(T, F1, (50.0, 500.0), s)
    assert sp.min() >= 0.8 * V1 / 4 - 1e-9 and sp.max() <= 500.0
    assert np.isclose(sp, V1).any() and np.isclose(sp, V1 / 2).any()  # V_res,i included
    assert np.isclose(sp, 400.0).any()  # multiples of step


def test_enveloping_passes_and_deviation_rate():
    s = xc.CrossCheckSettings()
    speeds = [0.9 * V1, V1, 1.05 * V1]
    ml, vb = _frames(speeds, [2.2, 3.2, 2.4], [2.0, 3.0, 2.4])
    tab = xc.compare(T, F1, ml, vb, s, (50.0, 500.0))
    assert tab["deviation_rate"].tolist() == pytest.approx([0.1, 0.2 / 3.0, 0.0], rel=1e-12)
    assert tab["envelops"].tolist() == [True, True, True]  # equal values envelop
    r = xc.result(tab, s)
    assert r.status is Status.PASS and r.utilisation == pytest.approx(1.0)


@pytest.mark.parametrize("on_miss, status", [("warn", Status.WARN), ("fail", Status.FAIL)])
def test_not_enveloping_is_caught(on_miss, status):
    """Constructed case: VBI 5 % above the corrected model at V_res,1."""
    s = xc.CrossCheckSettings(on_miss=on_miss)
    ml, vb = _frames([0.95 * V1, V1], [2.0, 3.0], [1.9, 3.15])
    tab = xc.compare(T, F1, ml, vb, s, (50.0, 500.0))
    assert tab["envelops"].tolist() == [True, False]
    r = xc.result(tab, s)
    assert r.status is status
    assert r.utilisation == pytest.approx(1.05) and r.governing["speed_kmh"] == pytest.approx(V1)
    assert "does NOT envelop" in r.note and "VBI DAF governs" in r.note


def test_no_vehicle_data_is_not_applicable_never_faked():
    r = xc.result(None, xc.CrossCheckSettings(), [("HSLM-A1", "no vehicle data")])
    assert r.status is Status.NOT_APPLICABLE and "HSLM-A1: no vehicle data" in r.note
    assert r.demand is None


def test_speeds_must_match():
    ml, vb = _frames([V1], [3.0], [3.0])
    with pytest.raises(Exception, match="speeds"):
        xc.compare(T, F1, ml, vb.assign(speed_kmh=[V1 + 1]), xc.CrossCheckSettings(), (50.0, 500.0))


def test_settings_validation():
    with pytest.raises(InputError):
        xc.CrossCheckSettings(band_low=1.1)
    with pytest.raises(InputError):
        xc.CrossCheckSettings(on_miss="ignore")
