"""A realistic CheckReport built by hand from a real Project, for the report tests.

The tables are synthetic but shaped like ``bridgecheck.check`` output (CheckReport docstring):
a resonance-shaped moving-load DAF curve, the corrected envelope (×1.10 in 0.90–1.05 V_res,1,
else ×1.05), a VBI cross-check band with one non-enveloping speed, a time history, and results
covering every status (pass, fail, warn, n/a, error, unverified, sub-results). The numbers are
only there to be rendered; the report tests check that they *appear* correctly, not physics.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck.analysis.report import CheckReport
from bridgecheck.analysis.resonance import resonance_speeds_kmh
from bridgecheck.rules import quantities as q
from bridgecheck.rules.results import CheckResult, ClauseRef, DataValue, PackInfo, Status
from bridgecheck.solvers.base import Response

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def _factor(v: np.ndarray, v1: float) -> np.ndarray:
    return np.where((v >= 0.90 * v1) & (v <= 1.05 * v1), 1.10, 1.05)


def synthetic_report(
    project: Any, *, speeds_step: float = 2.0, cross_check: bool = True, fail: bool = True
) -> CheckReport:
    """A CheckReport shaped like the real one, for ``project``."""
    f1 = float(project.bridge.frequency_hz(1))
    lo, hi = float(min(project.analysis.speeds)), float(max(project.analysis.speeds))
    v = np.arange(lo, hi + 1e-9, speeds_step)
    sweep_rows, res_rows, cc_rows = [], [], []
    for k, t in enumerate(project.trains):
        vres = resonance_speeds_kmh(f1, t.characteristic_length_m, 3)
        for i, vr in enumerate(vres, start=1):
            res_rows.append(
                dict(
                    train=t.name,
                    order=i,
                    speed_kmh=float(vr),
                    characteristic_length_m=t.characteristic_length_m,
                )
            )
        daf = (
            1.0
            + 0.02 * k
            + sum(
                0.35 / i * np.exp(-(((v - vr) / (0.03 * vr)) ** 2))
                for i, vr in enumerate(vres, start=1)
            )
        )
        acc = 0.4 + 3.2 * (daf - 1.0) ** 1.2 + 0.1 * k
        disp = 1.2 * daf
        for model, d in (("moving_load", daf), ("moving_mass", daf * 0.98)):
            sweep_rows += [
                dict(
                    train=t.name,
                    model=model,
                    speed_kmh=s,
                    daf=x,
                    max_displacement_mm=y,
                    max_acceleration_ms2=a,
                )
                for s, x, y, a in zip(v, d, disp, acc, strict=True)
            ]
        fac = _factor(v, float(vres[0]))
        sweep_rows += [
            dict(
                train=t.name,
                model="corrected_moving_load",
                speed_kmh=s,
                daf=x * c,
                max_displacement_mm=y * c,
                max_acceleration_ms2=a,
                daf_raw=x,
                correction_factor=c,
            )
            for s, x, y, a, c in zip(v, daf, disp, acc, fac, strict=True)
        ]
        if cross_check and t.has_vehicle_data:
            for i, vr in enumerate(vres, start=1):
                if not lo <= vr <= hi:
                    continue
                vs = np.arange(0.8 * vr, 1.2 * vr + 1e-9, 0.05 * vr)
                for j, s in enumerate(vs):
                    dc = float(np.interp(s, v, daf * _factor(v, float(vres[0]))))
                    dev = 0.02 + 0.04 * np.cos(j) - (0.09 if (i == 1 and j == 4) else 0.0)
                    cc_rows.append(
                        dict(
                            train=t.name,
                            order=i,
                            speed_kmh=float(s),
                            daf_corrected=dc,
                            daf_vbi=dc / (1 + dev),
                            deviation_rate=dev,
                            envelops=bool(dev >= 0),
                        )
                    )
    sweeps = pd.DataFrame(sweep_rows)
    resonance = pd.DataFrame(res_rows)
    cc = pd.DataFrame(cc_rows) if cc_rows else None

    corr = sweeps[sweeps.model == "corrected_moving_load"]
    gi = corr.daf.idxmax()
    gtrain, gspeed = corr.at[gi, "train"], float(corr.at[gi, "speed_kmh"])
    ai = corr.max_acceleration_ms2.idxmax()
    acc_max, acc_speed = float(corr.at[ai, "max_acceleration_ms2"]), float(corr.at[ai, "speed_kmh"])
    # shaped like check()'s governing table (per train design maxima with their speeds)
    gov_rows = []
    for name, g in corr.groupby("train", sort=False):
        i, j = g.daf.idxmax(), g.max_acceleration_ms2.idxmax()
        gov_rows.append(
            dict(
                train=name,
                max_daf=float(g.at[i, "daf"]),
                speed_at_max_daf_kmh=float(g.at[i, "speed_kmh"]),
                daf_source="corrected_moving_load",
                max_displacement_mm=float(g.at[i, "max_displacement_mm"]),
                speed_at_max_displacement_kmh=float(g.at[i, "speed_kmh"]),
                max_acceleration_ms2=float(g.at[j, "max_acceleration_ms2"]),
                speed_at_max_acceleration_kmh=float(g.at[j, "speed_kmh"]),
                acceleration_source="corrected_moving_load",
            )
        )
    governing = pd.DataFrame(gov_rows)

    en1990 = ClauseRef("EN 1990", "2002+A1:2005", "A2.4.4.2.1", "(4)P")
    en1991 = ClauseRef("EN 1991-2", "2003", "6.4.6.3.1", "", "Table 6.6")
    tb = ClauseRef("TB 10621", "2014", "7.3.2")
    limit = 3.5 if project.bridge.track == "ballasted" else 5.0
    acc_demand = acc_max if fail else min(acc_max, 0.9 * limit)
    results = [
        CheckResult.from_demand_capacity(
            rule_id="en1990-a2:A2.4.4.2.1-deck-acceleration",
            clause=en1990,
            title="Peak deck acceleration, ballasted track",
            demand=acc_demand,
            capacity=limit,
            unit="m/s²",
            governing={
                "train": gtrain,
                "speed_kmh": acc_speed,
                "x_m": 16.0,
                "model": "moving_load",
            },
            inputs={"cutoff_hz": 30.0, "track": project.bridge.track},
            pack="en1990-a2",
            quantity=q.DECK_ACCELERATION,
        ),
        CheckResult.from_demand_capacity(
            rule_id="en1991-2:6.4.6.3.1-damping",
            clause=en1991,
            title="Damping not above Table 6.6",
            demand=0.02,
            capacity=0.025,
            unit="-",
            pack="en1991-2",
            inputs={"span_m": project.bridge.span_m},
            quantity=q.DAMPING,
        ),
        CheckResult(
            rule_id="en1991-2:6.4.4-dynamic-analysis-required",
            clause=ClauseRef("EN 1991-2", "2003", "6.4.4", "", "Figure 6.9"),
            title="Is a dynamic analysis required",
            status=Status.PASS,
            pack="en1991-2",
            quantity=q.DYNAMIC_ANALYSIS_NEED,
            note="V > 200 km/h: dynamic analysis required",
            sub_results=(
                CheckResult.not_applicable(
                    rule_id="en1991-2:6.4.4-annex-f",
                    clause=ClauseRef("EN 1991-2", "2003", "Annex F"),
                    title="Annex F (v/n0)lim",
                    reason="Annex F tables not available",
                ),
            ),
        ),
        CheckResult(
            rule_id="bridgecheck:vbi-envelope",
            clause=ClauseRef("bridgecheck", "", "cross-check", "", "paper eq. (16)"),
            title="Corrected moving load envelops VBI",
            status=Status.WARN,
            demand=-0.07,
            capacity=0.0,
            unit="-",
            governing={"train": gtrain, "speed_kmh": gspeed},
            note="corrected model below VBI at one speed; VBI governs there",
            pack="bridgecheck",
        ),
        CheckResult(
            rule_id="tb10621:7.3.2-deflection",
            clause=tb,
            title="Deflection-to-span ratio",
            status=Status.PASS,
            demand=0.0004,
            capacity=1 / 1600,
            unit="-",
            utilisation=0.64,
            pack="tb10621",
            confidence="L",
            unverified=True,
            quantity=q.DECK_DEFLECTION,
        ),
        CheckResult(
            rule_id="uic776-2:3.2-broken",
            clause=ClauseRef("UIC 776-2", "2009", "3.2"),
            title="A rule that raised",
            status=Status.ERROR,
            pack="uic776-2",
            note="ZeroDivisionError: float division by zero",
        ),
    ]

    t = np.linspace(0.0, 4.0, 801)
    resp = Response(
        model="moving_load",
        train=gtrain,
        speed_m_s=gspeed / 3.6,
        x_m=np.array([project.bridge.span_m / 2]),
        time_s=t,
        displacement_m=(1e-3 * (1 + np.sin(2 * np.pi * f1 * t)) * np.exp(-0.1 * t))[:, None],
        velocity_m_s=None,
        acceleration_m_s2=(acc_max * np.sin(2 * np.pi * f1 * t) * np.exp(-0.1 * t))[:, None],
        max_displacement_m=2e-3,
        time_of_max_displacement_s=0.05,
        max_acceleration_m_s2=acc_max,
        time_of_max_acceleration_s=0.05,
        static_displacement_m=1e-3,
    )
    packs = (
        PackInfo("en1991-2", "EN 1991-2 traffic loads on bridges", "bridgecheck", "0.1.0", 1, 6),
        PackInfo("en1990-a2", "EN 1990 Annex A2", "bridgecheck", "0.1.0", 1, 3),
    )
    data_values = (
        DataValue(
            "en1990-a2.deck_acceleration.ballasted_m_s2",
            3.5,
            "m/s²",
            "A2.4.4.2.1(4)P",
            "EN 1990:2002+A1:2005",
            "H",
        ),
        DataValue("corrected_model.factor_in_band", 1.10, "-", "paper §3.3", "seed paper", "M"),
        DataValue("tb10621.deflection.span_ratio", 1600, "-", "7.3.2", "recollection", "L"),
    )
    return CheckReport(
        project=project,
        results=tuple(results),
        sweeps=sweeps,
        resonance=resonance,
        cross_check=cc,
        governing=governing,
        histories={f"{gtrain} at {gspeed:.0f} km/h": resp},
        packs=packs,
        data_values=data_values,
        settings={
            "corrected_model": {
                "factor_in_band": 1.10,
                "factor_elsewhere": 1.05,
                "band_low": 0.90,
                "band_high": 1.05,
                "source": "standards/corrected_model.toml (paper §3.3)",
            },
            "cross_check": {"band_low": 0.8, "band_high": 1.2, "on_miss": "warn"},
        },
        software={"numpy": np.__version__, "pandas": pd.__version__},
        created="2026-12-13T10:30:00",
        timings={"sweep": 1.5, "rules": 0.01},
    )


def evil_report(project: Any) -> CheckReport:
    """The CRH3 report with a bridge/project name that is an HTML injection attempt."""
    evil = '<img src="file:///etc/passwd">'
    bridge = replace(project.bridge, name=evil)
    trains = tuple(replace(t, name=evil + t.name) for t in project.trains[:1])
    p = replace(
        project,
        name=evil + "<script>alert(1)</script>",
        bridge=bridge,
        trains=trains,
        report={"title": '<link rel="stylesheet" href="http://example.invalid/x.css">'},
        meta={**project.meta, "engineer": "<b>&amp;</b>"},
    )
    return synthetic_report(p)
