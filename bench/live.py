"""What the benchmarks that time one FMU in a child process share; imports nothing of the project.

The children load an FMU whose resources hold their own copy of the project's packages, so
this module must not import them.
"""
import gc
import statistics


def median_us(times) -> float:
    """Median of ``times`` [s], in microseconds."""
    return statistics.median(times) * 1e6


def live_slave(cls: str, name: str):
    """The Python slave object that pythonfmu made for the live instance ``name`` of class ``cls``.

    Slaves of freed instances wait for the garbage collector (pythonfmu's variables refer back
    to their slave): collect them first.
    """
    gc.collect()
    found = [o for o in gc.get_objects() if type(o).__name__ == cls and getattr(o, "instance_name", None) == name]
    if len(found) != 1:
        raise SystemExit(f"{len(found)} slaves of class {cls} named {name}")
    return found[0]
