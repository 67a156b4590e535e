"""The input-shaping planner FMU: the paper's moves convolved with a ZV, ZVD or EI shaper.

``shaper`` (the impulses and their residual curves), ``profile`` (one shaped move: the
convolution, fixed or scheduled on the rope length, sampled so that the references obey the
paper's reference model) and ``model`` (the plan, its checks, the experiment's timeline) are
the pure core, with no FMI import; ``slave`` is the thin Fmi2Slave around it; ``variables``
is the FMU's variable table.  The paper's moves, hoist profile and start-up checks are those
of ``planner_fmu``, imported from it: the FMU ships that package too.
"""
