"""The linear vehicle model seen by the time-stepping core.

Coordinates are measured from the static state under gravity on a rigid level track, so gravity
and the static spring forces cancel and a vehicle on a level track starts exactly at rest.
"Units" (a car for VBI, an axle for the sprung-mass model) have internal DOFs ``u`` and ``n_w``
wheels each; the wheels stay in contact with the rail. Per unit the 2×2-partitioned matrices
of the suspension ``[[K_uu, K_uw], [K_wu, K_ww]]`` (and C alike), body masses ``M_uu`` and wheel
masses ``M_w`` (Bathe-style partition; the wheel displacements ``z`` are prescribed by the
contact condition, see :mod:`bridgecheck.solvers.time_stepping`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bridgecheck.errors import SolverError

__all__ = ["VehicleSystem"]


@dataclass(frozen=True, eq=False)
class VehicleSystem:
    """Linear vehicle model (static-equilibrium coordinates).

    Axles are numbered unit-major: axle ``k·n_w + j`` is wheel ``j`` of unit ``k``.

    Attributes:
        axle_positions_m: (n_ax,) distance behind the first axle.
        static_loads_n: (n_ax,) static contact force P (gravity load of the axle).
        wheel_mass_kg: (n_ax,) mass rigidly following the rail (wheelset, unsprung mass,
            or the whole axle mass in the moving-mass model; zeros → moving load).
        n_w: wheels per unit.
        m_uu, c_uu, k_uu: (n_units, n_u, n_u) unit internal matrices (n_u may be 0).
        c_uw, k_uw: (n_units, n_u, n_w) coupling of unit DOFs and wheel displacements.
        c_ww, k_ww: (n_units, n_w, n_w) suspension seen by the wheels.
        body_dof: index in ``u`` of the DOF reported as "body acceleration" (None → none).
        pitch_dof: index in ``u`` of the DOF reported as "body pitch acceleration" (None → none).
    """

    axle_positions_m: NDArray[np.float64]
    static_loads_n: NDArray[np.float64]
    wheel_mass_kg: NDArray[np.float64]
    n_w: int = 1
    m_uu: NDArray[np.float64] | None = None
    c_uu: NDArray[np.float64] | None = None
    k_uu: NDArray[np.float64] | None = None
    c_uw: NDArray[np.float64] | None = None
    k_uw: NDArray[np.float64] | None = None
    c_ww: NDArray[np.float64] | None = None
    k_ww: NDArray[np.float64] | None = None
    body_dof: int | None = None
    pitch_dof: int | None = None

    @property
    def n_axles(self) -> int:
        return int(self.axle_positions_m.shape[0])

    @property
    def n_units(self) -> int:
        return self.n_axles // self.n_w

    @property
    def n_u(self) -> int:
        return 0 if self.m_uu is None else int(self.m_uu.shape[1])

    @property
    def has_wheel_springs(self) -> bool:
        """True when the suspension acts on the wheels (K_ww or C_ww not zero)."""
        return (
            self.k_ww is not None
            and self.c_ww is not None
            and bool(np.any(self.k_ww != 0) or np.any(self.c_ww != 0))
        )

    def check(self) -> None:
        """SolverError unless every matrix has the shape its unit and wheel counts imply."""
        n_ax, nw = self.n_axles, self.n_w
        if n_ax % nw:
            raise SolverError(f"{n_ax} axles are not a whole number of {nw}-wheel units")
        nun, nu = self.n_units, self.n_u
        shapes: dict[str, tuple[NDArray[np.float64] | None, tuple[int, ...]]] = {
            "static_loads_n": (self.static_loads_n, (n_ax,)),
            "wheel_mass_kg": (self.wheel_mass_kg, (n_ax,)),
        }
        if nu:
            unit_shapes: tuple[tuple[str, tuple[int, ...]], ...] = (
                ("m_uu", (nun, nu, nu)),
                ("c_uu", (nun, nu, nu)),
                ("k_uu", (nun, nu, nu)),
                ("c_uw", (nun, nu, nw)),
                ("k_uw", (nun, nu, nw)),
            )
            for name, sh in unit_shapes:
                shapes[name] = (getattr(self, name), sh)
        for name in ("c_ww", "k_ww"):
            if getattr(self, name) is not None:
                shapes[name] = (getattr(self, name), (nun, nw, nw))
        for name, (arr, sh) in shapes.items():
            if arr is None or arr.shape != sh:
                got = None if arr is None else arr.shape
                raise SolverError(f"VehicleSystem.{name} has shape {got}, expected {sh}")
        for name, dof in (("body_dof", self.body_dof), ("pitch_dof", self.pitch_dof)):
            if dof is not None and not 0 <= dof < nu:
                raise SolverError(f"VehicleSystem.{name} = {dof} is not a unit DOF (0…{nu - 1})")

    def static_frequencies_hz(self) -> NDArray[np.float64]:
        """Natural frequencies of the units with their wheels held fixed (rigid ground) [Hz]."""
        if not self.n_u:
            return np.zeros(0)
        assert self.k_uu is not None and self.m_uu is not None
        from scipy.linalg import eigh

        out = []
        for k in range(self.n_units):
            w2 = eigh(self.k_uu[k], self.m_uu[k], eigvals_only=True)
            out.append(np.sqrt(np.clip(w2, 0, None)) / (2 * math.pi))
        return np.concatenate(out)

    def static_follow_matrix(self) -> NDArray[np.float64]:
        """(n_units, n_u, n_w) ``−K_uu⁻¹ K_uw``: the unit state that balances given wheel
        displacements (``K_uu u + K_uw z = 0``), used for the start on a rail profile."""
        if not self.n_u:
            return np.zeros((self.n_units, 0, self.n_w))
        assert self.k_uu is not None and self.k_uw is not None
        return np.asarray(-np.linalg.solve(self.k_uu, self.k_uw), dtype=float)
