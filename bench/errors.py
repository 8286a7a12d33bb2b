"""The error hierarchy of the benchmarks (the convention is in docs/conventions.md)."""


class BenchError(Exception):
    """Base class of every error raised on purpose by :mod:`bench`."""


class StageSkipped(BenchError):
    """The stage cannot run here (a module is not importable, a resource is missing)."""


class FreshProcessError(BenchError, RuntimeError):
    """The function failed in the fresh process; the message carries its traceback's last line."""
