"""The controller FMU: the discrete-time crane controller of Khatamianfar & Savkin (2019), eqs. 16-30.

``design`` (parameters, ZOH model, gains, feedforward gains, stability checks: computed once),
``disturbance`` (the computed load disturbance f_d_hat of eqs. 12-15 and the friction term),
``law`` (the per-sample law: state observer, feedback, feedforward, clip, swing observer) and
``model`` (``ControllerModel``, which composes them per sample and per step) are the pure core,
with no FMI import; ``slave`` is the thin Fmi2Slave around it; ``variables`` is the FMU's
variable table and the paper's values.
"""
