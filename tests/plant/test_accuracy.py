"""The FMU against an independent integration of the same equations (scipy DOP853)."""
import numpy as np
import pytest

from crane_plant_fmu.variables import VARIABLES
from cranefmi.variables import defaults
from orchestration.cosim.fmu import FmuInstance
from tests.plant.profiles import H, accuracy_profile
from tests.plant.reference import simulate

STATE = ("x", "y", "l", "theta_x", "theta_y", "v_x", "v_y", "v_l", "omega_x", "omega_y")


def run_fmu_and_reference(path, duration=10.0, **params):
    """Run the accuracy profile through the FMU (friction off) and through the reference.

    ``params``: further parameters of both (``l_hook=0.3``).  Returns (fmu_states,
    reference_states), arrays (N + 1, 10) at every communication point.
    """
    inputs = accuracy_profile(duration)
    inst = FmuInstance(path, "accuracy")
    try:
        inst.initialize(friction=False, theta_x0=0.05, theta_y0=-0.03, **params)
        names = ("u_x", "u_y", "u_l", "f_wind_x", "f_wind_y")
        vrs_in = [inst.vr(n) for n in names]
        vrs_out = [inst.vr(n) for n in STATE]
        states = [inst.fmu.getReal(vrs_out)]
        for k, row in enumerate(inputs):
            inst.fmu.setReal(vrs_in, list(row))
            inst.fmu.doStep(k * H, H)
            states.append(inst.fmu.getReal(vrs_out))
    finally:
        inst.close()
    states = np.array(states)
    reference = simulate({**defaults(VARIABLES), **params}, states[0], inputs, H)
    return states, reference


@pytest.mark.parametrize("l_hook", [0.0, 0.3])
def test_fmu_matches_dop853_at_every_communication_point(build, l_hook):
    """With the load's centre of mass at the rope's end (the paper) and 0.3 m below it (a hook)."""
    fmu, ref = run_fmu_and_reference(build("plant"), l_hook=l_hook)
    err = np.abs(fmu - ref)
    assert err[:, :3].max() <= 1e-6, f"position error {err[:, :3].max():.3e} m"
    assert err[:, 3:5].max() <= 1e-5, f"angle error {err[:, 3:5].max():.3e} rad"
    # the profile must really excite every coordinate, or the bound proves little
    span = ref.max(axis=0) - ref.min(axis=0)
    assert span[0] > 0.1 and span[1] > 0.1 and span[2] > 0.01
    assert span[3] > 0.05 and span[4] > 0.05


@pytest.mark.parametrize("l_hook", [0.0, 0.05, 0.6])
@pytest.mark.parametrize("seed", range(5))
def test_core_accelerations_match_unsimplified_equations(seed, l_hook):
    """The closed-form (Schur + Sherman-Morrison) solve equals a dense 5x5 solve of (1)-(5), (7)-(9)."""
    from crane_plant_fmu.model import PlantModel, PlantParameters
    from tests.plant.reference import accelerations

    rng = np.random.default_rng(seed)
    params = PlantParameters.paper(friction=False, l_hook=l_hook)
    model = PlantModel(params)
    for _ in range(20):
        s = np.concatenate([rng.uniform(-1, 1, 2), rng.uniform(0.1, 1.0, 1), rng.uniform(-1.2, 1.2, 2),
                            rng.uniform(-2, 2, 5)])
        u = rng.uniform(-24, 24, 3)
        fw = rng.uniform(-2, 2, 2)
        model.s = tuple(s)
        model.set_inputs(*u, *fw)
        got = model.derivatives(model.s)[5:]
        want = accelerations(s, u, fw, {**defaults(VARIABLES), "l_hook": l_hook})
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-10)
