"""Figures of merit of a recorded run: swing, positioning, tracking, settling, the printed summary.

One concept per module:

* :mod:`.columns`: the signals the metrics read, as results columns, and the planner's zones;
* :mod:`.transitions`: the moves and dwells of a run, followed in one pass over its rows;
* :mod:`.exact`: the exact sum behind every RMS;
* :mod:`.accumulator`: what a metric is (it reads windows of samples, then writes its keys);
* :mod:`.swing`, :mod:`.tracking`, :mod:`.facts`: the metrics themselves;
* :mod:`.metrics`: the catalogue (:data:`METRICS`), and which metrics a record gives (:func:`plan`);
* :mod:`.stream`: the metrics in windows while a run goes (:class:`MetricStream`), or of a
  whole record (:func:`compute`);
* :mod:`.settling`: when the trolley and the swing stay within their bands;
* :mod:`.summary`: the lines ``crane run`` prints.
"""
from orchestration.analysis.columns import AXES, SWING_AXES, ZONE_ACCEL, ZONE_CONST, ZONE_DECEL, ZONE_REST
from orchestration.analysis.exact import ExactSum
from orchestration.analysis.metrics import METRICS, Metric, needs, plan
from orchestration.analysis.settling import position_error_mm, settled_after, settling, settling_time
from orchestration.analysis.stream import MetricStream, compute
from orchestration.analysis.summary import summary_lines
from orchestration.analysis.swing import largest_swing_amplitude_deg, pendulum_lengths
from orchestration.analysis.transitions import V_REST, Transition, TransitionStream, find_transitions

__all__ = [
    # the metrics of a run
    "compute", "MetricStream", "METRICS", "Metric", "needs", "plan", "ExactSum",
    # transitions and zones
    "find_transitions", "Transition", "TransitionStream", "V_REST", "ZONE_REST", "ZONE_ACCEL", "ZONE_CONST",
    "ZONE_DECEL", "AXES", "SWING_AXES",
    # swing and settling
    "pendulum_lengths", "largest_swing_amplitude_deg", "settling", "settling_time", "settled_after",
    "position_error_mm",
    # the printed summary
    "summary_lines",
]
