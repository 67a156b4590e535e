"""An independent, linearized crane plant: the component-swap test double.

A second implementation of the plant role of the contract (``docs/contract.md``),
deliberately simpler than ``crane_plant_fmu``: small angles, no friction, decoupled axes,
swing about a fixed rope length, integrated as an exact zero-order-hold state-space model.
It exists so that the test suite can swap it in through ``crane run --plant`` and check
that the closed loop behaves as *this* model predicts.  It never imports ``crane_plant_fmu``;
its package name is unique to it because pythonfmu FMUs share one ``sys.modules`` per process.
"""
