"""Solvers of the four train models (paper §2.1–2.4) behind one entry point.

Each model module exposes ``solve(bridge, train, speed_m_s, settings) -> Response`` and
optionally ``solve_many(bridge, train, speeds_m_s, settings) -> list[Response]``. Modules are
imported lazily by name so that a missing optional model does not break the others.

Dispatch (model, settings.discretisation) → module:

- ``moving_load`` + ``modal`` → :mod:`.moving_load` (exact modal solution, event propagation;
  several spans: :mod:`.moving_load_segments` on the girder's exact modes)
- ``moving_load`` + ``fe``    → :mod:`.moving_load_fe` (Newmark time stepping on the FE beam)
- ``moving_mass`` / ``sprung_mass`` / ``vbi`` → the module of that name (it handles both
  discretisations itself).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from types import ModuleType

import numpy as np
from numpy.typing import ArrayLike

from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import (
    DISCRETISATIONS,
    MODELS,
    Response,
    SolverSettings,
    deviation_rate,
)

__all__ = [
    "DISCRETISATIONS",
    "MODELS",
    "Response",
    "SolverSettings",
    "deviation_rate",
    "solve",
    "solve_many",
    "solver_module",
]


def _module_name(model: str, discretisation: str) -> str:
    if not isinstance(model, str) or model not in MODELS:
        raise InputError("model", model, "one of " + ", ".join(MODELS))
    if not isinstance(discretisation, str) or discretisation not in DISCRETISATIONS:
        raise InputError(
            "settings.discretisation", discretisation, "one of " + ", ".join(DISCRETISATIONS)
        )
    if model == "moving_load":
        return "moving_load" if discretisation == "modal" else "moving_load_fe"
    return model


def solver_module(model: str, settings: SolverSettings | None = None) -> ModuleType:
    """The module implementing ``model`` with ``settings.discretisation`` (imported lazily)."""
    st = SolverSettings() if settings is None else settings
    if not isinstance(st, SolverSettings):
        raise InputError("settings", type(st).__name__, "a SolverSettings instance")
    name = _module_name(model, st.discretisation)
    try:
        return importlib.import_module(f"{__name__}.{name}")
    except ModuleNotFoundError as exc:
        if exc.name == f"{__name__}.{name}":
            raise InputError(
                "model",
                model,
                f"an installed model; module bridgecheck.solvers.{name} is not "
                "available in this build",
            ) from None
        raise


def _check_inputs(bridge: object, train: object) -> None:
    if not isinstance(bridge, Bridge):
        raise InputError("bridge", type(bridge).__name__, "a bridgecheck Bridge")
    if not isinstance(train, Train):
        raise InputError("train", type(train).__name__, "a bridgecheck Train")


def solve(
    bridge: Bridge,
    train: Train,
    speed_m_s: float,
    model: str = "moving_load",
    settings: SolverSettings | None = None,
) -> Response:
    """One passage of ``train`` over ``bridge`` at ``speed_m_s`` [m/s] with ``model``."""
    _check_inputs(bridge, train)
    st = SolverSettings() if settings is None else settings
    return solver_module(model, st).solve(bridge, train, speed_m_s, st)


def solve_many(
    bridge: Bridge,
    train: Train,
    speeds_m_s: Sequence[float] | ArrayLike,
    model: str = "moving_load",
    settings: SolverSettings | None = None,
) -> list[Response]:
    """One :class:`Response` per speed; batched when the model module offers ``solve_many``."""
    _check_inputs(bridge, train)
    st = SolverSettings() if settings is None else settings
    mod = solver_module(model, st)
    speeds = np.atleast_1d(np.asarray(speeds_m_s, dtype=float))
    many = getattr(mod, "solve_many", None)
    if many is not None:
        return list(many(bridge, train, speeds, st))
    return [mod.solve(bridge, train, float(s), st) for s in speeds]
