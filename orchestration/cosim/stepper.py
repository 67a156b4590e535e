"""The communication steps of a run: the loop between the input plan and the row buffer.

What each component reads before its step (:class:`~orchestration.cosim.plan.InputPlan`) and
where its outputs go after it (:class:`~orchestration.cosim.plan.RowBuffer`) are resolved before
the first step; each step is then a fixed sequence of ``fmi2SetReal`` / ``fmi2DoStep`` /
``fmi2Get*`` calls on preallocated arrays, with time ``t_k = t_0 + k h``.

Coupling: with Gauss-Seidel a component reads the outputs its sources produced in this step
(the row being filled) when they stepped before it, else the previous row; with Jacobi every
component reads the previous row.

The loop knows nothing of what observes it: :class:`Hooks` holds the few callables a master
passes (before and after each step, every simulated second, a full window of rows, a pending
signal), and a hook that is None costs nothing.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Optional

import numpy as np

from orchestration.cosim.config import Schedule
from orchestration.cosim.errors import ConfigError, Interrupted
from orchestration.cosim.fmu import FmuInstance
from orchestration.cosim.plan import SCHEDULE_CHUNK, InputPlan, RowBuffer
from orchestration.cosim.system import ComponentInfo, Connection

#: the FMI function a failing call of the step loop is named by in its error, by FMI 3.0-ness
CALL_NAMES = {False: {"doStep": "fmi2DoStep", "setReal": "fmi2SetReal", "getReal": "fmi2GetReal",
                      "getInteger": "fmi2GetInteger", "getBoolean": "fmi2GetBoolean"},
              True: {"doStep": "fmi3DoStep", "setReal": "fmi3SetFloat64", "getReal": "fmi3GetFloat64",
                     "getInteger": "fmi3GetInt32", "getBoolean": "fmi3GetBoolean"}}

#: one step of every component: ``step(k, t_k, p)`` with ``p`` the row holding the state before it
StepFunction = Callable[[int, float, int], None]


@dataclass
class Component:
    """A component of a running system: what its model description declares, and its instance."""

    info: ComponentInfo
    instance: FmuInstance

    @property
    def name(self) -> str:
        return self.info.name


@dataclass
class Hooks:
    """What the loop calls besides the FMUs; each None is skipped at no cost.

    Attributes
    ----------
    before, after : callable(k), optional
        Before step k, and after it once its outputs are recorded (a real-time pacer).
    stepped : callable(k, t), optional
        Every ``every`` steps, with the steps done and the time reached [s] (progress).
    every : int
    rows : callable(first_row, columns, data), optional
        Takes each full window of rows (then the buffer is a window, not the whole run).
    interrupted : callable() -> signal number or None, optional
        Asked after every step; a signal stops the loop there (:class:`Interrupted`).
    """

    before: Optional[Callable[[int], None]] = None
    after: Optional[Callable[[int], None]] = None
    stepped: Optional[Callable[[int, float], None]] = None
    every: int = 1
    rows: Optional[Callable[[int, list[str], np.ndarray], None]] = None
    interrupted: Optional[Callable[[], Optional[int]]] = None


# The set/step/get phases of a step are written out for each coupling (only their order
# differs) rather than split into a call per component and phase: at some 20 FMI calls a step,
# a Python call per phase would cost more than the lines.  Each call tuple is
# (index, instance, input sets, fmi2DoStep, component handle, output gets, has schedules).
def _gauss_seidel(calls: tuple, feed: Callable[[int, int, float], None], h: float, base: int,
                  row_bytes: int) -> StepFunction:
    """One step: each component in turn sets its inputs, steps and records its outputs."""

    def step(k: int, t: float, p: int) -> None:
        row, nxt = base + p * row_bytes, p + 1
        for i, inst, sets, do_step, comp, gets, scheduled in calls:
            for set_, c, dst, count, at in sets:
                status = set_(c, dst, count, row + at)
                if status > 1:
                    inst.check(status, CALL_NAMES[inst.fmi3]["setReal"], t)
            if scheduled:
                feed(i, k, t)
            status = do_step(comp, t, h, 1)
            if status > 1:
                inst.check(status, CALL_NAMES[inst.fmi3]["doStep"], t)
            for get, c, vrs, count, at, stride, name in gets:
                status = get(c, vrs, count, at + nxt * stride)
                if status > 1:
                    inst.check(status, name, t)

    return step


def _jacobi(calls: tuple, feed: Callable[[int, int, float], None], h: float, base: int,
            row_bytes: int) -> StepFunction:
    """One step: every component sets its inputs from the previous row, then all step, then all record."""

    def step(k: int, t: float, p: int) -> None:
        row, nxt = base + p * row_bytes, p + 1
        for i, inst, sets, _do, _comp, _gets, scheduled in calls:
            for set_, c, dst, count, at in sets:
                status = set_(c, dst, count, row + at)
                if status > 1:
                    inst.check(status, CALL_NAMES[inst.fmi3]["setReal"], t)
            if scheduled:
                feed(i, k, t)
        for _i, inst, _sets, do_step, comp, _gets, _s in calls:
            status = do_step(comp, t, h, 1)
            if status > 1:
                inst.check(status, CALL_NAMES[inst.fmi3]["doStep"], t)
        for _i, inst, _sets, _do, _comp, gets, _s in calls:
            for get, c, vrs, count, at, stride, name in gets:
                status = get(c, vrs, count, at + nxt * stride)
                if status > 1:
                    inst.check(status, name, t)

    return step


class Stepper:
    """The loop of a run: instances, their input plan and their row buffer."""

    def __init__(self, instances: list[Component], connections: list[Connection], coupling: str,
                 schedules: list[Schedule], start_time: float, step_size: float,
                 stop_when: Optional[tuple[str, str]] = None):
        self.instances = instances
        self.jacobi = coupling == "jacobi"
        self.buffer = RowBuffer(instances, connections)
        self.inputs = InputPlan(instances, connections, self.buffer, schedules, start_time, step_size)
        self.stop = None
        if stop_when is not None:
            comp, name = stop_when
            index = {inst.name: i for i, inst in enumerate(instances)}
            if comp not in index:
                raise ConfigError(f"stop condition names unknown component {comp!r}")
            column = self.buffer.boolean_index(index[comp], name)
            if column is None:
                raise ConfigError(f"stop condition: {comp} has no Boolean output {name!r}")
            self.stop = column
        self.steps_done = 0
        self.last_row = 0
        self._handed = 0                # rows already handed over

    def reader(self, column: str) -> Optional[Callable[[], float]]:
        """A function reading ``column`` in the latest recorded row (None: no such column).

        The latest row is ``steps_done - buffer.base``: the step counter and the row counter move
        together, and a window's hand-over moves ``base``."""
        buf = self.buffer
        if column in buf.columns:
            j, rows = buf.columns.index(column), "real"
        elif column in buf.disc_columns:
            j, rows = buf.disc_columns.index(column), "discrete"
        else:
            return None

        def read() -> float:
            return float(getattr(buf, rows)[self.steps_done - buf.base, j])

        return read

    # -- resolving the calls ----------------------------------------------------------------
    def _calls(self) -> tuple[tuple, list[Any], list[Any]]:
        """Every call of a step, resolved once, in the order it is made; and the fmi2SetReal
        functions and component handles (for the schedules).

        Per component: its fmi2SetReal of each input group as (function, component, value
        references, count, address in the row it reads: the previous row, or with Gauss-Seidel
        the row being filled when the source stepped earlier), its fmi2DoStep, and its fmi2Get*
        as (function, component, value references, count, address in row 0, bytes per row,
        name), the zero-width ones left out."""
        rec, plan, insts = self.buffer, self.inputs, self.instances
        # the FMI 2.0 FMUs' own functions; an FMI 3.0 FMU's wrapped to the same shape
        functions = [inst.instance.loop_functions() for inst in insts]
        set_real = [f[0] for f in functions]
        comps = [inst.instance.component for inst in insts]
        real_base, real_row = rec.real.ctypes.data, 8 * rec.real.shape[1]
        disc_base, disc_row = rec.discrete.ctypes.data, 4 * rec.discrete.shape[1]
        calls = []
        for i, ((_set, get_real, get_integer, get_boolean, do_step), comp) in enumerate(zip(functions, comps)):
            sets = tuple((set_real[i], comp, dst, count, off + (real_row if (not self.jacobi) and s < i else 0))
                         for dst, count, s, off in plan.groups[i])
            at = disc_base + 4 * rec.disc_offsets[i]
            names = CALL_NAMES[insts[i].instance.fmi3]
            gets = tuple(call for call in (
                (get_real, comp, rec.out_vr[i], rec.widths[i],
                 real_base + 8 * rec.offsets[i], real_row, names["getReal"]),
                (get_integer, comp, rec.int_vr[i], rec.n_int[i], at, disc_row,
                 names["getInteger"]),
                (get_boolean, comp, rec.bool_vr[i], rec.n_bool[i], at + 4 * rec.n_int[i],
                 disc_row, names["getBoolean"]),
            ) if call[3])
            calls.append((i, insts[i].instance, sets, do_step, comp, gets,
                          plan.scheduled[i] is not None))
        return tuple(calls), set_real, comps

    def _feeder(self, set_real: list[Any], comps: list[Any]) -> Callable[[int, int, float], None]:
        """``feed(i, k, t)``: sets component ``i``'s scheduled inputs for step ``k``, from a table
        of the next SCHEDULE_CHUNK steps, refilled chunk by chunk."""
        plan, insts = self.inputs, self.instances
        # per component: [value references, count, table, its first step, its address]
        sched: list[Optional[list[Any]]] = [None if e is None else [e[0], len(e[1]), None, -SCHEDULE_CHUNK, 0]
                                            for e in plan.scheduled]

        def feed(i: int, k: int, t: float) -> None:
            entry = sched[i]
            assert entry is not None                 # called for the components with schedules only
            if k - entry[3] >= SCHEDULE_CHUNK:
                entry[2] = plan.schedule_table(i, k, SCHEDULE_CHUNK)
                entry[3], entry[4] = k, entry[2].ctypes.data
            status = set_real[i](comps[i], entry[0], entry[1], entry[4] + (k - entry[3]) * 8 * entry[1])
            if status > 1:
                insts[i].instance.check(status, "fmi2SetReal", t)

        return feed

    def _step_function(self, h: float) -> tuple[tuple, StepFunction]:
        calls, set_real, comps = self._calls()
        make = _jacobi if self.jacobi else _gauss_seidel
        rec = self.buffer
        return calls, make(calls, self._feeder(set_real, comps), h, rec.real.ctypes.data, 8 * rec.real.shape[1])

    @staticmethod
    def _record_initial(calls: tuple, t0: float) -> None:
        """Row 0: the outputs after initialization."""
        for _i, inst, _sets, _step, _comp, gets, _s in calls:
            for get, comp, vrs, count, at, _stride, name in gets:
                status = get(comp, vrs, count, at)
                if status > 1:
                    inst.check(status, name, t0)

    # -- the loop -----------------------------------------------------------------------------
    def loop(self, t0: float, h: float, n_max: int, hooks: Optional[Hooks] = None) -> int:
        """Step until ``n_max`` or the stop condition; returns the number of steps taken.

        Without ``hooks.rows`` the buffer holds the whole run.  With it, the buffer is a window of
        ``len - 1`` steps: each time it is full its rows go to ``hooks.rows(first_row, columns,
        data)`` and its last row becomes row 0 of the next window, so memory stays constant; the
        rows after the last full window are handed over at the end, whatever ends the loop.
        """
        hooks = hooks if hooks is not None else Hooks()
        calls, step = self._step_function(h)
        self._record_initial(calls, t0)
        before, after, stepped, every = hooks.before, hooks.after, hooks.stepped, max(1, hooks.every)
        interrupted, stop, discrete = hooks.interrupted, self.stop, self.buffer.discrete
        window = self.buffer.real.shape[0] - 1 if hooks.rows is not None else None
        self.buffer.base = self._handed = 0
        k = p = 0                   # step number, and the row holding its state
        try:
            while k < n_max:
                if before is not None:      # real-time runs: wait for step k's slot on the wall clock
                    before(k)
                step(k, t0 + k * h, p)
                k += 1
                p += 1
                self.steps_done = k
                if after is not None:       # step k - 1's outputs are ready
                    after(k - 1)
                if stepped is not None and k % every == 0:
                    stepped(k, t0 + k * h)
                if stop is not None and discrete[p, stop]:
                    break
                if interrupted is not None:
                    signum = interrupted()
                    if signum is not None:
                        raise Interrupted(signum)
                if p == window:
                    self._hand_over(p, hooks.rows)
                    p = 0
        finally:
            self.steps_done, self.last_row = k, p
            if hooks.rows is not None:
                self._hand_over(p, hooks.rows, last=True)
        return k

    def _hand_over(self, p: int, rows: Any, last: bool = False) -> None:
        """Rows up to ``p`` of the window (all but its row 0 after the first window, which was the
        last row of the window before); unless ``last``, row ``p`` then becomes row 0."""
        buf = self.buffer
        first = 0 if self._handed == 0 else 1
        if last and p < first:
            return
        rows(buf.base + first, *buf.data(p + 1, first))
        self._handed += p + 1 - first
        if not last:
            buf.roll(p)


__all__ = ["Stepper", "Component", "Hooks", "StepFunction"]
