"""FE point-load models: consistent (Hermite) vs nodal split — explains the paper's Fig. 5."""

import numpy as np
import pytest

from bridgecheck.errors import InputError
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.discretisation import fe_basis
from bridgecheck.study.element_size import element_size_study
from bridgecheck.study.paper import paper_bridge, paper_train


def test_nodal_shape_is_linear_between_nodes():
    b = paper_bridge()
    basis = fe_basis(b, 8.0, load_model="nodal")
    n0, n1 = basis.shape(8.0), basis.shape(16.0)
    # a load 1/4 into the element is split 3/4 : 1/4 between its nodes (exact)
    np.testing.assert_allclose(basis.shape(10.0), 0.75 * n0 + 0.25 * n1, atol=1e-14)
    # at the nodes both load models coincide (Hermite functions are nodal there)
    np.testing.assert_allclose(fe_basis(b, 8.0).shape(16.0), n1, atol=1e-12)


def test_nodal_error_grows_with_element_size_and_consistent_does_not():
    b, t = paper_bridge(), paper_train()
    speeds = (200.0, 300.0, 460.0)
    cons = element_size_study(b, t, speeds, (1.0, 8.0), load_model="consistent")
    nod = element_size_study(b, t, speeds, (1.0, 8.0), load_model="nodal")
    e = {
        (lm, h): df[df.element_size_m == h].error_pct.abs().max()
        for lm, df in (("c", cons), ("n", nod))
        for h in (1.0, 8.0)
    }
    # consistent load vectors are exact for point loads: < 0.5 % even with 4 elements
    # (measured 0.34 %)
    assert e[("c", 8.0)] < 0.5 and e[("c", 1.0)] < 1e-3
    # nodal splitting: the error grows with the element (measured 1 m ~0.09 %, 8 m ~13 %)
    assert e[("n", 1.0)] < 0.5 < 2.0 < e[("n", 8.0)]


def test_nodal_refuses_convective_terms():
    from bridgecheck.errors import SolverError
    from bridgecheck.solvers import solve

    st = SolverSettings(
        discretisation="fe", fe_load_model="nodal", convective_terms=True, n_modes=10
    )
    with pytest.raises(SolverError, match="convective"):
        solve(
            paper_bridge(),
            paper_train().__class__.from_axles("one", [0.0], 1e5),
            50.0,
            "moving_mass",
            st,
        )


def test_bad_load_model():
    with pytest.raises(InputError):
        fe_basis(paper_bridge(), 1.0, load_model="lumped")
