"""SI units used by the FMUs, as FMI 2.0 ``<UnitDefinitions>`` base-unit exponents."""

#: unit name -> exponents of the SI base units (FMI 2.0 ``BaseUnit`` attributes)
UNITS: dict[str, dict[str, int]] = {
    "1": {},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "s": {"s": 1},
    "kg": {"kg": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1},
    "1/s": {"s": -1},
    "1/s2": {"s": -2},
    "J": {"kg": 1, "m": 2, "s": -2},
    # motor-side units of the paper's Table 1 (equation 7-9 divided through by the pulley)
    "kg.m": {"kg": 1, "m": 1},
    "kg.m/s": {"kg": 1, "m": 1, "s": -1},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m/V": {"s": 1, "A": 1},
    # controller gains
    "V/m": {"kg": 1, "m": 1, "s": -3, "A": -1},
    "V.s/m": {"kg": 1, "m": 1, "s": -2, "A": -1},
    "m/rad": {"m": 1, "rad": -1},
    # load swing control gain k_theta: a_corr [m/s2] = k_theta * theta_dot [rad/s]
    "m/(s.rad)": {"m": 1, "s": -1, "rad": -1},
}
