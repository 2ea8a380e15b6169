"""Change every number of standards/, one at a time: what depends on it must change.

standards/ is the one home of every code, paper and train number. For each numeric value of each
file (the documents the rule packs and the pipeline read, ``paper/corrected_model.toml``,
``trains/*.toml``, ``trains/real/*.toml``) this test writes a copy of standards/ in which only
that number differs, points bridgecheck at the copy (``BRIDGECHECK_STANDARDS_PATH`` +
``clear_caches()``) and asserts that each *consumer* of the number sees the change. A copy of the
number left in code, or a value nobody reads, fails here and the case names the key.

Consumers ("probes"):

- ``rules`` — every built-in pack that reads the document, run through the engine on a set of
  hand-built contexts chosen so that every value takes part somewhere (each Table 6.6 row, both
  track types and maintenance levels, clamped and unclamped Φ, every TB 10621 table cell, ...).
  The results are compared without the engine's echo of the data read (``inputs["data:…"]``),
  so a value that is read but not used does not pass.
- ``check`` — ``bridgecheck.check`` on a small project (moving-load sweep, few speeds), results
  JSON without the data echo; for the values the pipeline itself reads (the paper's model).
- ``report`` — the HTML report text of a small moving-load check whose results do not depend on
  the value: only the report's own use of it can change the text.
- ``default_speeds`` — the speed grid of a project file without ``speeds_kmh``.
- ``bridge_cutoff`` — ``Bridge.acceleration_cutoff_hz()``, the solver's default cut-off.
- ``train`` — every library train (HSLM-A1…A10, HSLM-B, CRH3, the real trains), as built.

A value is perturbed by ×1.05 (floats), +1 (integers) or, inside a strictly increasing list, by 5 %
of the gap to its neighbour (the list stays ordered); :data:`PERTURB` names the few values that
need a larger or opposite change to cross into a case where they matter. ``[reference]`` tables
of train files are source values that tests read (``test_reference_values_are_read_by_tests``);
``schema`` is the file format version, not a number of the product.
"""

from __future__ import annotations

import copy
import itertools
import json
import math
import re
import shutil
import tomllib
from collections.abc import Callable, Iterator
from dataclasses import replace
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bridgecheck.analysis.pipeline import check
from bridgecheck.errors import BridgecheckError
from bridgecheck.model.bounds import DATA_KEYS as BOUNDS_DATA_KEYS
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.project import project_from_mapping
from bridgecheck.model.train_library import get_train, hslm_b, list_trains
from bridgecheck.packs.en1990_a2 import PACK as EN1990
from bridgecheck.packs.en1991_2 import PACK as EN1991
from bridgecheck.packs.tb10621 import PACK as TB
from bridgecheck.packs.uic776_2 import PACK as UIC
from bridgecheck.reporting.render import render_html
from bridgecheck.rules.data import clear_caches
from bridgecheck.rules.engine import run_packs
from bridgecheck.rules.registry import registry_from_packs
from bridgecheck.rules.testing import (
    design_frame,
    irregular_frame,
    make_context,
    pack_data,
    paper_bridge,
    vbi_frame,
)

from _support.projects import variant

ROOT = Path(__file__).resolve().parents[2]
SOURCE = ROOT / "standards"
PACKS = (EN1991, EN1990, UIC, TB)
TRAIN_FILES = sorted(p.relative_to(SOURCE).as_posix() for p in SOURCE.glob("trains/**/*.toml"))
DOC_FILES = sorted(
    p.relative_to(SOURCE).as_posix()
    for p in SOURCE.glob("*/*.toml")
    if not p.relative_to(SOURCE).as_posix().startswith("trains/")
)


# ---------------------------------------------------------------------------------- TOML text
def _key(k: str) -> str:
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _scalar(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list):
        return "[" + ", ".join(_scalar(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_scalar(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def _is_table_array(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _table(name: str, body: dict[str, Any], out: list[str]) -> None:
    plain = {k: v for k, v in body.items() if not isinstance(v, dict) and not _is_table_array(v)}
    if name:
        out.append(f"[{name}]")
    out += [f"{_key(k)} = {_scalar(v)}" for k, v in plain.items()]
    for k, v in body.items():
        sub = f"{name}.{_key(k)}" if name else _key(k)
        if isinstance(v, dict):
            _table(sub, v, out)
        elif _is_table_array(v):
            for row in v:
                out.append(f"[[{sub}]]")
                out += [f"{_key(a)} = {_scalar(b)}" for a, b in row.items()]


def dump_toml(data: dict[str, Any]) -> str:
    """TOML text of ``data`` (the shapes of the standards and train files; comments are lost)."""
    out: list[str] = []
    _table("", data, out)
    return "\n".join(out) + "\n"


# ------------------------------------------------------------------------------- the numbers
Path_ = tuple[Any, ...]


def _numbers(node: Any, path: Path_ = ()) -> Iterator[Path_]:
    if isinstance(node, bool):
        return
    if isinstance(node, (int, float)):
        yield path
    elif isinstance(node, dict):
        for k, v in node.items():
            yield from _numbers(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _numbers(v, (*path, i))


def _read(rel: str) -> dict[str, Any]:
    with open(SOURCE / rel, "rb") as fh:
        return tomllib.load(fh)


def _get(data: Any, path: Path_) -> Any:
    for p in path:
        data = data[p]
    return data


def _label(rel: str, path: Path_) -> str:
    """``doc/group.name[i]`` for document values, ``file:path`` for train files."""
    if rel in DOC_FILES and len(path) >= 3 and path[2] == "value":
        doc = _read(rel)["document"]["id"]
        return f"{doc}/{path[0]}.{path[1]}" + "".join(f"[{i}]" for i in path[3:])
    return f"{rel}:" + ".".join(str(p) for p in path)


def document_cases() -> list[tuple[str, Path_]]:
    """Every number of the standards documents: the ``value`` of each value table."""
    out = []
    for rel in DOC_FILES:
        for path in _numbers(_read(rel)):
            if path == ("document", "schema"):
                continue  # the file format version
            assert len(path) >= 3 and path[2] == "value", (rel, path)  # no stray numbers
            out.append((rel, path))
    return out


def train_cases() -> list[tuple[str, Path_]]:
    out = []
    for rel in TRAIN_FILES:
        for path in _numbers(_read(rel)):
            if path == ("schema",) or path[0] == "reference":
                continue  # format version; source values read by the tests (below)
            out.append((rel, path))
    return out


#: Values that need another change than the default to cross into a case where they matter:
#: the 1.5·f1 term of the acceleration cut-off governs over f3 = 9·f1 only beyond 9; Δζ is zero
#: just above its span limit anyway, so the limit has to move below a span that has Δζ > 0.
PERTURB: dict[str, Callable[[float], float]] = {
    "en1990-a2/deck_acceleration.cutoff_f1_factor": lambda x: 10.0 * x,
    "en1991-2/additional_damping.span_limit": lambda x: 0.95 * x,
}


def perturbed(rel: str, path: Path_) -> tuple[dict[str, Any], Any, Any]:
    """(the file's data with the one number changed, old value, new value)."""
    data = _read(rel)
    new_data = copy.deepcopy(data)
    parent = _get(new_data, path[:-1])
    old = parent[path[-1]]
    label = _label(rel, path)
    if label in PERTURB:
        new: Any = PERTURB[label](old)
    elif isinstance(old, int):
        new = old + 1
    elif isinstance(parent, list) and _increasing(parent) and len(parent) > 1:
        i = path[-1]
        gap = parent[i + 1] - old if i + 1 < len(parent) else old - parent[i - 1]
        new = old + 0.05 * gap
    else:
        new = old * 1.05 if old != 0 else 0.05
    parent[path[-1]] = new
    return new_data, old, new


def _increasing(xs: list[Any]) -> bool:
    return all(isinstance(x, (int, float)) for x in xs) and all(
        b > a for a, b in itertools.pairwise(xs)
    )


# ------------------------------------------------------------------------------ the copy
@pytest.fixture(scope="module")
def standards_copy(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """One copy of standards/ for the module, used by the baselines and every case."""
    root = tmp_path_factory.mktemp("std") / "standards"
    shutil.copytree(SOURCE, root)
    mp = pytest.MonkeyPatch()
    mp.setenv("BRIDGECHECK_STANDARDS_PATH", str(root))
    clear_caches()
    yield root
    mp.undo()
    clear_caches()


class Swap:
    """Write one file of the copy with changed data; restore it on exit."""

    def __init__(self, root: Path, rel: str, data: dict[str, Any]) -> None:
        self.path = root / rel
        self.data = data

    def __enter__(self) -> None:
        self.original = self.path.read_bytes()
        self.path.write_text(dump_toml(self.data), encoding="utf-8")
        clear_caches()

    def __exit__(self, *exc: object) -> None:
        self.path.write_bytes(self.original)
        clear_caches()


# ---------------------------------------------------------------------------- rule contexts
def _ctx(span: float, f1: float, v: float, **kw: Any) -> Any:
    bridge = paper_bridge(
        span_m=span,
        I_m4=11.092 * (span / 32.0) ** 3,
        first_frequency_hz=f1,
        track=kw.pop("track", "ballasted"),
        damping_ratio=0.01,
    )
    speeds = [0.6 * v, 0.9 * v, 1.2 * v]
    return make_context(
        bridge=bridge,
        max_line_speed_kmh=v,
        design=design_frame("T", speeds, [1.1, 1.4, 1.2], [0.8, 2.1, 1.5]),
        vbi=vbi_frame("T", speeds, [0.4, 1.2, 0.9], [0.1, 0.3, 0.2]),
        **kw,
    )


def _irregular(v: float) -> Any:
    """Irregular-track statistics (3 samples × 3 speeds) whose mean, p95 and max differ."""
    speeds = [0.6 * v, 0.9 * v, 1.2 * v]
    spread = [[0.8, 0.9, 1.0], [1.0, 1.1, 1.3], [0.9, 1.0, 1.1]]

    def scaled(base: float) -> list[list[float]]:
        return [[base * x for x in row] for row in spread]

    return irregular_frame(
        "T",
        speeds,
        {
            "body_acceleration_m_s2": scaled(0.6),
            "sperling": scaled(2.3),
            "wheel_unloading": scaled(0.3),
            "contact_loss": [[0.0] * 3] * 3,
        },
    )


def _girder_ctx(spans: list[float], continuity: str) -> Any:
    """A bridge of several spans (LΦ of continuous decks, the comfort span factors)."""
    bridge = Bridge.from_parameters(
        spans_m=spans,
        EI_Nm2=2.5e11,
        mass_kg_per_m=20000.0,
        damping_ratio=0.01,
        continuity=continuity,
        n_modes=3,
    )
    speeds = [150.0, 250.0, 300.0]
    return make_context(
        bridge=bridge,
        max_line_speed_kmh=250.0,
        design=design_frame("T", speeds, [1.1, 1.4, 1.2], [0.8, 2.1, 1.5]),
        bridge_type="prestressed_concrete",
    )


@cache
def rule_contexts() -> tuple[Any, ...]:
    """Inputs chosen so that every value of every pack document takes part in some result."""
    psc, steel, rc = "prestressed_concrete", "steel", "reinforced_concrete"
    out = [
        _ctx(32.0, 4.898, 350.0, bridge_type=psc),  # the paper's girder
        _ctx(15.0, 7.0, 160.0, bridge_type=steel, track="ballastless"),  # short, slow
        _ctx(15.0, 7.0, 160.0, bridge_type=steel, track_maintenance="careful"),
        _ctx(10.0, 10.0, 250.0, bridge_type=rc, extra={"comfort_level": "good"}),
        _ctx(32.0, 4.898, 350.0, extra={"comfort_level": "acceptable"}),
        _ctx(3.55, 30.0, 350.0),  # Φ at its upper caps
        _ctx(3.55, 30.0, 350.0, track_maintenance="careful"),
        _ctx(70.0, 2.5, 300.0, bridge_type=steel),  # Φ at its lower caps, cut-off from f_min
        _ctx(70.0, 2.5, 300.0, track_maintenance="careful"),
        _ctx(4.1, 25.0, 200.0),  # just inside the Figure 6.10 span range
        _ctx(102.0, 1.5, 300.0),  # just outside it
        _ctx(12.0, 9.0, 250.0, bridge_type=psc),  # Table 6.6 slope below the break span
        _ctx(20.5, 5.0, 250.0, bridge_type=psc),  # just beyond the break spans
        _ctx(29.0, 4.0, 250.0, bridge_type=psc),  # Δζ > 0 just below its span limit
        _ctx(20.0, 3.0, 336.96),  # Annex C: K = 0.78, above its limit
        _ctx(32.0, 4.898, 60.0),  # below the Annex C α speed
        _ctx(32.51, 4.898, 350.0),  # TB 10621 frequency table: span tolerance
        _ctx(32.0, 4.898, 360.0),  # speeds just above the TB 10621 tables
    ]
    out.append(_ctx(32.0, 4.898, 350.0, irregular=_irregular(350.0)))  # the vehicle checks
    for spans in ([30.0, 30.0], [30.0, 40.0, 30.0], [25.0] * 4, [25.0] * 5):  # Table 6.2 case 5.2
        out.append(_girder_ctx(spans, "continuous"))
    out.append(_girder_ctx([30.0] * 3, "simple"))  # a viaduct: the A2.4.4.3.2 span factor
    for v in (250.0, 251.0, 300.0, 301.0, 350.0):  # every row of the TB 10621 deflection table
        for span, f1 in ((32.0, 4.898), (41.0, 3.5), (60.0, 2.8), (82.0, 2.2), (90.0, 2.0)):
            out.append(_ctx(span, f1, v))
    return tuple(out)


def _without_echo(res: dict[str, Any]) -> dict[str, Any]:
    res = dict(res)
    res["inputs"] = {k: v for k, v in res["inputs"].items() if not k.startswith("data:")}
    res["sub_results"] = [_without_echo(s) for s in res["sub_results"]]
    return res


def rules_observation(doc_id: str, i: int) -> str:
    """Results of every pack reading ``doc_id`` on context ``i``, data echo removed."""
    packs = [p for p in PACKS if doc_id in p.data_files]
    data = pack_data(*packs)
    out = run_packs(registry_from_packs(packs).packs, rule_contexts()[i], data)
    return json.dumps([_without_echo(r.as_dict()) for r in out.results], sort_keys=True)


# ------------------------------------------------------------------------- pipeline probes
SMALL = variant(
    bridge={"type": "prestressed_concrete"},
    analysis={
        "speeds_kmh": {"from": 300, "to": 340, "step": 20},
        "max_line_speed_kmh": 300,
        "standards": ["UIC776-2"],
    },
)


def _project(**analysis: Any) -> Any:
    m = copy.deepcopy(SMALL)
    m["analysis"].update(analysis)
    for k in [k for k, v in m["analysis"].items() if v is None]:
        del m["analysis"][k]
    return project_from_mapping(m)


def _check_json(**analysis: Any) -> str:
    from bridgecheck.cli.check import report_as_dict

    d = report_as_dict(check(_project(**analysis), executor="serial"))
    d["results"] = [_without_echo(r) for r in d["results"]]
    for k in ("data_values", "packs", "software", "input_hash"):
        d.pop(k, None)
    return json.dumps(d, sort_keys=True)


def check_observation() -> str:
    """A corrected moving-load check and a VBI cross-check (CRH3, a few speeds near resonance)."""
    corrected = _check_json(model="corrected_moving_load")
    m = copy.deepcopy(SMALL)
    m["trains"] = [{"name": "CRH3", "cars": 2}]
    m["analysis"].update(
        model="corrected_moving_load",
        cross_check="vbi",
        speeds_kmh={"from": 400, "to": 480, "step": 40},
        max_line_speed_kmh=400,
    )
    from bridgecheck.cli.check import report_as_dict

    d = report_as_dict(check(project_from_mapping(m), executor="serial"))
    d["results"] = [_without_echo(r) for r in d["results"]]
    for k in ("data_values", "packs", "software", "input_hash"):
        d.pop(k, None)
    return corrected + json.dumps(d, sort_keys=True)


def report_observation() -> str:
    """HTML text (no figures) of a moving-load check whose results do not read the value, without
    the appendix that lists the data values (an echo): only the report's own use of a value can
    change the text."""
    rep = check(_project(), executor="serial")
    rep = replace(rep, created="(fixed)", timings={}, data_values=())
    return render_html(rep, figures=False)


def default_speeds_observation() -> str:
    return repr(_project(speeds_kmh=None).analysis.speeds_kmh)


def bridge_cutoff_observation() -> str:
    """Cut-offs of bridges where each term governs: f_min (low f1), f3 (the paper's girder)."""
    out = []
    for f1 in (2.0, 4.898):
        out.append(paper_bridge(first_frequency_hz=f1).acceleration_cutoff_hz())
    return repr(out)


def bounds_observation() -> str:
    """The mass bounds of the ballast form of ``[bridge.bounds]`` (density and depth from the
    standards defaults)."""
    m = copy.deepcopy(SMALL)
    m["bridge"]["bounds"] = {"ballast_share": 0.3, "ballast_density_kg_m3": [1500.0, 2600.0]}
    b = project_from_mapping(m).bounds
    assert b is not None and b.mass is not None
    return repr((b.mass.lower, b.mass.upper))


def irregularity_observation() -> str:
    """Every spectrum (S at wavenumbers across its band, σ over its band and a sub-band) and
    every comfort constant (classical Sperling on both sides of each break, the B_v weighting,
    the index of a test signal, the low-pass of a test signal)."""
    from bridgecheck.irregularity import comfort
    from bridgecheck.irregularity.spectra import Spectrum, preset_names

    out: list[Any] = []
    for name in preset_names():
        s = Spectrum.preset(name)
        lo, hi = s.omega_band_rad_m
        om = [lo * (hi / lo) ** (k / 40) for k in range(41)]
        om += [2 * math.pi * n * f for n in s.parameters.get("n_breaks", ()) for f in (0.99, 1.01)]
        inner = (s.band_m[0] * 1.2, s.band_m[1] / 1.2)
        out.append((name, s.psd(om).tolist(), s.rms_m(s.band_m), s.rms_m(inner)))
    for f in (0.51, 1.0, 5.8, 6.0, 19.5, 20.5):
        try:
            out.append(("classical", f, float(comfort.sperling_classical(0.5, f))))
        except BridgecheckError as exc:
            out.append(("classical", f, str(exc)))
    t = 1e-3 * np.arange(4000)
    sig = np.sin(2 * math.pi * 1.3 * t) + 0.3 * np.sin(2 * math.pi * 18.0 * t)
    out.append(("weighting", comfort.sperling_weighting([0.5, 1.0, 3.0, 8.0, 20.0]).tolist()))
    out.append(("index", float(comfort.sperling_index(sig, 1e-3))))
    out.append(
        ("lowpass", comfort.lowpass(sig + np.sin(2 * math.pi * 30 * t), 1e-3)[::97].tolist())
    )
    return repr(out)


def train_observation() -> str:
    trains = [get_train(n) for n in list_trains() if n != "HSLM-B"] + [hslm_b(10, 3.0)]
    return repr([(t, sorted(t.meta.items())) for t in trains])


# ------------------------------------------------------------------------------ the cases
#: Consumers of each value beyond the default (``rules`` for a pack document, ``train`` for a
#: train file). Keys ending in ``*`` match a group.
CONSUMERS: dict[str, tuple[str, ...]] = {
    "en1991-2/speeds.min_speed": ("rules", "default_speeds"),
    "en1991-2/speeds.design_speed_factor": ("rules", "default_speeds", "report"),
    "en1990-a2/deck_acceleration.cutoff_*": ("rules", "bridge_cutoff"),
    "paper/corrected_model.*": ("check", "report"),
    "paper/cross_check.*": ("check",),
    "en1991-2/mass_bounds.*": ("bounds",),
    "irregularity-*": ("irregularity",),
}


def consumers(label: str, default: str) -> tuple[str, ...]:
    for pattern, probes in CONSUMERS.items():
        if label == pattern or (pattern.endswith("*") and label.startswith(pattern[:-1])):
            return probes
    return (default,)


def _params() -> list[Any]:
    out = []
    for rel, path in document_cases():
        label = _label(rel, path)
        for probe in consumers(label, "rules"):
            out.append(pytest.param(rel, path, probe, id=f"{label}-{probe}"))
    for rel, path in train_cases():
        out.append(pytest.param(rel, path, "train", id=f"{_label(rel, path)}-train"))
    return out


def _observe(probe: str, doc_id: str) -> Iterator[str]:
    """The probe's observations, one at a time (so a case stops at the first that differs)."""
    if probe == "rules":
        for i in range(len(rule_contexts())):
            yield rules_observation(doc_id, i)
        return
    yield {
        "check": check_observation,
        "report": report_observation,
        "default_speeds": default_speeds_observation,
        "bridge_cutoff": bridge_cutoff_observation,
        "train": train_observation,
        "bounds": bounds_observation,
        "irregularity": irregularity_observation,
    }[probe]()


_BASELINES: dict[tuple[str, str], list[str]] = {}


def _baseline(probe: str, doc_id: str) -> list[str]:
    if (probe, doc_id) not in _BASELINES:
        _BASELINES[(probe, doc_id)] = list(_observe(probe, doc_id))
    return _BASELINES[(probe, doc_id)]


@pytest.mark.parametrize("rel, path, probe", _params())
def test_changing_the_number_changes_its_consumer(
    standards_copy: Path, rel: str, path: Path_, probe: str
) -> None:
    doc_id = str(_read(rel).get("document", {}).get("id", rel))
    base = _baseline(probe, doc_id)
    data, old, new = perturbed(rel, path)
    with Swap(standards_copy, rel, data):
        for i, obs in enumerate(_observe(probe, doc_id)):
            if obs != base[i]:
                return
    pytest.fail(
        f"{_label(rel, path)}: changed {old!r} → {new!r} in {rel}, but the {probe!r} consumer "
        "gave the same output: the value is not read (orphan) or a copy of it lives in code"
    )


# --------------------------------------------------------------------------- text values
#: Every text value of the standards documents (the statistic over the rail samples that a
#: vehicle check uses) and another allowed value: the rules' results must change with it.
TEXT_SWAPS: dict[str, str] = {
    "en1990-a2/irregular_track.statistic": "p95",
    "tb10621/irregular_track.comfort_statistic": "max",
    "tb10621/irregular_track.safety_statistic": "mean",
}


def text_cases() -> list[tuple[str, Path_]]:
    """Every ``unit = "text"`` value of the standards documents."""
    out = []
    for rel in DOC_FILES:
        for group, body in _read(rel).items():
            if not isinstance(body, dict):
                continue
            for name, v in body.items():
                if isinstance(v, dict) and v.get("unit") == "text":
                    out.append((rel, (group, name, "value")))
    return out


def test_every_text_value_is_registered() -> None:
    labels = {_label(rel, path) for rel, path in text_cases()}
    assert labels == set(TEXT_SWAPS), labels ^ set(TEXT_SWAPS)


@pytest.mark.parametrize("rel, path", text_cases(), ids=lambda x: str(x))
def test_changing_a_text_value_changes_the_rules(
    standards_copy: Path, rel: str, path: Path_
) -> None:
    doc_id = str(_read(rel)["document"]["id"])
    base = _baseline("rules", doc_id)
    data = copy.deepcopy(_read(rel))
    old = _get(data, path)
    _get(data, path[:-1])[path[-1]] = TEXT_SWAPS[_label(rel, path)]
    with Swap(standards_copy, rel, data):
        for i, obs in enumerate(_observe("rules", doc_id)):
            if obs != base[i]:
                return
    pytest.fail(f"{_label(rel, path)}: changed {old!r} in {rel}, but no rule result changed")


# ------------------------------------------------------------------------ the test's own parts
@pytest.mark.parametrize("rel", DOC_FILES + TRAIN_FILES)
def test_toml_writer_round_trips_every_file(rel: str) -> None:
    assert tomllib.loads(dump_toml(_read(rel))) == _read(rel)


def test_every_file_has_cases_and_the_perturbations_stay_valid() -> None:
    files = {rel for rel, _ in document_cases() + train_cases()}
    assert files == set(DOC_FILES + TRAIN_FILES)
    for rel, path in document_cases() + train_cases():
        _, old, new = perturbed(rel, path)
        assert new != old and math.isfinite(new), (rel, path)


def test_reference_values_are_read_by_tests() -> None:
    """``[reference]`` tables hold source values that only the train tests read: each must be
    read by one (no orphans)."""
    tests = "".join(
        (ROOT / "tests" / "model" / f).read_text(encoding="utf-8")
        for f in ("test_trains.py", "test_real_trains.py")
    )
    unread = [
        f"{rel}: {k}"
        for rel in TRAIN_FILES
        for k in _read(rel).get("reference", {})
        if f'"{k}"' not in tests
    ]
    assert not unread, unread


def test_every_pack_rule_reads_only_declared_and_existing_values() -> None:
    """Every data key a built-in rule declares exists (a typo would make the value an orphan)."""
    data = pack_data(*PACKS)
    for pack in PACKS:
        for r in pack.rules:
            for key in r.data:
                assert key in data, (r.id, key)


def test_no_document_value_is_left_undeclared() -> None:
    """Every document value is declared by some rule, or read by the pipeline (paper), by the
    project loader (the ballast defaults of ``[bridge.bounds]``) or by the irregularity package
    (its own probe above)."""
    declared = {k for pack in PACKS for r in pack.rules for k in r.data}
    declared |= set(BOUNDS_DATA_KEYS.values())
    for rel, path in document_cases():
        label = re.sub(r"\[\d+\]", "", _label(rel, path))
        assert label in declared or label.startswith(("paper/", "irregularity-")), label


def test_probes_run_without_errors(standards_copy: Path) -> None:
    """The baselines are real results, not errors that would hide a change."""
    for doc_id in ("en1991-2", "en1990-a2", "uic776-2", "tb10621"):
        for obs in _baseline("rules", doc_id):
            assert '"status": "error"' not in obs, doc_id
    try:
        _baseline("check", "paper")
    except BridgecheckError as exc:  # pragma: no cover - shown on failure
        pytest.fail(str(exc))


def test_observations_are_deterministic(standards_copy: Path) -> None:
    """Unchanged data gives the same observation twice: otherwise every case would pass."""
    for probe, doc_id in (
        ("rules", "en1991-2"),
        ("check", "paper"),
        ("report", "paper"),
        ("default_speeds", "en1991-2"),
        ("bridge_cutoff", "en1990-a2"),
        ("train", "hslm"),
        ("bounds", "en1991-2"),
        ("irregularity", "irregularity-german"),
    ):
        assert list(_observe(probe, doc_id)) == _baseline(probe, doc_id), probe
