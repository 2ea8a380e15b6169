"""The validation report of the paper study: figures and a plain context for
``templates/study/paper.html``, rendered with the design-check report's machinery (autoescaped
jinja2, sanitised inline SVG, weasyprint with the confined URL fetcher, atomic write)."""

from __future__ import annotations

import datetime as _dt
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Literal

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
from bridgecheck.study.paper import ACCURACY_INDEX, MODELS4, PaperStudy
from bridgecheck.study.paper.sensitivity import SENSITIVITY_BAND

TEMPLATE = "study/paper.html"
_SPEED = "speed [km/h]"
#: The paper's accuracy index as a ±band in the deviation figures [%].
_ACCURACY_BAND_PCT = (-100 * ACCURACY_INDEX, 100 * ACCURACY_INDEX)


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
    return {
        "meta": _meta(study),
        "figs": _figures(study),
        "table3": _table(study.table3),
        "claims": [dict(r) for _, r in study.claims.iterrows()],
        "assumptions": [dict(r) for _, r in study.assumptions.iterrows()],
        "sensitivity": _table(study.sensitivity.copy(), _SENSITIVITY_COLUMNS),
        "sensitivity_band": "{:.2f}–{:.2f}".format(*SENSITIVITY_BAND[:2]),
        "mass_ratios": _table(_mass_ratio_summary(study.mass_ratios)),
        "corrected": _table(_corrected_summary(study.corrected_deviation)),
        "corrected_model": {
            "in_band": fmt_num(study.corrected.factor_in_band),
            "elsewhere": fmt_num(study.corrected.factor_elsewhere),
            "band": f"{study.corrected.band_low:g}–{study.corrected.band_high:g}",
        },
        "stiffness": _table(_stiffness_summary(study.stiffness)),
        "element": _table(_element_summary(study.element_study)),
        "avf_max_pct": fmt_num(float(study.analytic_vs_fe.difference_pct.abs().max()), 3),
        "timings": [{"stage": k, "seconds": fmt_num(v, 3)} for k, v in study.timings.items()],
        "config": [{"key": k, "value": str(v)} for k, v in vars(study.config).items()],
    }


def _meta(study: PaperStudy) -> dict[str, Any]:
    counts = study.claims.verdict.value_counts().to_dict()
    return {
        "title": "Validation: rerun of the seed paper's study",
        "project": "bridgecheck paper study",
        "software": f"bridgecheck {__version__}",
        "created": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "bridge": study.bridge.name,
        "train": f"CRH3 (paper Table 2 car), {len(study.train.vehicles)} cars",
        "input_hash": "paper study, built-in inputs",
        "v_res1": fmt_num(_v1(study), 5),
        "counts": {k: counts.get(k, 0) for k in ("agree", "partly", "disagree")},
        "total_s": fmt_num(sum(study.timings.values()), 3),
    }


def _v1(study: PaperStudy) -> float:
    """First resonance speed V_res,1 [km/h] (paper eq. (15))."""
    return float(study.table3.bridgecheck_kmh.to_numpy(dtype=float)[0])


# ---------------------------------------------------------------------------------- figures
def _figures(study: PaperStudy) -> dict[str, str]:
    """Every figure of the study as sanitised SVG, keyed ``fig5`` … ``fig19``."""
    figs: dict[str, str] = {}
    for draw in _FIGURES:
        figs.update(draw(study))
    return figs


def _resonance_lines(study: PaperStudy) -> list[float]:
    """Resonance speeds inside the speed range of the four-model comparison [km/h]."""
    cfg = study.config
    v_res = study.table3.bridgecheck_kmh.to_numpy(dtype=float)
    return [x for x in v_res if cfg.speed_from_kmh <= x <= cfg.speed_to_kmh]


def _base_deviation(study: PaperStudy) -> pd.DataFrame:
    """The four-model deviation table of the paper's own train."""
    dev = study.deviation
    return dev[dev.train == dev.train.iloc[0]]


def _fig5(study: PaperStudy) -> dict[str, str]:
    es = study.element_study
    nod = es[es.load_model == "nodal"]
    ref = nod[nod.element_size_m == nod.element_size_m.min()]
    series = [
        (f"{h:g} m, nodal loads", g.speed_kmh, g.max_displacement_mm, _pal(i))
        for i, (h, g) in enumerate(nod.groupby("element_size_m"))
    ]
    series.append(
        ("exact modal", ref.speed_kmh, ref.reference_mm, dict(color="black", lw=0.6, ls=":"))
    )
    return {
        "fig5": _lines(series, _SPEED, "max midspan displacement [mm]", "Fig. 5 element-size study")
    }


def _fig6_7(study: PaperStudy) -> dict[str, str]:
    a = study.analytic_vs_fe
    fig6 = _lines(
        [
            ("analytical (modal, exact)", a.speed_kmh, a.analytic_mm, _model_style("moving_load")),
            ("FE, 1 m elements", a.speed_kmh, a.fe_mm, dict(color="#d62728", lw=0.8, ls="--")),
        ],
        _SPEED,
        "max midspan displacement [mm]",
        "Fig. 6 analytic vs FE",
    )
    h7 = [(k, v) for k, v in study.histories.items() if k.startswith("fig7_")]
    fig7 = _lines(
        [
            (f"{k[5:]} km/h {lab}", v.time_s, v[col], dict(color=_PALETTE[i], lw=0.8, ls=ls))
            for i, (k, v) in enumerate(h7)
            for lab, col, ls in (("analytical", "analytic_mm", "-"), ("FE", "fe_mm", "--"))
        ],
        "time [s]",
        "midspan displacement [mm]",
        "Fig. 7 time histories",
    )
    return {"fig6": fig6, "fig7": fig7}


def _fig8_9(study: PaperStudy) -> dict[str, str]:
    base, vl = _base_deviation(study), _resonance_lines(study)

    def by_model(column: str) -> list[tuple[str, Any, Any, dict[str, Any]]]:
        return [
            (MODEL_LABELS[m], base.speed_kmh, base[column.format(m)], _model_style(m))
            for m in MODELS4
        ]

    return {
        "fig8": _lines(
            by_model("disp_mm_{}"),
            _SPEED,
            "max midspan displacement [mm]",
            "Fig. 8 four models",
            vlines=vl,
        ),
        "fig9": _lines(
            by_model("acc_{}"),
            _SPEED,
            "max midspan acceleration [m/s²]",
            "Fig. 9 four models",
            vlines=vl,
        ),
    }


def _fig10_11(study: PaperStudy) -> dict[str, str]:
    h10 = next(v for k, v in study.histories.items() if k.startswith("fig10_"))

    def by_model(suffix: str) -> list[tuple[str, Any, Any, dict[str, Any]]]:
        return [
            (MODEL_LABELS[m], h10.time_s, h10[f"{m}_{suffix}"], _model_style(m)) for m in MODELS4
        ]

    return {
        "fig10": _lines(
            by_model("mm"), "time [s]", "midspan displacement [mm]", "Fig. 10 histories"
        ),
        "fig11": _lines(
            by_model("ms2"), "time [s]", "midspan acceleration [m/s²]", "Fig. 11 histories"
        ),
    }


def _fig12_13(study: PaperStudy) -> dict[str, str]:
    base, vl = _base_deviation(study), _resonance_lines(study)
    figs = {}
    for key, column, what in (
        ("fig12", "dev_daf_{}", "DAF"),
        ("fig13", "dev_acc_{}", "acceleration"),
    ):
        figs[key] = _lines(
            [
                (MODEL_LABELS[m], base.speed_kmh, 100 * base[column.format(m)], _model_style(m))
                for m in MODELS4[:3]
            ],
            _SPEED,
            f"deviation rate of {what} [%]",
            f"Fig. {key[3:]} deviation",
            band=_ACCURACY_BAND_PCT,
            vlines=vl,
            hline=0.0,
        )
    return figs


def _fig14_17(study: PaperStudy) -> dict[str, str]:
    groups = list(study.mass_ratios.groupby("train", sort=False))
    v1 = _v1(study)
    figs = {}
    for key, m in (("fig14", "moving_load"), ("fig15", "moving_mass"), ("fig16", "sprung_mass")):
        figs[key] = _lines(
            [
                (f"mass ratio {name}", g.speed_kmh, 100 * g[f"dev_daf_{m}"], _pal(i))
                for i, (name, g) in enumerate(groups)
            ],
            _SPEED,
            f"deviation rate, {MODEL_LABELS[m]} [%]",
            key,
            band=_ACCURACY_BAND_PCT,
            vlines=[v1],
            hline=0.0,
        )
    figs["fig17"] = _lines(
        [
            (f"mass ratio {name}", g.speed_kmh, g.disp_mm_vbi, _pal(i))
            for i, (name, g) in enumerate(groups)
        ],
        _SPEED,
        "max midspan displacement, VBI [mm]",
        "Fig. 17",
    )
    return figs


def _fig18(study: PaperStudy) -> dict[str, str]:
    c, cm, v1 = study.corrected_deviation, study.corrected, _v1(study)
    fig = _lines(
        [
            (f"mass ratio {name}", g.speed_kmh, 100 * g.deviation_corrected, _pal(i))
            for i, (name, g) in enumerate(c.groupby("train", sort=False))
        ],
        _SPEED,
        "deviation rate, corrected moving load [%]",
        "Fig. 18",
        band=_ACCURACY_BAND_PCT,
        vlines=[cm.band_low * v1, cm.band_high * v1],
        hline=0.0,
    )
    return {"fig18": fig}


def _fig19(study: PaperStudy) -> dict[str, str]:
    fig = _lines(
        [
            (f"k1 = {g.k1_factor.iloc[0]:g}·k1,0", g.speed_kmh, 100 * g.deviation, _pal(i))
            for i, (_, g) in enumerate(study.stiffness.groupby("train", sort=False))
        ],
        _SPEED,
        "deviation rate, sprung mass vs VBI [%]",
        "Fig. 19",
        band=_ACCURACY_BAND_PCT,
        vlines=[_v1(study)],
        hline=0.0,
    )
    return {"fig19": fig}


_FIGURES: tuple[Callable[[PaperStudy], dict[str, str]], ...] = (
    _fig5,
    _fig6_7,
    _fig8_9,
    _fig10_11,
    _fig12_13,
    _fig14_17,
    _fig18,
    _fig19,
)


# ---------------------------------------------------------------------------------- tables
def _max_abs_pct(x: pd.Series) -> float:
    return float(100 * np.abs(x).max())


def _mass_ratio_summary(mr: pd.DataFrame) -> pd.DataFrame:
    """Table 4: per mass ratio, the largest |deviation| of each simplified model [%]."""
    return (
        mr.groupby("train", sort=False)
        .agg(
            mass_ratio=("mass_ratio", "first"),
            car_mass_t=("car_mass_t", "first"),
            max_abs_dev_moving_load=("dev_daf_moving_load", _max_abs_pct),
            max_abs_dev_moving_mass=("dev_daf_moving_mass", _max_abs_pct),
            max_abs_dev_sprung_mass=("dev_daf_sprung_mass", _max_abs_pct),
            peak_daf_vbi=("daf_vbi", "max"),
        )
        .reset_index()
        .rename(columns={"train": "ratio"})
    )


def _corrected_summary(c: pd.DataFrame) -> pd.DataFrame:
    """Fig. 18: per mass ratio, the deviation range of the raw and corrected models [%]."""
    return (
        c.groupby("train", sort=False)
        .agg(
            min_dev_raw_pct=("deviation_raw", lambda x: 100 * x.min()),
            min_dev_corrected_pct=("deviation_corrected", lambda x: 100 * x.min()),
            max_dev_corrected_pct=("deviation_corrected", lambda x: 100 * x.max()),
        )
        .reset_index()
        .rename(columns={"train": "ratio"})
    )


def _stiffness_summary(s: pd.DataFrame) -> pd.DataFrame:
    """Table 5: per primary stiffness, the largest |deviation| of the sprung mass [%]."""
    return (
        s.groupby("train", sort=False)
        .agg(
            k1_factor=("k1_factor", "first"),
            k1_MN_per_m_per_side=("k1_MN_per_m_per_side", "first"),
            k1_over_k2=("k1_over_k2", "first"),
            max_abs_dev_pct=("deviation", _max_abs_pct),
        )
        .reset_index()
        .rename(columns={"train": "condition"})
    )


def _element_summary(es: pd.DataFrame) -> pd.DataFrame:
    """Fig. 5: per load model and element size, the largest |error| [%]."""
    return (
        es.groupby(["load_model", "element_size_m"])
        .agg(
            n_elements=("n_elements", "first"),
            max_abs_error_pct=("error_pct", lambda x: np.abs(x).max()),
        )
        .reset_index()
    )


_SENSITIVITY_COLUMNS = (
    "assumption",
    "value",
    "model",
    "peak_daf",
    "speed_at_peak_kmh",
    "peak_acceleration_ms2",
    "change_daf_pct",
    "change_acceleration_pct",
)


def write_study_report(
    study: PaperStudy, path: str | os.PathLike[str], fmt: Literal["pdf", "html"] = "pdf"
) -> Path:
    """Render the study report and write it atomically (PDF or HTML)."""
    return write_report(build_study_context(study), path, fmt=fmt, template=TEMPLATE)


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
