"""bridgecheck — train-induced vibration checks of railway bridges.

The everyday API::

    from bridgecheck import Bridge, get_train, load_project, check, sweep, solve

    project = load_project("examples/crh3_32m.toml")
    report = check(project)              # CheckReport: every CheckResult, tables as DataFrames
    report.summary()                     # one row per check

    bridge = Bridge.from_parameters(span_m=32.0, E_Pa=3.55e10, I_m4=11.092,
                                    first_frequency_hz=4.898)
    df = sweep(bridge, get_train("HSLM-A1"), range(150, 421), model="moving_load")

Where things live (``docs/architecture.md`` has the map): ``model`` (bridge, trains, project
file), ``solvers`` (the four train models), ``analysis`` (resonance speeds, sweeps, corrected
model, VBI cross-check, the check pipeline), ``rules`` and ``packs`` (the rule engine and the
design-code packs), ``reporting`` (report context, figures, PDF), ``batch`` (a whole line),
``study`` (the seed paper's study), ``cli`` (one module per command), ``runtime`` (files,
executors, progress), ``testing`` (hypothesis strategies).

The public names below are imported on first use, so ``import bridgecheck`` stays cheap.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: public name -> module that defines it
_PUBLIC: dict[str, str] = {
    "Bridge": "bridgecheck.model.bridge",
    "Project": "bridgecheck.model.project",
    "load_project": "bridgecheck.model.project",
    "Train": "bridgecheck.model.train",
    "Vehicle": "bridgecheck.model.train",
    "get_train": "bridgecheck.model.train_library",
    "list_trains": "bridgecheck.model.train_library",
    "solve": "bridgecheck.solvers",
    "sweep": "bridgecheck.analysis.sweeps",
    "sweep_many": "bridgecheck.analysis.sweeps",
    "check": "bridgecheck.analysis.pipeline",
    "BridgecheckError": "bridgecheck.errors",
    "InputError": "bridgecheck.errors",
    "RulePackError": "bridgecheck.errors",
    "SolverError": "bridgecheck.errors",
    "StandardDataError": "bridgecheck.errors",
}

__all__ = [
    "Bridge",
    "BridgecheckError",
    "InputError",
    "Project",
    "RulePackError",
    "SolverError",
    "StandardDataError",
    "Train",
    "Vehicle",
    "__version__",
    "check",
    "get_train",
    "list_trains",
    "load_project",
    "solve",
    "sweep",
    "sweep_many",
]

if TYPE_CHECKING:
    from bridgecheck.analysis.pipeline import check
    from bridgecheck.analysis.sweeps import sweep, sweep_many
    from bridgecheck.errors import (
        BridgecheckError,
        InputError,
        RulePackError,
        SolverError,
        StandardDataError,
    )
    from bridgecheck.model.bridge import Bridge
    from bridgecheck.model.project import Project, load_project
    from bridgecheck.model.train import Train, Vehicle
    from bridgecheck.model.train_library import get_train, list_trains
    from bridgecheck.solvers import solve


#: public submodules, imported on first use (``bridgecheck.bounds.envelope(project)``)
_SUBMODULES = ("bounds",)


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562)."""
    if name in _SUBMODULES:
        return import_module(f"bridgecheck.{name}")
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'bridgecheck' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_PUBLIC) | set(_SUBMODULES))
