"""The motion planner FMU: references, load swing control and re-planning of Khatamianfar & Savkin (2019).

``profile`` (plan, start-up checks, LSPB and hoist profile), ``replan`` (the decelerating
zone's re-planning, Fig. 6) and ``model`` (the sampled reference model, swing control and
the experiment's state machine) are the pure core, with no FMI import; ``slave`` is the
thin Fmi2Slave around it; ``variables`` is the FMU's variable table and the paper's values.
"""
