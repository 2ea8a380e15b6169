"""Today's compiled kernel against outputs saved from the single-loop kernel it replaced.

The kernel was one 580-line compiled function; it is now split into small compiled helpers
(and made faster). ``data/kernel_reference.npz`` holds the outputs of the old kernel (commit
accc48c) on the paper case (8-car CRH3, 32 m, 10 modes, dt = 1 ms, 100 / 250 / 460 km/h) and on
a short case of every basis kind × vehicle model with convective terms, rail profile, approach
and initial vibration (``tests/_support/kernel_cases.py``): every history (every 50th / 10th row
and the last), every state (q, q̇, u, u̇), every maximum and the time of each maximum.

Tolerance: RTOL = 0 — bit for bit. The helpers perform the same floating-point operations in
the same order as the loop they came from (numba compiles without fast-math, so LLVM may not
reorder or fuse them); a difference of even one unit in the last place is a change of the
arithmetic and must be looked at, not absorbed.
"""

from __future__ import annotations

import numpy as np
import pytest

from _support.kernel_cases import DECIMATE, REFERENCE, feature_cases, outputs, paper_case

#: Largest accepted |new − old| relative to the peak |old| of each output (see docstring).
RTOL = 0.0


@pytest.fixture(scope="module")
def reference() -> dict[str, np.ndarray]:
    with np.load(REFERENCE) as data:
        return {k: data[k] for k in data.files}


def _compare(prefix: str, new: dict[str, np.ndarray], ref: dict[str, np.ndarray]) -> None:
    old = {k.split(":", 1)[1]: v for k, v in ref.items() if k.split(":", 1)[0] == prefix}
    assert old, prefix
    assert sorted(new) == sorted(old), prefix
    for key, a in old.items():
        b = new[key]
        assert b.shape == a.shape, (prefix, key)
        peak = float(np.abs(a).max()) if a.size else 0.0
        err = float(np.abs(b - a).max()) if a.size else 0.0
        assert err <= RTOL * peak, (prefix, key, err, peak)


@pytest.fixture(scope="module")
def paper_outputs() -> dict[str, np.ndarray]:
    return outputs(paper_case(), DECIMATE["paper"])


def test_paper_case_as_the_single_loop_kernel(reference, paper_outputs):
    """8-car CRH3 on the paper's 32 m span: all outputs at three speeds, bit for bit."""
    _compare("paper", paper_outputs, reference)


@pytest.mark.parametrize("name", sorted(feature_cases()))
def test_every_branch_as_the_single_loop_kernel(reference, name):
    """Every basis kind × model × convective / rail / initial vibration, bit for bit."""
    run = feature_cases()[name]
    _compare(name, outputs(run(), DECIMATE["feature"]), reference)


def test_the_comparison_can_fail(reference, paper_outputs):
    """A change of one unit in the last place of one saved value is detected."""
    new = dict(paper_outputs)
    key = "1/displacement_m"
    new[key] = new[key].copy()
    new[key][5, 0] = np.nextafter(new[key][5, 0], np.inf)
    with pytest.raises(AssertionError):
        _compare("paper", new, reference)
