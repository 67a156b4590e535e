"""The LQR anti-sway controller FMU: a gain-scheduled discrete LQR per trolley axis.

``design`` (the linearized axis model, its ZOH, the Riccati equation and the gain table over
the rope length; numpy and scipy, at initialization only) and ``model`` (observers, the LQR
law, the hoist loop; plain floats per sample) are the pure core, with no FMI import;
``slave`` is the thin Fmi2Slave around it; ``variables`` is the FMU's variable table.
"""
