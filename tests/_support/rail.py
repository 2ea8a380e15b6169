"""Tiny rail profiles for the solver tests (the library's own profiles live elsewhere).

Each one follows bridgecheck.solvers.track.RailProfile: elevation positive upward, x = 0 at the
entry support, evaluate(x) -> (r, r', r'') with analytic derivatives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SineProfile:
    """r = a sin(2π(x − x_from)/λ) on [x_min_m, x_max_m]."""

    amplitude_m: float
    wavelength_m: float
    x_min_m: float = -2000.0
    x_max_m: float = 4000.0

    @property
    def shortest_wavelength_m(self) -> float:
        return self.wavelength_m

    def evaluate(self, x_m):
        x = np.asarray(x_m, dtype=float)
        k = 2 * math.pi / self.wavelength_m
        s, c = np.sin(k * (x - self.x_min_m)), np.cos(k * (x - self.x_min_m))
        a = self.amplitude_m
        return a * s, a * k * c, -a * k * k * s


@dataclass(frozen=True)
class PolynomialProfile:
    """r = c0 + c1 x + c2 x² (a level offset, a grade, a vertical curve of radius 1/(2 c2))."""

    c0: float = 0.0
    c1: float = 0.0
    c2: float = 0.0
    x_min_m: float = -2000.0
    x_max_m: float = 4000.0

    def evaluate(self, x_m):
        x = np.asarray(x_m, dtype=float)
        r = self.c0 + self.c1 * x + self.c2 * x * x
        return r, self.c1 + 2 * self.c2 * x, np.full_like(x, 2 * self.c2)


@dataclass(frozen=True)
class SumProfile:
    """A sine on top of a polynomial (superposition tests)."""

    parts: tuple
    x_min_m: float = -2000.0
    x_max_m: float = 4000.0

    def evaluate(self, x_m):
        out = [np.zeros(np.shape(x_m)) for _ in range(3)]
        for p in self.parts:
            for o, v in zip(out, p.evaluate(x_m), strict=True):
                o += v
        return tuple(out)
