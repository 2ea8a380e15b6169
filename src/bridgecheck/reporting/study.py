"""The validation report of the paper study (issue #6): figures and a plain context for
``templates/study/paper.html``, rendered with the design-check report's machinery (autoescaped
jinja2, sanitised inline SVG, weasyprint with the confined URL fetcher, atomic write)."""

from __future__ import annotations

import datetime as _dt
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck import __version__
from bridgecheck.reporting.context import fmt_num
from bridgecheck.reporting.figures import (
    _MODEL_STYLE,
    _PALETTE,
    MODEL_LABELS,
    _new_figure,
    _style_axes,
    _to_svg,
)
from bridgecheck.reporting.render import write_report
from bridgecheck.study.paper import MODELS4, PaperStudy

TEMPLATE = "study/paper.html"


def _lines(
    series: Sequence[tuple[str, Any, Any, dict[str, Any]]],
    xlabel: str,
    ylabel: str,
    title: str,
    *,
    band: tuple[float, float] | None = None,
    vlines: Sequence[float] = (),
    height: float = 2.6,
    hline: float | None = None,
) -> str:
    fig = _new_figure(height)
    ax = fig.add_subplot()
    if band is not None:
        ax.axhspan(band[0], band[1], color="#dce6f2", lw=0, zorder=0, label="±5 % band")
    for v in vlines:
        ax.axvline(v, color="#999999", lw=0.6, ls=":", zorder=1)
    if hline is not None:
        ax.axhline(hline, color="#333333", lw=0.6, zorder=1)
    for label, x, y, style in series:
        ax.plot(np.asarray(x, dtype=float), np.asarray(y, dtype=float), label=label, **style)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    _style_axes(ax)
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(
            handles,
            labels,
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
            frameon=False,
            borderaxespad=0.0,
            fontsize=7,
            ncol=2 if len(handles) > 8 else 1,
        )
    return _to_svg(fig, title)


def _model_style(m: str) -> dict[str, Any]:
    return dict(_MODEL_STYLE.get(m, {}))


def _pal(i: int) -> dict[str, Any]:
    return dict(color=_PALETTE[i % len(_PALETTE)], lw=0.9)


def _table(df: pd.DataFrame, cols: Sequence[str] | None = None, sig: int = 4) -> dict[str, Any]:
    cols = list(cols or df.columns)
    rows = []
    for _, r in df[cols].iterrows():
        rows.append(
            [
                fmt_num(x, sig)
                if isinstance(x, (int, float, np.floating, np.integer)) and not isinstance(x, bool)
                else str(x)
                for x in r.tolist()
            ]
        )
    return {"columns": [str(c) for c in cols], "rows": rows}


def build_study_context(study: PaperStudy) -> dict[str, Any]:
    """Plain context (str, lists, dicts, SVG strings) for the study template."""
    cfg = study.config
    v_res = study.table3.bridgecheck_kmh.to_numpy(dtype=float)
    v1 = float(v_res[0])
    vl = [x for x in v_res if cfg.speed_from_kmh <= x <= cfg.speed_to_kmh]
    figs: dict[str, str] = {}

    es = study.element_study
    nod = es[es.load_model == "nodal"]
    ref = nod[nod.element_size_m == nod.element_size_m.min()]
    figs["fig5"] = _lines(
        [
            (f"{h:g} m, nodal loads", g.speed_kmh, g.max_displacement_mm, _pal(i))
            for i, (h, g) in enumerate(nod.groupby("element_size_m"))
        ]
        + [("exact modal", ref.speed_kmh, ref.reference_mm, dict(color="black", lw=0.6, ls=":"))],
        "speed [km/h]",
        "max midspan displacement [mm]",
        "Fig. 5 element-size study",
    )
    a = study.analytic_vs_fe
    figs["fig6"] = _lines(
        [
            ("analytical (modal, exact)", a.speed_kmh, a.analytic_mm, _model_style("moving_load")),
            ("FE, 1 m elements", a.speed_kmh, a.fe_mm, dict(color="#d62728", lw=0.8, ls="--")),
        ],
        "speed [km/h]",
        "max midspan displacement [mm]",
        "Fig. 6 analytic vs FE",
    )
    h7 = [(k, v) for k, v in study.histories.items() if k.startswith("fig7_")]
    figs["fig7"] = _lines(
        [
            (f"{k[5:]} km/h {lab}", v.time_s, v[col], dict(color=_PALETTE[i], lw=0.8, ls=ls))
            for i, (k, v) in enumerate(h7)
            for lab, col, ls in (("analytical", "analytic_mm", "-"), ("FE", "fe_mm", "--"))
        ],
        "time [s]",
        "midspan displacement [mm]",
        "Fig. 7 time histories",
    )

    base = study.deviation[study.deviation.train == study.deviation.train.iloc[0]]
    figs["fig8"] = _lines(
        [(MODEL_LABELS[m], base.speed_kmh, base[f"disp_mm_{m}"], _model_style(m)) for m in MODELS4],
        "speed [km/h]",
        "max midspan displacement [mm]",
        "Fig. 8 four models",
        vlines=vl,
    )
    figs["fig9"] = _lines(
        [(MODEL_LABELS[m], base.speed_kmh, base[f"acc_{m}"], _model_style(m)) for m in MODELS4],
        "speed [km/h]",
        "max midspan acceleration [m/s²]",
        "Fig. 9 four models",
        vlines=vl,
    )
    h10 = next(v for k, v in study.histories.items() if k.startswith("fig10_"))
    figs["fig10"] = _lines(
        [(MODEL_LABELS[m], h10.time_s, h10[f"{m}_mm"], _model_style(m)) for m in MODELS4],
        "time [s]",
        "midspan displacement [mm]",
        "Fig. 10 histories",
    )
    figs["fig11"] = _lines(
        [(MODEL_LABELS[m], h10.time_s, h10[f"{m}_ms2"], _model_style(m)) for m in MODELS4],
        "time [s]",
        "midspan acceleration [m/s²]",
        "Fig. 11 histories",
    )
    figs["fig12"] = _lines(
        [
            (MODEL_LABELS[m], base.speed_kmh, 100 * base[f"dev_daf_{m}"], _model_style(m))
            for m in MODELS4[:3]
        ],
        "speed [km/h]",
        "deviation rate of DAF [%]",
        "Fig. 12 deviation",
        band=(-5, 5),
        vlines=vl,
        hline=0.0,
    )
    figs["fig13"] = _lines(
        [
            (MODEL_LABELS[m], base.speed_kmh, 100 * base[f"dev_acc_{m}"], _model_style(m))
            for m in MODELS4[:3]
        ],
        "speed [km/h]",
        "deviation rate of acceleration [%]",
        "Fig. 13 deviation",
        band=(-5, 5),
        vlines=vl,
        hline=0.0,
    )
    mr = study.mass_ratios
    groups = list(mr.groupby("train", sort=False))
    for fig_no, m in (("fig14", "moving_load"), ("fig15", "moving_mass"), ("fig16", "sprung_mass")):
        figs[fig_no] = _lines(
            [
                (f"mass ratio {name}", g.speed_kmh, 100 * g[f"dev_daf_{m}"], _pal(i))
                for i, (name, g) in enumerate(groups)
            ],
            "speed [km/h]",
            f"deviation rate, {MODEL_LABELS[m]} [%]",
            fig_no,
            band=(-5, 5),
            vlines=[v1],
            hline=0.0,
        )
    figs["fig17"] = _lines(
        [
            (f"mass ratio {name}", g.speed_kmh, g.disp_mm_vbi, _pal(i))
            for i, (name, g) in enumerate(groups)
        ],
        "speed [km/h]",
        "max midspan displacement, VBI [mm]",
        "Fig. 17",
    )
    c = study.corrected_deviation
    figs["fig18"] = _lines(
        [
            (f"mass ratio {name}", g.speed_kmh, 100 * g.deviation_corrected, _pal(i))
            for i, (name, g) in enumerate(c.groupby("train", sort=False))
        ],
        "speed [km/h]",
        "deviation rate, corrected moving load [%]",
        "Fig. 18",
        band=(-5, 5),
        vlines=[study.corrected.band_low * v1, study.corrected.band_high * v1],
        hline=0.0,
    )
    s = study.stiffness
    figs["fig19"] = _lines(
        [
            (f"k1 = {g.k1_factor.iloc[0]:g}·k1,0", g.speed_kmh, 100 * g.deviation, _pal(i))
            for i, (name, g) in enumerate(s.groupby("train", sort=False))
        ],
        "speed [km/h]",
        "deviation rate, sprung mass vs VBI [%]",
        "Fig. 19",
        band=(-5, 5),
        vlines=[v1],
        hline=0.0,
    )

    # summary tables ------------------------------------------------------------------------
    mr_sum = (
        mr.groupby("train", sort=False)
        .agg(
            mass_ratio=("mass_ratio", "first"),
            car_mass_t=("car_mass_t", "first"),
            max_abs_dev_moving_load=("dev_daf_moving_load", lambda x: 100 * np.abs(x).max()),
            max_abs_dev_moving_mass=("dev_daf_moving_mass", lambda x: 100 * np.abs(x).max()),
            max_abs_dev_sprung_mass=("dev_daf_sprung_mass", lambda x: 100 * np.abs(x).max()),
            peak_daf_vbi=("daf_vbi", "max"),
        )
        .reset_index()
        .rename(columns={"train": "ratio"})
    )
    corr_sum = (
        c.groupby("train", sort=False)
        .agg(
            min_dev_raw_pct=("deviation_raw", lambda x: 100 * x.min()),
            min_dev_corrected_pct=("deviation_corrected", lambda x: 100 * x.min()),
            max_dev_corrected_pct=("deviation_corrected", lambda x: 100 * x.max()),
        )
        .reset_index()
        .rename(columns={"train": "ratio"})
    )
    k_sum = (
        s.groupby("train", sort=False)
        .agg(
            k1_factor=("k1_factor", "first"),
            k1_MN_per_m_per_side=("k1_MN_per_m_per_side", "first"),
            k1_over_k2=("k1_over_k2", "first"),
            max_abs_dev_pct=("deviation", lambda x: 100 * np.abs(x).max()),
        )
        .reset_index()
        .rename(columns={"train": "condition"})
    )
    sens = study.sensitivity.copy()

    claims = [dict(r) for _, r in study.claims.iterrows()]
    counts = study.claims.verdict.value_counts().to_dict()
    return {
        "meta": {
            "title": "Validation: rerun of the seed paper's study",
            "project": "bridgecheck paper study",
            "software": f"bridgecheck {__version__}",
            "created": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
            "bridge": study.bridge.name,
            "train": f"CRH3 (paper Table 2 car), {len(study.train.vehicles)} cars",
            "input_hash": "paper study, built-in inputs",
            "v_res1": fmt_num(v1, 5),
            "counts": {
                "agree": counts.get("agree", 0),
                "partly": counts.get("partly", 0),
                "disagree": counts.get("disagree", 0),
            },
            "total_s": fmt_num(sum(study.timings.values()), 3),
        },
        "figs": figs,
        "table3": _table(study.table3),
        "claims": claims,
        "assumptions": [dict(r) for _, r in study.assumptions.iterrows()],
        "sensitivity": _table(
            sens,
            [
                "assumption",
                "value",
                "model",
                "peak_daf",
                "speed_at_peak_kmh",
                "peak_acceleration_ms2",
                "change_daf_pct",
                "change_acceleration_pct",
            ],
        ),
        "mass_ratios": _table(mr_sum),
        "corrected": _table(corr_sum),
        "corrected_model": {
            "in_band": fmt_num(study.corrected.factor_in_band),
            "elsewhere": fmt_num(study.corrected.factor_elsewhere),
            "band": f"{study.corrected.band_low:g}–{study.corrected.band_high:g}",
        },
        "stiffness": _table(k_sum),
        "element": _table(
            es.groupby(["load_model", "element_size_m"])
            .agg(
                n_elements=("n_elements", "first"),
                max_abs_error_pct=("error_pct", lambda x: np.abs(x).max()),
            )
            .reset_index()
        ),
        "avf_max_pct": fmt_num(float(study.analytic_vs_fe.difference_pct.abs().max()), 3),
        "timings": [{"stage": k, "seconds": fmt_num(v, 3)} for k, v in study.timings.items()],
        "config": [{"key": k, "value": str(v)} for k, v in vars(cfg).items()],
    }


def write_study_report(study: PaperStudy, path: str | os.PathLike[str], fmt: str = "pdf") -> Path:
    """Render the study report and write it atomically (PDF or HTML)."""
    return write_report(build_study_context(study), path, fmt=fmt, template=TEMPLATE)  # type: ignore[arg-type]


def write_study_tables(study: PaperStudy, folder: str | os.PathLike[str]) -> list[Path]:
    """Every table of the study as CSV in ``folder`` (created), written atomically."""
    from bridgecheck.runtime.files import atomic_write_bytes

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    tables = {
        "table3": study.table3,
        "fig5_element_size": study.element_study,
        "fig6_analytic_vs_fe": study.analytic_vs_fe,
        "fig8_13_four_models": study.deviation,
        "table4_mass_ratios": study.mass_ratios,
        "fig18_corrected": study.corrected_deviation,
        "table5_stiffness": study.stiffness,
        "sensitivity": study.sensitivity,
        "claims": study.claims,
        "assumptions": study.assumptions,
    }
    tables.update({f"history_{k}": v for k, v in study.histories.items()})
    paths = []
    for name, df in tables.items():
        target = out / f"{name}.csv"
        atomic_write_bytes(target, df.to_csv(index=False, float_format="%.10g").encode("utf-8"))
        paths.append(target)
    return paths
