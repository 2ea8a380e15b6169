"""Run the time-stepping and the moving-load tests on both paths: numpy and compiled.

Every test of the modules below runs twice, with ``BRIDGECHECK_KERNEL`` = ``numpy`` and
``compiled`` (``SolverSettings.kernel = "auto"`` and ``integrate(compiled=None)`` follow it);
the assertions are the same on both paths.
"""

from __future__ import annotations

import pytest

from bridgecheck.solvers.kernel import KERNEL_ENV, compiled_available

TIME_STEPPED = {
    "test_bases",
    "test_fe_beam",
    "test_fe_load_model",
    "test_model_limits",
    "test_moving_load",
    "test_moving_load_properties",
    "test_moving_mass",
    "test_newmark",
    "test_numerical_guards",
    "test_rail_profile",
    "test_sprung_mass",
    "test_track_pair",
    "test_vbi",
}


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "kernel_path" in metafunc.fixturenames:
        module = metafunc.module.__name__.rsplit(".", 1)[-1]
        paths = ["numpy", "compiled"] if module in TIME_STEPPED else ["default"]
        metafunc.parametrize("kernel_path", paths, indirect=True)


@pytest.fixture(autouse=True)
def kernel_path(request: pytest.FixtureRequest) -> str:
    path = getattr(request, "param", "default")
    if path == "default":
        yield path
        return
    assert compiled_available(), "numba is a dependency: the compiled kernel must import"
    mp = pytest.MonkeyPatch()
    mp.setenv(KERNEL_ENV, path)
    try:
        yield path
    finally:
        mp.undo()
