"""The crane plant FMU: nonlinear 3D overhead crane of Khatamianfar & Savkin (2019).

``model`` is the pure core (no FMI import); ``slave`` is the thin Fmi2Slave around it;
``variables`` is the FMU's variable table.
"""
