"""The crane's signals that the orchestration reads by name, from the contract (:mod:`cranefmi.contract`).

The co-simulation core knows no signal of the crane; what it needs from them comes from here,
through the crane's rules (:mod:`orchestration.crane.rules`) and observers
(:mod:`orchestration.crane.status`).
"""
from __future__ import annotations

from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from cranefmi import contract

#: the roles, in dataflow (Gauss-Seidel) order: planner -> controller -> plant
ROLES: tuple[str, ...] = contract.ROLES

#: the inputs a scenario drives (the wind on the load): unfed, they keep their start value
#: without a warning, since a scenario without wind is the normal case
SCENARIO_INPUTS: frozenset[str] = frozenset(s.name for s in contract.scenario_inputs())

#: the load's swing angles about x and y [rad], as results columns ("plant.theta_x", ...)
SWING: tuple[str, str] = (contract.column("theta_x"), contract.column("theta_y"))

#: gravity of the pendulum's frequency in the swing amplitude [m/s^2]
G = 9.81


def pendulum_length(x: npt.ArrayLike, y: npt.ArrayLike, l: npt.ArrayLike, load_x: Optional[npt.ArrayLike] = None,
                    load_y: Optional[npt.ArrayLike] = None, load_z: Optional[npt.ArrayLike] = None) -> Any:
    r"""The pendulum's length :math:`L` [m]: from the trolley to the load's centre of mass.

    With the load's position recorded, :math:`L = \sqrt{(p_x - x)^2 + (p_y - y)^2 + p_z^2}`
    (the trolley at :math:`z = 0`), which is ``l + l_hook`` for our plant and whatever geometry
    a stranger's plant has; without it the rope's length ``l``.  Scalars or arrays.
    """
    if load_x is None or load_y is None or load_z is None:
        return l
    dx, dy = np.subtract(load_x, x), np.subtract(load_y, y)
    return np.sqrt(dx * dx + dy * dy + np.square(load_z))


def swing_amplitude(theta: npt.ArrayLike, omega: npt.ArrayLike, length: npt.ArrayLike, g: float = G) -> Any:
    r"""The swing amplitude of one axis [rad]: :math:`\sqrt{\theta^2 + (\dot\theta/\omega)^2}`,
    :math:`\omega = \sqrt{g/L}`.

    ``theta`` [rad] and ``omega`` (its rate, [rad/s]) of the swing about one axis, ``length`` the
    pendulum's length :math:`L` [m] (:func:`pendulum_length`), ``g`` [m/s^2].  For a free
    pendulum this is the angle the swing reaches at its turning points.  Scalars or arrays.
    """
    w = np.sqrt(np.divide(g, length))
    return np.hypot(theta, np.divide(omega, w))


__all__ = ["ROLES", "SCENARIO_INPUTS", "SWING", "G", "pendulum_length", "swing_amplitude"]
