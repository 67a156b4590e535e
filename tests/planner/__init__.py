"""Tests of the CranePlanner FMU (planner_fmu)."""
