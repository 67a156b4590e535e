"""The communication steps of a run: the input plan, the recorder, and the loop between them.

As in FMPy's ``simulateCS``, what each component reads before its step (:class:`InputPlan`)
and what is recorded after it (:class:`Recorder`) are kept apart from the loop that steps
(:class:`Stepper`).  Every value reference and address is resolved before the first step, and
each step is a fixed sequence of ``fmi2SetReal`` / ``fmi2DoStep`` / ``fmi2Get*`` calls on
preallocated arrays, with time ``t_k = t_0 + k h``.

Recording: row 0 holds the outputs after initialization at t_0; row k+1 the outputs after the
step [t_k, t_k+1].  Real outputs land directly in the recorder's float64 rows, Integer and
Boolean outputs in its int32 rows (fmi2Integer and fmi2Boolean are C int): the FMUs write
into the arrays over ctypes, with no copy per step.

Coupling: with Gauss-Seidel a component reads the outputs its sources produced in this step
(the row being filled) when they stepped before it, else the previous row; with Jacobi every
component reads the previous row.
"""
from __future__ import annotations

import ctypes
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from orchestration.cosim import interrupts
from orchestration.cosim.config import Schedule
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.fmu import FmuInstance
from orchestration.cosim.system import ComponentInfo, Connection

# ctypes prototypes of the calls in the step loop, with plain addresses for every array: a
# Python int is the cheapest argument ctypes converts, and it lets the FMUs write their
# outputs straight into the results array (no copy per step).  PYFUNCTYPE keeps the GIL
# across the call: the master is single-threaded, and a pythonfmu FMU would take it back
# at once anyway (measured: 3 us per step less than releasing it).
_GET_SET = ctypes.PYFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p)
_DO_STEP = ctypes.PYFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int)

#: steps of schedule values tabulated at a time (a schedule is sampled in chunks, so that its
#: table does not grow with the length of the run)
SCHEDULE_CHUNK = 4096


@dataclass
class Component:
    """A component of a running system: what its model description declares, and its instance."""

    info: ComponentInfo
    instance: FmuInstance

    @property
    def name(self) -> str:
        return self.info.name


class _References:
    """ctypes arrays of value references, alive as long as their owner; handed out as addresses."""

    def __init__(self):
        self._keep = []

    def __call__(self, vrs) -> int:
        arr = (ctypes.c_uint * max(1, len(vrs)))(*vrs)
        self._keep.append(arr)
        return ctypes.addressof(arr)


def _feeds(instances, connections: list[Connection]) -> list[dict[str, list[Connection]]]:
    """Per component (in order): {source component: the connections into it}."""
    out = []
    for inst in instances:
        groups: dict[str, list[Connection]] = {}
        for c in connections:
            if c.target.component == inst.name:
                groups.setdefault(c.source.component, []).append(c)
        out.append(groups)
    return out


class Recorder:
    """Rows of every output of every component, written by the FMUs in place.

    A component's Real outputs are laid out as one contiguous block per consumer (the
    outputs it feeds to that consumer, in the consumer's order), then its other outputs, so
    that a consumer's inputs are set with one ``fmi2SetReal`` of a slice of the row.
    """

    def __init__(self, instances, connections: list[Connection]):
        refs = self._refs = _References()
        feeds = _feeds(instances, connections)
        self.out_names: list[list[str]] = []
        out_vrs: list[list[int]] = []
        self.block_start: list[dict[int, int]] = []
        for inst in instances:
            names: list[str] = []
            vrs: list[int] = []
            starts: dict[int, int] = {}
            for j in range(len(instances)):
                conns = feeds[j].get(inst.name)
                if conns:
                    starts[j] = len(names)
                    for c in conns:
                        names.append(c.source.key)
                        vrs.append(c.source.value_reference)
            for port in inst.info.ports("output").values():
                if port.type == "Real" and port.key not in names:
                    names.append(port.key)
                    vrs.append(port.value_reference)
            self.out_names.append(names)
            out_vrs.append(vrs)
            self.block_start.append(starts)
        self.widths = [len(v) for v in out_vrs]
        self.offsets = [int(o) for o in np.cumsum([0] + self.widths[:-1])]
        self.width = int(sum(self.widths))
        self.disc_ports = [[p for p in inst.info.ports("output").values() if p.type in ("Integer", "Boolean")]
                           for inst in instances]
        self.disc_widths = [len(p) for p in self.disc_ports]
        self.disc_offsets = [int(o) for o in np.cumsum([0] + self.disc_widths[:-1])]
        self.disc_width = int(sum(self.disc_widths))
        self.out_vr = [refs(v) for v in out_vrs]
        self.int_vr = [refs([p.value_reference for p in ports if p.type == "Integer"]) for ports in self.disc_ports]
        self.bool_vr = [refs([p.value_reference for p in ports if p.type == "Boolean"]) for ports in self.disc_ports]
        self.n_int = [sum(p.type == "Integer" for p in ports) for ports in self.disc_ports]
        self.n_bool = [sum(p.type == "Boolean" for p in ports) for ports in self.disc_ports]
        self.columns = [f"{inst.name}.{name}" for i, inst in enumerate(instances) for name in self.out_names[i]]
        self.disc_columns = []
        for i, inst in enumerate(instances):
            ports = ([p for p in self.disc_ports[i] if p.type == "Integer"]
                     + [p for p in self.disc_ports[i] if p.type == "Boolean"])
            self.disc_columns += [f"{inst.name}.{p.key}" for p in ports]
        # no rows until allocate(): empty arrays of the right kind
        self.real: np.ndarray = np.zeros((0, 1))
        self.discrete: np.ndarray = np.zeros((0, 1), dtype=np.int32)
        self.base = 0               # step number of row 0

    def boolean_index(self, i: int, key: str) -> Optional[int]:
        """Column of component ``i``'s Boolean output ``key`` in the discrete rows, or None."""
        bools = [p.key for p in self.disc_ports[i] if p.type == "Boolean"]
        return self.disc_offsets[i] + self.n_int[i] + bools.index(key) if key in bools else None

    def allocate(self, rows: int) -> "Recorder":
        # zero pages cost nothing until a step writes them, so a whole horizon can be allocated
        self.real = np.zeros((rows, max(1, self.width)))
        self.discrete = np.zeros((rows, max(1, self.disc_width)), dtype=np.int32)
        return self

    def data(self, rows: int, first: int = 0) -> tuple[list[str], np.ndarray]:
        """(columns, array) of rows ``first`` to ``rows - 1``, discrete outputs as floats."""
        real = self.real[first:rows, : self.width]
        disc = self.discrete[first:rows, : self.disc_width].astype(float)
        return self.columns + self.disc_columns, np.hstack([real, disc])

    def roll(self, p: int) -> None:
        """Row ``p`` becomes row 0 of the next window (it is step ``base + p``)."""
        self.real[0] = self.real[p]
        self.discrete[0] = self.discrete[p]
        self.base += p


class InputPlan:
    """What each component reads before its step: slices of its sources' rows, and schedules."""

    def __init__(self, instances, connections: list[Connection], recorder: Recorder, schedules: list[Schedule],
                 start_time: float, step_size: float):
        refs = self._refs = _References()
        index = {inst.name: i for i, inst in enumerate(instances)}
        feeds = _feeds(instances, connections)
        #: per component: (dst value references, count, source index, byte offset of the block in a row)
        self.groups = []
        for i in range(len(instances)):
            groups = []
            for source, conns in feeds[i].items():
                s = index[source]
                dst = refs([c.target.value_reference for c in conns])
                groups.append((dst, len(conns), s, 8 * (recorder.offsets[s] + recorder.block_start[s][i])))
            self.groups.append(groups)
        self.t0, self.h = start_time, step_size
        #: per component: (value references, schedules, start values) of its scheduled inputs, or None
        self.scheduled: list[Optional[tuple[int, list[Schedule], list[float]]]] = [None] * len(instances)
        for i, inst in enumerate(instances):
            mine = [s for s in schedules if s.target.partition(".")[0] == inst.name]
            if mine:
                variables = [inst.info.variable(s.target.partition(".")[2]) for s in mine]
                self.scheduled[i] = (refs([v.valueReference for v in variables]), mine,
                                     [float(v.start or 0.0) for v in variables])

    def schedule_table(self, i: int, first: int, count: int) -> np.ndarray:
        """Values of component ``i``'s scheduled inputs for steps ``first`` .. ``first + count - 1``
        (rows), each input held at its start value until its first time."""
        entry = self.scheduled[i]
        assert entry is not None, f"component {i} has no scheduled input"
        _, mine, starts = entry
        t = self.t0 + self.h * np.arange(first, first + count)
        return np.ascontiguousarray(np.stack([s.sample(t, start) for s, start in zip(mine, starts)], axis=1))


class Stepper:
    """The loop of a run: instances, their input plan and their recorder."""

    def __init__(self, instances, connections: list[Connection], coupling: str, schedules: list[Schedule],
                 start_time: float, step_size: float, stop_when: Optional[tuple[str, str]] = None):
        self.instances = instances
        self.jacobi = coupling == "jacobi"
        self.recorder = Recorder(instances, connections)
        self.inputs = InputPlan(instances, connections, self.recorder, schedules, start_time, step_size)
        self.stop = None
        if stop_when is not None:
            comp, name = stop_when
            index = {inst.name: i for i, inst in enumerate(instances)}
            if comp not in index:
                raise ConfigError(f"stop condition names unknown component {comp!r}")
            column = self.recorder.boolean_index(index[comp], name)
            if column is None:
                raise ConfigError(f"stop condition: {comp} has no Boolean output {name!r}")
            self.stop = column
        self.steps_done = 0

    def loop(self, t0: float, h: float, n_max: int, progress: Optional[Callable[[float, float], None]] = None,
             sink: Optional[Callable] = None, interrupted: Optional[Callable[[], Optional[int]]] = None,
             pace: Optional[Callable[[int], None]] = None, paced: Optional[Callable[[int], None]] = None) -> int:
        """Step until ``n_max`` or the stop condition; returns the number of steps taken.

        Without a sink the recorder holds the whole run.  With one, it is a window of
        ``len - 1`` steps: each time it is full its rows go to ``sink(first_row, columns,
        data)`` and its last row becomes row 0 of the next window, so memory stays constant.
        ``interrupted()`` is asked after every step; a signal it reports stops the loop there
        (:class:`orchestration.cosim.interrupts.Interrupted`).  ``pace(k)`` is called before step k and
        ``paced(k)`` once its outputs are recorded (a real-time run's
        :class:`orchestration.cosim.pacing.Pacer`).
        """
        rec, plan = self.recorder, self.inputs
        insts = self.instances
        n = len(insts)
        dlls = [inst.instance.dll for inst in insts]
        get_real = [_GET_SET(("fmi2GetReal", d)) for d in dlls]
        get_int = [_GET_SET(("fmi2GetInteger", d)) for d in dlls]
        get_bool = [_GET_SET(("fmi2GetBoolean", d)) for d in dlls]
        set_real = [_GET_SET(("fmi2SetReal", d)) for d in dlls]
        do_step = [_DO_STEP(("fmi2DoStep", d)) for d in dlls]
        comps = [inst.instance.component for inst in insts]
        real_base, real_row = rec.real.ctypes.data, 8 * rec.real.shape[1]
        disc_base, disc_row = rec.discrete.ctypes.data, 4 * rec.discrete.shape[1]
        jacobi = self.jacobi
        # Every call of a step, resolved once, in the order it is made: per component, its
        # fmi2SetReal of each input group as (function, component, value references, count,
        # address in the row it reads: the previous row, or with Gauss-Seidel the row being
        # filled when the source stepped earlier), its scheduled inputs, its fmi2DoStep, and its
        # fmi2Get* as (function, component, value references, count, address in row 0, bytes per
        # row, name), the zero-width ones left out.
        steps = []
        for i in range(n):
            comp = comps[i]
            sets = tuple((set_real[i], comp, dst, count, off + (real_row if (not jacobi) and s < i else 0))
                         for dst, count, s, off in plan.groups[i])
            at = disc_base + 4 * rec.disc_offsets[i]
            gets = tuple(call for call in (
                (get_real[i], comp, rec.out_vr[i], rec.widths[i], real_base + 8 * rec.offsets[i], real_row,
                 "fmi2GetReal"),
                (get_int[i], comp, rec.int_vr[i], rec.n_int[i], at, disc_row, "fmi2GetInteger"),
                (get_bool[i], comp, rec.bool_vr[i], rec.n_bool[i], at + 4 * rec.n_int[i], disc_row, "fmi2GetBoolean"),
            ) if call[3])
            steps.append((i, insts[i].instance, sets, do_step[i], comp, gets))
        # scheduled inputs: [vrs, count, table, its first step, its address], refilled chunk by chunk
        sched = [None if e is None else [e[0], len(e[1]), None, -SCHEDULE_CHUNK, 0] for e in plan.scheduled]

        def feed_schedule(i, k, t):
            entry = sched[i]
            if k - entry[3] >= SCHEDULE_CHUNK:
                entry[2] = plan.schedule_table(i, k, SCHEDULE_CHUNK)
                entry[3], entry[4] = k, entry[2].ctypes.data
            status = set_real[i](comps[i], entry[0], entry[1], entry[4] + (k - entry[3]) * 8 * entry[1])
            if status > 1:
                insts[i].instance.check(status, "fmi2SetReal", t)

        for _i, inst, _sets, _step, _comp, gets in steps:       # row 0: the outputs after initialization
            for get, comp, vrs, count, at, _row_bytes, name in gets:
                status = get(comp, vrs, count, at)
                if status > 1:
                    inst.check(status, name, t0)
        stop = self.stop
        discrete = rec.discrete
        report_every = max(1, int(round(1.0 / h)))
        window = rec.real.shape[0] - 1 if sink is not None else None
        rec.base = 0
        flushed = 0                 # rows already given to the sink
        k = p = 0                   # step number, and the row holding its state
        try:
            while k < n_max:
                if pace is not None:        # real-time runs: wait for step k's slot on the wall clock
                    pace(k)
                t = t0 + k * h
                row = real_base + p * real_row      # row p: the state before the step
                # the set/step/get phases are written out in both couplings (only their order
                # differs): a Python call per component and phase would cost more than the lines
                if jacobi:
                    for i, inst, sets, _step, _comp, _gets in steps:
                        for set_, comp, dst, count, at in sets:
                            status = set_(comp, dst, count, row + at)
                            if status > 1:
                                inst.check(status, "fmi2SetReal", t)
                        if sched[i] is not None:
                            feed_schedule(i, k, t)
                    for _i, inst, _sets, step, comp, _gets in steps:
                        status = step(comp, t, h, 1)
                        if status > 1:
                            inst.check(status, "fmi2DoStep", t)
                    for _i, inst, _sets, _step, _comp, gets in steps:
                        for get, comp, vrs, count, at, row_bytes, name in gets:
                            status = get(comp, vrs, count, at + (p + 1) * row_bytes)
                            if status > 1:
                                inst.check(status, name, t)
                else:
                    for i, inst, sets, step, comp, gets in steps:
                        for set_, c, dst, count, at in sets:
                            status = set_(c, dst, count, row + at)
                            if status > 1:
                                inst.check(status, "fmi2SetReal", t)
                        if sched[i] is not None:
                            feed_schedule(i, k, t)
                        status = step(comp, t, h, 1)
                        if status > 1:
                            inst.check(status, "fmi2DoStep", t)
                        for get, c, vrs, count, at, row_bytes, name in gets:
                            status = get(c, vrs, count, at + (p + 1) * row_bytes)
                            if status > 1:
                                inst.check(status, name, t)
                k += 1
                p += 1
                self.steps_done = k
                if paced is not None:       # step k - 1's outputs are ready: its slot is measured
                    paced(k - 1)
                if progress is not None and k % report_every == 0:
                    progress(t0 + k * h, t0 + n_max * h)
                if stop is not None and discrete[p, stop]:
                    break
                if interrupted is not None:
                    signum = interrupted()
                    if signum is not None:
                        raise interrupts.Interrupted(signum)
                if p == window and sink is not None:
                    first = 0 if flushed == 0 else 1
                    sink(rec.base + first, *rec.data(p + 1, first))
                    flushed += p + 1 - first
                    rec.roll(p)
                    discrete = rec.discrete
                    p = 0
        finally:
            self.steps_done = k
            self.last_row = p
            if sink is not None and p >= (0 if flushed == 0 else 1):
                first = 0 if flushed == 0 else 1
                sink(rec.base + first, *rec.data(p + 1, first))
        return k
