"""Every min/max in the model descriptions is inclusive, as FMI 2.0 defines it.

* Each declared finite min and max of a parameter or an input of every FMU of the catalogue, set
  exactly (one at a time, every other variable at its start value) through fmpy, gives fmi2OK
  at fmi2Set*, at fmi2ExitInitializationMode and at the first fmi2DoStep.  The one exception is
  a value that another parameter's default makes inconsistent (``JOINT``): there the refusal
  names the constraint, and the bound works once that other parameter allows it.
* An excluded bound of a table (``m > 0``, ``|theta| < pi/2``, ``T_s > 0``) is not declared at
  all: the description of the variable states the valid range, and the FMU still refuses each
  such bound of a parameter with a message naming the variable and the range.

What a case needs to know of an FMU (its variables and their ranges) comes from its variable table.
"""
import math

import pytest

from orchestration.cosim.fmu import ERROR, OK, FmuInstance
from tests.helpers.catalogue import KEYS, rows, table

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
    return [(role, name, which, value) for role in KEYS for name, which, value in _declared(role, build(role))]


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


@pytest.mark.parametrize("role", KEYS)
def test_only_inclusive_bounds_are_declared(build, role):
    """Declared bounds are exactly the inclusive bounds of the table; excluded ones are described."""
    from fmpy import read_model_description

    md = {v.name: v for v in read_model_description(str(build(role))).modelVariables}
    for spec in table(role):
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


def _excluded(role):
    """(parameter, value, the table's refusal) of every excluded bound of ``role``'s parameters."""
    return [(spec.name, bound, spec.check(bound)) for spec in rows(role, "parameter")
            for bound, excluded in ((spec.min, spec.min_open), (spec.max, spec.max_open)) if excluded]


def test_the_catalogue_has_excluded_bounds_to_refuse():
    assert sum(len(_excluded(role)) for role in KEYS) >= 6


@pytest.mark.parametrize("role", KEYS)
def test_every_excluded_bound_of_a_parameter_is_refused_at_set_by_name(bound_instances, role):
    inst = bound_instances(role)
    for name, value, message in _excluded(role):
        spec = {v.name: v for v in table(role)}[name]
        assert message.startswith(f"{name} = ") and f"outside its valid range {spec.range_text()}" in message
        statuses = _run(inst, **{name: value})
        assert statuses[1] == ERROR and statuses[2:] == [OK, OK], (name, statuses)
        assert inst.errors() == [message]
