"""The rig's drives (paper Table 1), shared by the plant's true model and the controller's assumed one.

Both FMUs declare the same drive parameters under the same names, so that a master can give
them the same values; their start values are written here once, and so are the fields of
the parameter dataclasses that hold them (:class:`RigParameters`).  Each FMU still has its
own parameters: a controller whose assumed model differs from the plant is an experiment.
"""
from dataclasses import dataclass

from .variables import Variable, parameter

#: axis -> name used in descriptions
AXES = {"x": "travelling (X)", "y": "traversing (Y)", "l": "hoisting"}

#: Table 1: axis -> (J_e [kg.m], B_e [kg.m/s], r_g [-], R_p [m], K_e [N.m/V], alpha1 [N.m], alpha2 [N.m])
TABLE_1 = {
    "x": (75e-4, 96.3e-3, 13e-3, 37.5e-3, 14e-4, 23e-4, 21e-4),
    "y": (40e-4, 97.5e-3, 13e-3, 37.5e-3, 14e-4, 14e-4, 11e-4),
    "l": (66e-4, 24.5e-2, 13e-3, 13.5e-3, 14e-4, 13e-4, 14e-4),
}


def drive_parameters(axis: str, qualifier: str = "") -> list[Variable]:
    """The seven Table 1 parameter rows of one drive (``J_ex`` ... ``alpha2_x``).

    ``qualifier`` starts every description ("assumed " for the controller's model).
    """
    je, be, rg, rp, ke, a1, a2 = TABLE_1[axis]
    name, q = AXES[axis], qualifier
    return [
        parameter(f"J_e{axis}", je, "kg.m", f"{q}equivalent inertia of the {name} drive (motor side, eq. 7-9)",
                  min=0.0, min_open=True),
        parameter(f"B_e{axis}", be, "kg.m/s", f"{q}equivalent viscous damping of the {name} drive", min=0.0),
        parameter(f"r_g{axis}", rg, "1", f"{q}gear ratio of the {name} drive (r = r_g*R_p)", min=0.0, min_open=True),
        parameter(f"R_p{axis}", rp, "m", f"{q}pulley radius of the {name} drive (r = r_g*R_p)", min=0.0, min_open=True),
        parameter(f"K_e{axis}", ke, "N.m/V", f"{q}voltage-to-torque constant of the {name} drive",
                  min=0.0, min_open=True),
        parameter(f"alpha1_{axis}", a1, "N.m",
                  f"{q}Coulomb friction of the {name} drive moving positive (f_cf = +alpha1, eq. 15)", min=0.0),
        parameter(f"alpha2_{axis}", a2, "N.m",
                  f"{q}Coulomb friction of the {name} drive moving negative (f_cf = -alpha2, eq. 15)", min=0.0),
    ]


@dataclass
class RigParameters:
    """The rig's fields of an FMU's parameter dataclass (a base of the plant's and the controllers').

    Per drive i in {x, y, l} the rows of :func:`drive_parameters`: ``J_ei`` [kg.m], ``B_ei``
    [kg.m/s], ``r_gi`` [-], ``R_pi`` [m], ``K_ei`` [N.m/V], ``alpha1_i``, ``alpha2_i`` [N.m]; then
    the load mass ``m`` [kg], ``g`` [m/s^2] and the drive limit ``u_max`` [V].
    """

    J_ex: float
    B_ex: float
    r_gx: float
    R_px: float
    K_ex: float
    alpha1_x: float
    alpha2_x: float
    J_ey: float
    B_ey: float
    r_gy: float
    R_py: float
    K_ey: float
    alpha1_y: float
    alpha2_y: float
    J_el: float
    B_el: float
    r_gl: float
    R_pl: float
    K_el: float
    alpha1_l: float
    alpha2_l: float
    m: float
    g: float
    u_max: float
