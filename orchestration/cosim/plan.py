"""What a run reads and writes at each communication step, resolved before the first one.

As in FMPy's ``simulateCS``, what each component reads before its step (:class:`InputPlan`) and
where its outputs go after it (:class:`RowBuffer`) are kept apart from the loop that steps
(:class:`orchestration.cosim.stepper.Stepper`).

Rows: row 0 holds the outputs after initialization at t_0; row k+1 the outputs after the step
[t_k, t_k+1].  Real outputs land directly in the buffer's float64 rows, Integer and Boolean
outputs in its int32 rows (fmi2Integer and fmi2Boolean are C int): the FMUs write into the
arrays over ctypes, with no copy per step.
"""
from __future__ import annotations

import ctypes
from typing import Optional

import numpy as np

from orchestration.cosim.config import Schedule
from orchestration.cosim.system import Connection

#: steps of schedule values tabulated at a time (a schedule is sampled in chunks, so that its
#: table does not grow with the length of the run)
SCHEDULE_CHUNK = 4096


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


class RowBuffer:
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

    def allocate(self, rows: int) -> "RowBuffer":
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

    def __init__(self, instances, connections: list[Connection], rows: RowBuffer, schedules: list[Schedule],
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
                groups.append((dst, len(conns), s, 8 * (rows.offsets[s] + rows.block_start[s][i])))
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


__all__ = ["RowBuffer", "InputPlan", "SCHEDULE_CHUNK"]
