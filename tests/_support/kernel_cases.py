"""Cases of the compiled-kernel regression test and the outputs they are compared on.

``tests/solvers/data/kernel_reference.npz`` holds these outputs as computed by the single-loop
kernel (commit accc48c, before the kernel was split into small compiled helpers and made
faster); ``tests/solvers/test_kernel_regression.py`` recomputes them with today's kernel.
Regenerate (only when a change of the numbers is intended and documented) with::

    python tests/_support/kernel_cases.py

Cases: the paper's case (8-car CRH3 on the 32 m span, 10 modes, dt = 1 ms, three speeds,
histories and states) and a short 2-car case for every basis kind × vehicle model with
convective terms, a rail profile, an approach, different step counts per speed and an initial
bridge vibration, so that every branch of the kernel is exercised.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from bridgecheck.solvers import moving_load_fe, moving_mass, sprung_mass, vbi
from bridgecheck.solvers.discretisation import (
    fe_basis,
    fe_basis_from_beam,
    modal_basis,
    rigid_basis,
    simple_spans_basis,
)
from bridgecheck.solvers.fe_beam import fe_beam_from_nodes
from bridgecheck.solvers.time_stepping import Passage, integrate

try:
    from _support.paper_case import crh3, paper_bridge
    from _support.rail import SineProfile
except ImportError:  # run as a script
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from _support.paper_case import crh3, paper_bridge
    from _support.rail import SineProfile

REFERENCE = Path(__file__).resolve().parents[1] / "solvers" / "data" / "kernel_reference.npz"

#: Every DECIMATE-th row of a history is stored (and always the last one).
DECIMATE = {"paper": 50, "feature": 10}

SERIES = (
    "displacement_m",
    "velocity_m_s",
    "acceleration_m_s2",
    "contact_force_n",
    "body_acceleration_m_s2",
    "body_pitch_acceleration_rad_s2",
)
MAXIMA = (
    "max_displacement_m",
    "time_of_max_displacement_s",
    "max_acceleration_m_s2",
    "time_of_max_acceleration_s",
    "max_body_acceleration_m_s2",
    "min_contact_force_n",
    "max_contact_force_n",
    "max_body_pitch_acceleration_rad_s2",
)


def _nonuniform_basis():
    b = paper_bridge()
    x = 32.0 * (np.linspace(0, 1, 25) + 0.03 * np.sin(np.linspace(0, 2 * np.pi, 25)))
    beam = fe_beam_from_nodes(x, b.ei_nm2, b.mass_kg_per_m, [0, 24], b.damping_ratio)
    return fe_basis_from_beam(beam, damping_ratio=0.02, cutoff_hz=44.1, n_modes=8)


BASES: dict[str, Callable[[], object]] = {
    "modal": lambda: modal_basis(paper_bridge(), 6),
    "fe": lambda: fe_basis(paper_bridge(), 2.0, n_modes=12),
    "fenodal": lambda: fe_basis(paper_bridge(), 4.0, load_model="nodal"),
    "fenonuniform": _nonuniform_basis,
    "segments": lambda: simple_spans_basis([20.0, 32.0], 3.9e11, 3.8e4, 0.02, 4),
    "rigid": rigid_basis,
}
SYSTEMS = {
    "movingload": moving_load_fe._system,
    "movingmass": moving_mass.system,
    "sprungmass": sprung_mass.system,
    "vbi": vbi.system,
}
#: (model, convective, rail, initial vibration) per basis kind.
VARIANTS = (
    ("vbi", False, True, False),
    ("vbi", True, False, False),
    ("movingmass", True, True, False),
    ("movingload", False, False, True),
    ("sprungmass", False, True, False),
    ("vbi", False, False, True),
)


def paper_case() -> list[Passage]:
    """8-car CRH3, 32 m, 10 modes, dt = 1 ms, 100 / 250 / 460 km/h, histories and states."""
    basis = modal_basis(paper_bridge(), 10)
    tr = crh3(8)
    speeds = np.array([100.0, 250.0, 460.0]) / 3.6
    n_steps = np.ceil(((32.0 + tr.length_m) / speeds + 0.5) / 1e-3).astype(int)
    return integrate(
        basis,
        vbi.system(tr),
        speeds,
        1e-3,
        n_steps,
        x_out_m=[8.0, 16.0],
        keep_states=True,
        compiled=True,
    )


def feature_cases() -> dict[str, Callable[[], list[Passage]]]:
    """name → a run of the kernel (the names are the keys' prefixes in the reference file)."""
    cases: dict[str, Callable[[], list[Passage]]] = {}
    for bname, make_basis in BASES.items():
        for model, conv, rail, vibrating in VARIANTS:
            if conv and bname == "fenodal":
                continue  # no shape derivatives: refused on both paths (test_kernel.py)
            name = f"{bname}-{model}-c{int(conv)}-r{int(rail)}-q{int(vibrating)}"
            cases[name] = _feature_run(make_basis, model, conv, rail, vibrating)
    return cases


def _feature_run(
    make_basis: Callable[[], object], model: str, conv: bool, rail: bool, vibrating: bool
) -> Callable[[], list[Passage]]:
    def run() -> list[Passage]:
        basis = make_basis()
        n = basis.n  # type: ignore[attr-defined]
        q0 = 1e-3 * np.linspace(1.0, 0.2, n) if vibrating and n else None
        return integrate(
            basis,  # type: ignore[arg-type]
            SYSTEMS[model](crh3(2)),
            [35.0, 90.0],
            1e-3,
            [300, 260],
            x_out_m=[10.0, 16.0] if n else [],
            front_x0_m=-60.0 if vibrating else -8.0,
            convective=conv,
            keep_states=True,
            q0=q0,
            qd0=None if q0 is None else -0.5 * q0,
            profile=SineProfile(1.5e-3, 11.0) if rail else None,
            compiled=True,
        )

    return run


def outputs(passages: list[Passage], every: int) -> dict[str, np.ndarray]:
    """Every history (every ``every``-th row and the last), state and maximum of each speed."""
    out: dict[str, np.ndarray] = {}
    for i, p in enumerate(passages):
        rows = np.unique(np.r_[np.arange(0, p.n_steps + 1, every), p.n_steps])
        for name in SERIES:
            a = getattr(p, name)
            if a is not None:
                out[f"{i}/{name}"] = np.asarray(a)[rows]
        for name, a in p.states.items():
            out[f"{i}/state_{name}"] = np.asarray(a)[rows]
        for name in MAXIMA:
            a = getattr(p, name)
            if a is not None:
                out[f"{i}/{name}"] = np.atleast_1d(np.asarray(a, dtype=float))
    return out


def all_outputs() -> dict[str, np.ndarray]:
    """The paper case and every feature case, keys ``case:speed/output``."""
    out = {f"paper:{k}": v for k, v in outputs(paper_case(), DECIMATE["paper"]).items()}
    for name, run in feature_cases().items():
        out.update({f"{name}:{k}": v for k, v in outputs(run(), DECIMATE["feature"]).items()})
    return out


if __name__ == "__main__":
    REFERENCE.parent.mkdir(parents=True, exist_ok=True)
    data = all_outputs()
    np.savez_compressed(REFERENCE, **data)
    print(f"{REFERENCE}: {len(data)} arrays, {REFERENCE.stat().st_size / 1e3:.0f} kB")
