"""What the comparisons of other hosts (libcosim, ecos, fmucontainer) with our master share."""
from __future__ import annotations

from fmpy import read_model_description

#: the general bound of an interop comparison, per value (each host's test asserts what it measures)
TOLERANCE = 1e-9


def initialization_outputs(fmus: dict) -> dict[str, tuple[float, float]]:
    """Columns computed at initialization from inputs whose row 0 differs between the engines.

    Returns {column: (ours, the other host's)}: ours is the start value of the controller input
    the estimate is primed from; a host that passes outputs on in initialization mode gives the
    plant's output there, the default rig's initial position (the plant's parameter start value).
    The controller's inputs start at the plant's initial outputs, so none differs: empty.
    """
    controller = {v.name: v for v in read_model_description(str(fmus["controller"])).modelVariables}
    plant = {v.name: v for v in read_model_description(str(fmus["plant"])).modelVariables}
    pairs = {f"controller.{axis}_est": (float(controller[f"{axis}_meas"].start), float(plant[f"{axis}0"].start))
             for axis in ("x", "y")}
    return {column: pair for column, pair in pairs.items() if pair[0] != pair[1]}
