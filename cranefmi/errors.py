"""The error every model core raises when it refuses a parameter set, an input or a step.

It is plain Python (no pythonfmu), so a core can subclass it and stay importable without
the FMI plumbing; the slave turns any :class:`ModelError` into fmi2Error with its message
as the log line.
"""


class ModelError(Exception):
    """A model refuses a parameter set, an input or a step; the message is logged verbatim."""
