"""Discrete model, feedforward identities and start-up stability checks of the controller core."""

import numpy as np
import pytest
from scipy.linalg import expm

from controller_fmu.design import (
    AXES,
    AxisDesign,
    ControllerError,
    ControllerParameters,
    axis_designs,
    stability_problems,
)
from controller_fmu.model import ControllerModel
from controller_fmu.variables import VARIABLES
from cranefmi.errors import ModelError

from . import paper


@pytest.fixture(scope="module")
def designs():
    return axis_designs(ControllerParameters.paper())


def test_defaults_are_the_papers_values():
    """The table's start values are Table 1 / Table 3 of the paper (typed again in paper.py)."""
    p = ControllerParameters.paper()
    assert p.T_s == paper.T_S and p.m == paper.M_LOAD and p.g == paper.G and p.u_max == paper.U_MAX
    assert p.feedforward is True
    for a in AXES:
        for key, value in paper.TABLE_1[a].items():
            assert p.axis(key, a) == value, (a, key)
        assert (p.axis("k1", a), p.axis("k2", a)) == paper.TABLE_3[a]["K"]
        assert (p.axis("l1", a), p.axis("l2", a)) == paper.TABLE_3[a]["L"]
    for a in ("x", "y"):
        assert (p.axis("l1_theta", a), p.axis("l2_theta", a)) == paper.L_O
    # every parameter of the table is a field of the parameter set and vice versa
    names = {v.name for v in VARIABLES if v.causality == "parameter"}
    assert names == set(vars(p))


def test_zoh_of_the_x_axis_matches_the_papers_numbers(designs):
    d = designs["x"]
    assert d.a1 == pytest.approx(0.8795, abs=5e-5)
    assert d.b1 == pytest.approx(1.752e-3, abs=5e-7)
    assert d.bd1 == pytest.approx(1.251, abs=5e-4)


@pytest.mark.parametrize("axis", AXES)
def test_zoh_equals_the_matrix_exponential(designs, axis):
    """Velocity row of the exact ZOH of J_e v' = -B_e v + K_e u - f_d, via expm of the augmented matrix."""
    p = paper.TABLE_1[axis]
    J, Bv, K = p["J_e"], p["B_e"], p["K_e"]
    M = np.zeros((3, 3))
    M[0, 0], M[0, 1], M[0, 2] = -Bv / J, K / J, -1.0 / J
    E = expm(M * paper.T_S)
    d = designs[axis]
    assert d.a1 == pytest.approx(E[0, 0], rel=1e-12)
    assert d.b1 == pytest.approx(E[0, 1], rel=1e-12)
    assert -d.bd1 == pytest.approx(E[0, 2], rel=1e-12)


def test_zero_damping_is_the_limit_of_the_zoh():
    """B_e = 0 is allowed (range [0, inf)): (1 - a1)/B_e -> T_s/J_e, no division by zero."""
    zero = AxisDesign.from_physical(75e-4, 0.0, 14e-4, 0.01, 1, 1, 0, 0)
    tiny = AxisDesign.from_physical(75e-4, 1e-9, 14e-4, 0.01, 1, 1, 0, 0)
    assert zero.a1 == 1.0
    assert zero.bd1 == 0.01 / 75e-4
    assert zero.b1 == pytest.approx(tiny.b1, rel=1e-8)
    assert zero.bd1 == pytest.approx(tiny.bd1, rel=1e-8)


@pytest.mark.parametrize("axis", AXES)
def test_feedforward_identities(designs, axis):
    """A_m - B Phi_ff = A, B_m = B Gamma_ff, B Lambda_ff = -W_d (paper section 4.2), to 1e-12.

    Phi_ff = [0, ff_velocity], Gamma_ff = ff_acceleration, Lambda_ff = ff_disturbance are the
    core's gains; A_m, B_m (reference model (24)-(25)) and W_d are the paper's.
    """
    d = designs[axis]
    A, B = np.array(d.A), np.array(d.B)
    A_s, B_s, W_s, C_s, K_s, L_s = paper.matrices(axis)
    A_m = np.array([[1.0, paper.T_S], [0.0, 1.0]])       # d_ref(k+1) = d_ref + T_s v_ref, v_ref(k+1) = v_ref + T_s uc
    B_m = np.array([[0.0], [paper.T_S]])
    Phi, Gamma, Lam = np.array([[0.0, d.ff_velocity]]), d.ff_acceleration, d.ff_disturbance
    np.testing.assert_allclose(A_m - B @ Phi, A, rtol=0, atol=1e-12)
    np.testing.assert_allclose(B * Gamma, B_m, rtol=0, atol=1e-12)
    np.testing.assert_allclose(B * Lam, -W_s, rtol=0, atol=1e-12)
    # and the core's matrices are the paper's (W_d = [0, -bd1]^T enters the observer as -bd1)
    for mine, theirs in ((A, A_s), (B, B_s), (np.array([[0.0], [-d.bd1]]), W_s), (np.array(d.C), C_s),
                         (np.array(d.K), K_s), (np.array(d.L), L_s)):
        np.testing.assert_allclose(mine, theirs, rtol=1e-13, atol=0)


@pytest.mark.parametrize("axis", AXES)
def test_spectral_radii_of_the_papers_gains(axis):
    A, B, W, C, K, L = paper.matrices(axis)
    radii = [max(abs(np.linalg.eigvals(M))) for M in (A - B @ K, A - L @ C, A - B @ K - L @ C)]
    np.testing.assert_allclose(radii, paper.SPECTRAL_RADII[axis], atol=0.006)
    assert stability_problems(ControllerParameters.paper()) == []


def _worst_eigenvalue(M):
    eig = np.linalg.eigvals(M)
    return eig[np.argmax(abs(eig))]


@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("label, overrides", [
    ("A-B*K", lambda a: {f"k1_{a}": -200.0}),          # positive feedback on the position error
    ("A-L*C", lambda a: {f"l1_{a}": 2.5}),              # observer overshoots: 1 - l1 < -1
    # A-B*K and A-L*C both stable, yet the controller's own dynamics (A-B*K-L*C) are not
    ("A-B*K-L*C", lambda a: {f"k1_{a}": 29000.0, f"k2_{a}": 390.0, f"l1_{a}": 1.0, f"l2_{a}": 54.0}),
])
def test_unstable_gains_are_refused_naming_axis_matrix_and_eigenvalue(axis, label, overrides):
    params = ControllerParameters.paper(**overrides(axis))
    A, B, W, C, K, L = paper.matrices(axis)
    K = np.array([[params.axis("k1", axis), params.axis("k2", axis)]])
    L = np.array([[params.axis("l1", axis)], [params.axis("l2", axis)]])
    M = {"A-B*K": A - B @ K, "A-L*C": A - L @ C, "A-B*K-L*C": A - B @ K - L @ C}
    worst = _worst_eigenvalue(M[label])
    assert abs(worst) >= 1.0, "the override must break the matrix it is meant to break"
    with pytest.raises(ControllerError) as info:
        ControllerModel(params)
    message = str(info.value)
    entry = f"axis {axis}: {label} has spectral radius {abs(worst):.6g}"
    assert entry in message
    assert f"{complex(worst).real:.6g}" in message
    # only matrices that really are unstable are named
    for other, matrix in M.items():
        if abs(_worst_eigenvalue(matrix)) < 1.0:
            assert f"axis {axis}: {other} has" not in message


@pytest.mark.parametrize("axis", ["x", "y"])
def test_unstable_swing_observer_is_refused(axis):
    params = ControllerParameters.paper(**{f"l2_theta_{axis}": 500.0})
    F = np.array([[1 - 1.0, paper.T_S], [-500.0, 1.0]])
    worst = _worst_eigenvalue(F)
    assert abs(worst) >= 1.0
    with pytest.raises(ControllerError) as info:
        ControllerModel(params)
    assert f"swing observer theta_{axis}: A_O-L_O*C_O has spectral radius {abs(worst):.6g}" in str(info.value)
    other = "y" if axis == "x" else "x"
    assert f"theta_{other}" not in str(info.value)


def test_an_unstable_design_is_a_model_error():
    """The slave needs no translation: a ControllerError is the ModelError it logs."""
    assert issubclass(ControllerError, ModelError)
    with pytest.raises(ModelError, match="unstable design refused"):
        ControllerModel(ControllerParameters.paper(l1_x=2.5))


def test_marginal_stability_is_refused():
    """An eigenvalue on the unit circle (radius exactly 1) is refused too: the check is >= 1."""
    # l1_theta = 0, l2_theta = 0: A_O itself, a double eigenvalue at 1
    params = ControllerParameters.paper(l1_theta_x=0.0, l2_theta_x=0.0)
    with pytest.raises(ControllerError, match=r"theta_x: A_O-L_O\*C_O has spectral radius 1 >= 1"):
        ControllerModel(params)
