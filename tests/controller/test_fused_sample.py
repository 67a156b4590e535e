"""The fused kernel of ``ControllerModel`` is bit for bit the composition of the parts.

``ControllerModel.step`` runs the samples of a step as one function, ``_written_out`` (see the
docstring of ``controller_fmu.model``).  Here the parts it writes out -- ``LoadDisturbance`` (12)-(15),
``AxisController`` (22)-(23), (27) and ``SwingObserver`` (29)-(30), each tested against the
paper on its own -- are composed the plain way, and both must give the same bits in every
output after every sample: at random states and inputs, saturated and not, with reference
velocities of either sign and exactly 0, with and without feedforward, over multi-sample steps.
"""
import struct

import numpy as np
import pytest

from controller_fmu.design import AXES, SWING_AXES, ControllerParameters, stable_axis_designs
from controller_fmu.disturbance import LoadDisturbance
from controller_fmu.law import AxisController, SwingObserver
from controller_fmu.model import ControllerModel
from controller_fmu.variables import INPUTS


class Composition:
    """The controller as the composition of its parts, one call per part and sample."""

    def __init__(self, p: ControllerParameters):
        designs = stable_axis_designs(p)
        T_s = float(p.T_s)
        self.axes = tuple(AxisController(designs[a], p.u_max, p.feedforward) for a in AXES)
        self.swing = tuple(SwingObserver(T_s, p.axis("l1_theta", a), p.axis("l2_theta", a)) for a in SWING_AXES)
        self.disturbance = LoadDisturbance.from_parameters(p)
        self.f_hat = (0.0, 0.0, 0.0)
        self.started = False

    def start(self, inputs):
        for i, axis in enumerate(self.axes):
            axis.start(inputs[i])
        self.swing[0].start(inputs[3])
        self.swing[1].start(inputs[4])

    def sample(self, inputs):
        x_meas, y_meas, l_meas, tx, ty, x_ref, vx_ref, y_ref, vy_ref, l_ref, vl_ref, ax_c, ay_c, al_c = inputs
        ax, ay, al = self.axes
        sx, sy = self.swing
        if not self.started:
            self.start(inputs)
            self.started = True
        fx, fy, fl = self.f_hat = self.disturbance.compute(tx, ty, sx.omega_hat, sy.omega_hat, l_meas,
                                                           ax_c, ay_c, al_c, vx_ref, vy_ref, vl_ref)
        ax.update(x_meas, x_ref, vx_ref, ax_c, fx)
        ay.update(y_meas, y_ref, vy_ref, ay_c, fy)
        al.update(l_meas, l_ref, vl_ref, al_c, fl)
        sx.update(tx)
        sy.update(ty)

    def outputs(self):
        ax, ay, al = self.axes
        sx, sy = self.swing
        return (ax.u, ay.u, al.u, sx.theta_hat, sx.omega_hat, sy.theta_hat, sy.omega_hat,
                ax.d_hat, ax.v_hat, ay.d_hat, ay.v_hat, al.d_hat, al.v_hat,
                ax.u_ff, ay.u_ff, al.u_ff, *self.f_hat)


def bits(values):
    """The exact bits of a tuple of floats (0.0 and -0.0 differ)."""
    return struct.pack(f"{len(values)}d", *values)


def random_inputs(rng, k):
    """Inputs around a moving, swinging crane; now and then saturating, at rest or reversed."""
    v = dict(
        x_meas=0.5 + 0.01 * rng.normal(), y_meas=0.4 + 0.01 * rng.normal(), l_meas=0.4 + 0.05 * rng.normal(),
        theta_x_meas=0.1 * rng.normal(), theta_y_meas=0.1 * rng.normal(),
        x_ref=0.5 + 0.01 * rng.normal(), v_x_ref=0.2 * rng.normal(),
        y_ref=0.4 + 0.01 * rng.normal(), v_y_ref=0.2 * rng.normal(),
        l_ref=0.4 + 0.01 * rng.normal(), v_l_ref=0.05 * rng.normal(),
        a_x_cmd=0.5 * rng.normal(), a_y_cmd=0.5 * rng.normal(), a_l_cmd=0.3 * rng.normal(),
    )
    if k % 5 == 0:       # the rig at rest: f_cf = 0 by the sign of v_ref = 0
        v.update(v_x_ref=0.0, v_y_ref=0.0, v_l_ref=0.0)
    if k % 7 == 3:       # a reference far away: the clip at +-u_max
        v["x_ref"] += 50.0 * rng.choice([-1.0, 1.0])
        v["l_ref"] += 5.0 * rng.choice([-1.0, 1.0])
    return [v[name] for name in INPUTS]


def run_both(p, rng, samples):
    fused, parts = ControllerModel(p), Composition(p)
    first = random_inputs(rng, 1)
    fused.prime(first)
    parts.start(first)
    assert bits(fused.outputs()) == bits(parts.outputs())
    for k in range(samples):
        inputs = random_inputs(rng, k)
        if k % 11 == 4:                      # a step of three samples with the inputs held
            fused.step(0.03, inputs)
            for _ in range(3):
                parts.sample(inputs)
        elif k % 2:
            fused.step(0.01, inputs)
            parts.sample(inputs)
        else:
            fused.sample(*inputs)
            parts.sample(inputs)
        assert bits(fused.outputs()) == bits(parts.outputs()), k
        assert fused.f_hat == parts.f_hat
    return parts


@pytest.mark.parametrize("feedforward", [True, False])
@pytest.mark.parametrize("seed", [1, 2])
def test_every_sample_has_the_bits_of_the_composition(feedforward, seed):
    run_both(ControllerParameters.paper(feedforward=feedforward), np.random.default_rng(seed), 400)


def test_a_mismatched_design_too():
    """Other drive parameters, gains and limits than the paper's: the same bits."""
    paper = ControllerParameters.paper()
    p = ControllerParameters.paper(J_ex=1.2 * paper.J_ex, B_ey=0.8 * paper.B_ey, K_el=1.1 * paper.K_el,
                                   k1_y=0.9 * paper.k1_y, l2_l=1.1 * paper.l2_l, l1_theta_x=0.8,
                                   alpha1_x=1.5 * paper.alpha1_x, alpha2_y=0.5 * paper.alpha2_y, m=1.1, u_max=12.0)
    run_both(p, np.random.default_rng(5), 300)


def test_saturation_and_rest_were_exercised():
    """The inputs above do reach the clip and v_ref = 0, so the comparison covers both."""
    rng = np.random.default_rng(1)
    p = ControllerParameters.paper()
    parts = Composition(p)
    clipped = at_rest = 0
    for k in range(400):
        inputs = random_inputs(rng, k)
        parts.sample(inputs)
        clipped += any(abs(axis.u) == p.u_max for axis in parts.axes)
        at_rest += inputs[INPUTS.index("v_x_ref")] == 0.0
    assert clipped > 20 and at_rest > 20
