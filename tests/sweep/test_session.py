"""Runs on kept instances (``Master.run(session=...)``, what a sweep worker does): the same
results as on new instances, bit for bit."""
from dataclasses import replace

import numpy as np
import pytest

from orchestration.cosim.errors import SimulationError
from orchestration.cosim.fmu import FmuInstance
from orchestration.cosim.master import Master, Session
from orchestration.crane.scenarios import paper_case


def config(fmus, **plant):
    cfg = paper_case("fast", "III", fmus=fmus)
    return replace(cfg, parameters={"planner": {"repetitions": 1}, "plant": dict(plant)}, stop_time=4.0,
                   stop_when=None)


def same(a, b):
    assert a.columns == b.columns and a.steps == b.steps and a.complete == b.complete
    assert a.data.tobytes() == b.data.tobytes() and a.time.tobytes() == b.time.tobytes()


def test_a_reset_instance_runs_as_a_new_one(fmus):
    light, heavy = config(fmus, m=0.4), config(fmus, m=1.6, encoder_noise=1.5, noise_seed=7)
    # a heavy load and a dropout of the sensors: the swing diverges and the plant refuses a step
    failing = config(fmus, m=2.0, sensor_fault=2, sensor_fault_start=0.5, sensor_fault_end=3.9)
    new = {name: Master(cfg).run() for name, cfg in (("light", light), ("heavy", heavy))}
    with pytest.raises(SimulationError) as fresh_failure:
        Master(failing).run()
    with Session() as session:
        for name, cfg in (("heavy", heavy), ("light", light), ("heavy", heavy)):
            same(Master(cfg).run(session=session), new[name])
        with pytest.raises(SimulationError) as kept_failure:
            Master(failing).run(session=session)
        assert str(kept_failure.value) == str(fresh_failure.value)
        same(kept_failure.value.results, fresh_failure.value.results)
        same(Master(light).run(session=session), new["light"])        # after the failure too
        assert session.opened == 3 and session.reused == 3 * 4


def test_an_fmu_that_refuses_the_reset_gets_a_new_instance(fmus, monkeypatch):
    cfg = config(fmus, m=0.9)
    reference = Master(cfg).run()
    with Session() as session:
        Master(cfg).run(session=session)

        def refuse(self, t=0.0):
            raise SimulationError(self.name, t, "fmi2Reset", 3, "cannot reset")

        monkeypatch.setattr(FmuInstance, "reset", refuse)
        same(Master(cfg).run(session=session), reference)
        assert session.opened == 6 and session.reused == 0


def test_the_log_of_a_reset_instance_starts_empty(instances):
    inst = instances("plant")
    inst.initialize(0.0)
    inst.messages.append((3, "an old error"))
    inst.reset()
    assert inst.last_message() == "no message logged"
    inst.initialize(0.0, m=1.1)
    assert inst.get("m") == 1.1
    inst.reset()
    assert inst.get("m") == pytest.approx(float(inst.variables["m"].start))


def test_metrics_read_the_rows_of_the_run(fmus):
    results = Master(config(fmus, m=0.7)).run()
    assert results.data.flags.c_contiguous and results.data.base is None     # the rows as recorded, not a copy of them
    assert np.isfinite(results.data).all()
