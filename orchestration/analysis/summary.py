"""The human summary of a run that ``crane run`` prints: what the metrics dict holds, in a few lines."""
from __future__ import annotations

from typing import Any, Optional

from orchestration.analysis.accumulator import metric_key

__all__ = ["summary_lines"]


def _axes(values: dict, fmt: str) -> str:
    return ", ".join(f"{a} {v:{fmt}}" for a, v in values.items())


def _pick(m: dict, key: str) -> tuple[Optional[Any], str]:
    """(value, label) of a metric or of its encoder stand-in; (None, "") if neither."""
    if m.get(key) is not None:
        return m[key], ""
    alt = metric_key(key, True)
    if m.get(alt) is not None:
        return m[alt], " (encoder)"
    return None, ""


def _run_line(m: dict) -> str:
    """The run and its cost: name, steps, simulated and wall time, speed, coupling."""
    head = f"{m.get('name', 'run')}:"
    facts = []
    if "steps" in m:
        facts.append(f"{m['steps']} steps")
    if "simulated_time_s" in m:
        sim = f"{m['simulated_time_s']:.2f} s simulated"
        if m.get("wall_time_s") is not None:
            sim += f" in {m['wall_time_s']:.2f} s"
        if m.get("startup_s") is not None:
            sim += f", {m['startup_s']:.2f} s of it loading the FMUs"
        facts.append(sim)
    cost = []
    if m.get("real_time_factor") is not None:
        cost.append(f"{m['real_time_factor']:.0f}x real time")
    if m.get("us_per_step") is not None:
        cost.append(f"{m['us_per_step']:.1f} us per step")
    if m.get("coupling"):
        cost.append(str(m["coupling"]))
    first = f"{head} {', '.join(facts)}" if facts else head
    return first + (f" ({', '.join(cost)})" if cost else "")


def _swing_parts(m: dict) -> list[str]:
    parts = []
    peak, label = _pick(m, "peak_swing_deg")
    if peak is not None:
        x = m.get(metric_key("peak_swing_x_deg", bool(label)))
        y = m.get(metric_key("peak_swing_y_deg", bool(label)))
        each = f" (x {x:.2f}, y {y:.2f})" if x is not None and y is not None else ""
        parts.append(f"peak swing{label} {peak:.2f} deg{each}")
    if m.get("max_swing_amplitude_end_constant_deg") is not None:
        parts.append(f"swing amplitude at the end of constant zones <= "
                     f"{m['max_swing_amplitude_end_constant_deg']:.2f} deg")
    return parts


def _positioning_parts(m: dict) -> list[str]:
    parts = []
    end, label = _pick(m, "max_end_of_transition_error_mm")
    if end is not None:
        parts.append(f"end-of-transition error{label} <= {end:.3f} mm")
    rms, label = _pick(m, "rms_tracking_error_moving_mm")
    if rms is not None:
        parts.append(f"RMS tracking error{label} while moving {_axes(rms, '.2f')} mm")
    else:
        rms, label = _pick(m, "rms_tracking_error_mm")
        if rms is not None:
            parts.append(f"RMS tracking error{label} {_axes(rms, '.2f')} mm")
    return parts


def _control_parts(m: dict) -> list[str]:
    """Voltages, the swing observer, re-planning."""
    parts = []
    if m.get("max_abs_u_V") is not None:
        parts.append(f"max |u| {_axes(m['max_abs_u_V'], '.1f')} V")
    observer = m.get("max_swing_observer_error_deg")
    encoder = m.get("max_swing_observer_error_vs_encoder_deg")
    if observer is not None:
        parts.append(f"swing observer error {observer:.3f} deg"
                     + (f" (vs encoder {encoder:.3f} deg)" if encoder is not None else ""))
    elif encoder is not None:
        parts.append(f"swing observer error vs encoder {encoder:.3f} deg")
    if m.get("replan_count") is not None:
        parts.append(f"re-planned zones {m['replan_count']}")
    return parts


def _omitted_lines(m: dict) -> list[str]:
    """What was left out, and the stand-ins used, with the columns not recorded."""
    lines = []
    omitted = m.get("omitted") or []
    gone = [e for e in omitted if "replaced_by" not in e]
    if gone:
        columns = list(dict.fromkeys(c for e in gone for c in e["missing"]))
        lines.append(f"  left out: {', '.join(e['metric'] for e in gone)} (not recorded: {', '.join(columns)})")
    replaced = [e for e in omitted if "replaced_by" in e]
    if replaced:
        columns = list(dict.fromkeys(c for e in replaced for c in e["missing"]))
        lines.append("  stand-ins: " + ", ".join(f"{e['replaced_by']} for {e['metric']}" for e in replaced)
                     + f" (not recorded: {', '.join(columns)})")
    return lines


def summary_lines(metrics: dict) -> list[str]:
    """The summary of a run that ``crane run`` prints: what the metrics dict holds, in a few lines.

    For a run with every metric these are four lines; a metric that was left out drops its
    part, a stand-in from the encoders says "(encoder)", and a last line names what was left
    out (and the stand-ins used) with the missing columns."""
    lines = [_run_line(metrics)]
    for parts in (_swing_parts(metrics), _positioning_parts(metrics), _control_parts(metrics)):
        if parts:
            lines.append("  " + "; ".join(parts))
    return lines + _omitted_lines(metrics)
