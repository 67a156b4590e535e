"""Orchestration: building the FMUs, the fmpy master, scenarios and the ``crane`` CLI."""
