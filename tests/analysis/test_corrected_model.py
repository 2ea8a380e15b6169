"""Corrected moving-load model: factors at the band edges (inclusive) and just outside."""

import numpy as np
import pandas as pd
import pytest

from bridgecheck.analysis import corrected_model as corr
from bridgecheck.errors import InputError
from bridgecheck.rules.data import load_standards
from bridgecheck.rules.testing import simple_train
from bridgecheck.runtime.resources import standards_dir

DATA = load_standards({"paper": standards_dir() / "paper/corrected_model.toml"})


def test_values_from_standards_with_source():
    cm = corr.CorrectedModel.from_data(DATA)
    assert (cm.factor_in_band, cm.factor_elsewhere, cm.band_low, cm.band_high) == (
        1.10,
        1.05,
        0.90,
        1.05,
    )
    assert all("paper" in s for s in cm.sources.values())


def test_band_edges_inclusive_and_just_outside():
    cm = corr.CorrectedModel.from_data(DATA)
    v1 = corr.first_resonance_kmh(simple_train(), 4.898)  # 3.6·4.898·26.3 = 463.74 km/h
    assert v1 == pytest.approx(3.6 * 4.898 * 26.3, rel=1e-15)
    eps = 1e-6 * v1  # well above the 1e-9 edge tolerance, far below any speed step
    s = np.array([0.90 * v1, 1.05 * v1, 0.90 * v1 - eps, 1.05 * v1 + eps, v1, 50.0, 500.0])
    assert cm.factors(s, v1).tolist() == [1.10, 1.10, 1.05, 1.05, 1.10, 1.05, 1.05]


def test_override_and_provenance():
    cm = corr.CorrectedModel.from_data(DATA, {"factor_in_band": 1.2, "band_high": 1.1})
    assert cm.factor_in_band == 1.2 and cm.band_high == 1.1 and cm.factor_elsewhere == 1.05
    assert cm.sources["factor_in_band"].startswith("project")
    assert "paper" in cm.sources["factor_elsewhere"]
    with pytest.raises(InputError):
        corr.CorrectedModel(factor_in_band=0.9)
    with pytest.raises(InputError):
        corr.CorrectedModel(band_low=1.1, band_high=1.0)


def test_apply_multiplies_daf_and_displacement_only():
    df = pd.DataFrame(
        {
            "train": "T",
            "model": "moving_load",
            "speed_kmh": [100.0, 450.0],
            "daf": [1.1, 2.5],
            "max_displacement_mm": [1.1, 2.5],
            "static_displacement_mm": [1.0, 1.0],
            "max_acceleration_ms2": [0.3, 1.7],
        }
    )
    out = corr.apply(df, corr.CorrectedModel(), 463.74)
    assert out["correction_factor"].tolist() == [1.05, 1.10]
    assert out["daf"].tolist() == pytest.approx([1.1 * 1.05, 2.5 * 1.10], rel=1e-15)
    assert out["max_displacement_mm"].tolist() == pytest.approx([1.1 * 1.05, 2.5 * 1.10], rel=1e-15)
    assert out["static_displacement_mm"].tolist() == [1.0, 1.0]
    assert out["max_acceleration_ms2"].tolist() == [0.3, 1.7]  # acceleration not corrected
    assert out["daf_raw"].tolist() == [1.1, 2.5] and set(out["model"]) == {"corrected_moving_load"}
    assert out["in_band"].tolist() == [False, True]
    # without a characteristic length the larger factor applies everywhere (conservative)
    assert corr.apply(df, corr.CorrectedModel(), None)["correction_factor"].tolist() == [1.10, 1.10]
    with pytest.raises(InputError):
        corr.apply(df.assign(model="vbi"), corr.CorrectedModel(), 463.74)
