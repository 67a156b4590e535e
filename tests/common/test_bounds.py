"""Every min/max in the model descriptions is inclusive, as FMI 2.0 defines it.

* Each declared finite min and max of a parameter or an input of the three built FMUs, set
  exactly (one at a time, every other variable at its start value) through fmpy, gives fmi2OK
  at fmi2Set*, at fmi2ExitInitializationMode and at the first fmi2DoStep.  The one exception is
  a value that another parameter's default makes inconsistent (``JOINT``): there the refusal
  names the constraint, and the bound works once that other parameter allows it.
* An excluded bound of a table (``m > 0``, ``|theta| < pi/2``, ``T_s > 0``) is not declared at
  all: the description of the variable states the valid range, and the FMU still refuses the
  bound itself with a message naming the variable and the range.
"""
import math

import pytest

from controller_fmu.variables import VARIABLES as CONTROLLER
from crane_plant_fmu.variables import VARIABLES as PLANT
from orchestration.cosim.fmu import ERROR, OK, FmuInstance
from planner_fmu.variables import VARIABLES as PLANNER

ROLES = ("plant", "controller", "planner")
TABLES = {"plant": PLANT, "controller": CONTROLLER, "planner": PLANNER}
H = 0.01

#: (role, variable, "min"/"max") -> (what makes the value valid, words of the refusal otherwise).
#: k_theta = 0 is inside its range, but eq. 43 asks k_theta >= 1.5*|l_dot|max of the default plan
#: while swing control is on (and enforced).
JOINT = {
    ("planner", "k_theta_x", "min"): ({"swing_control": False}, ["k_theta_x = 0", "eq. 43"]),
    ("planner", "k_theta_y", "min"): ({"swing_control": False}, ["k_theta_y = 0", "eq. 43"]),
}


def _declared(role, path):
    """[(variable, "min"/"max", value)] of every finite bound of a parameter or an input."""
    probe = FmuInstance(path, f"bounds-{role}")
    try:
        out = []
        for v in probe.md.modelVariables:
            if v.causality not in ("parameter", "input") or v.type not in ("Real", "Integer"):
                continue
            for which in ("min", "max"):
                text = getattr(v, which)
                if text is None:
                    continue
                value = float(text) if v.type == "Real" else int(text)
                if math.isfinite(value):
                    out.append((v.name, which, value))
        return out
    finally:
        probe.close()


def _cases(build):
    return [(role, name, which, value) for role in ROLES for name, which, value in _declared(role, build(role))]


@pytest.fixture(scope="module")
def bound_instances(build):
    made = {}

    def get(role):
        if role not in made:
            made[role] = FmuInstance(build(role), f"bounds-{role}")
        return made[role]

    yield get
    for inst in made.values():
        inst.close()


def _run(inst, **values):
    """Reset, set ``values`` in initialization mode, initialize, one doStep: the four statuses."""
    inst.messages.clear()
    statuses = [inst.status_of("reset")]
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    for name, value in values.items():
        var = inst.variables[name]
        setter = {"Real": "setReal", "Integer": "setInteger", "Boolean": "setBoolean"}[var.type]
        statuses.append(inst.status_of(setter, [var.valueReference], [value]))
    statuses.append(inst.status_of("exitInitializationMode"))
    statuses.append(inst.status_of("doStep", 0.0, H))
    return statuses


def test_every_declared_bound_initializes_and_steps(build, bound_instances):
    cases = _cases(build)
    assert len(cases) >= 30, cases
    failures = []
    for role, name, which, value in cases:
        inst = bound_instances(role)
        statuses = _run(inst, **{name: value})
        joint = JOINT.get((role, name, which))
        if joint is None:
            if statuses != [OK] * len(statuses):
                failures.append(f"{role}.{name} = {value!r} ({which}): statuses {statuses}, {inst.errors()}")
            continue
        # refused at initialization only, for the joint constraint, naming it
        allow, words = joint
        assert statuses[:2] == [OK, OK] and statuses[2] == ERROR, (role, name, statuses)
        message = " ".join(inst.errors())
        assert all(w in message for w in words), (role, name, message)
        statuses = _run(inst, **{name: value}, **allow)
        if statuses != [OK] * len(statuses):
            failures.append(f"{role}.{name} = {value!r} with {allow}: statuses {statuses}, {inst.errors()}")
    assert not failures, "\n".join(failures)
    # every joint exception is still a declared bound (the table above is not stale)
    assert set(JOINT) <= {(r, n, w) for r, n, w, _ in cases}


@pytest.mark.parametrize("role", ROLES)
def test_only_inclusive_bounds_are_declared(build, role):
    """Declared bounds are exactly the inclusive bounds of the table; excluded ones are described."""
    from fmpy import read_model_description

    md = {v.name: v for v in read_model_description(str(build(role))).modelVariables}
    for spec in TABLES[role]:
        var = md[spec.name]
        for which, bound, excluded in (("min", spec.min, spec.min_open), ("max", spec.max, spec.max_open)):
            declared = getattr(var, which)
            if bound is None or excluded:
                assert declared is None, (role, spec.name, which, declared)
            else:
                parse = float if spec.type == "Real" else int
                assert parse(declared) == bound, (role, spec.name, which, declared, bound)
        if spec.min_open or spec.max_open:
            assert var.description == f"{spec.description}; valid range {spec.range_text()}", spec.name
        else:
            assert var.description == spec.description, spec.name


#: an excluded bound of each kind, per FMU: the FMU refuses it, naming the variable and the range
EXCLUDED = [
    ("plant", "m", 0.0, "m = 0 is outside its valid range (0, inf) kg"),
    ("plant", "theta_x0", math.pi / 2, "theta_x0 = pi/2 is outside its valid range (-pi/2, pi/2) rad"),
    ("plant", "l0", 0.0, "l0 = 0 is outside its valid range (0, inf) m"),
    ("controller", "T_s", 0.0, "T_s = 0 is outside its valid range (0, inf) s"),
    ("controller", "K_el", 0.0, "K_el = 0 is outside its valid range (0, inf) N.m/V"),
    ("planner", "v_max", 0.0, "v_max = 0 is outside its valid range (0, inf) m/s"),
]


@pytest.mark.parametrize("role,name,value,message", EXCLUDED)
def test_an_excluded_bound_is_refused_at_set_by_name(bound_instances, role, name, value, message):
    inst = bound_instances(role)
    statuses = _run(inst, **{name: value})
    assert statuses[1] == ERROR and statuses[2:] == [OK, OK], statuses
    assert inst.errors() == [message]
