"""The error hierarchy of the learning package (the convention is in docs/conventions.md).

:class:`LearningError` is the base of every error ``learning`` raises on purpose; the errors
about a bad value (a configuration field, arrays given to ``predict``) are also ``ValueError``.
"""


class LearningError(Exception):
    """Base class of every error raised on purpose by :mod:`learning`."""


class ConfigError(LearningError, ValueError):
    """A configuration value is invalid (names the field)."""


class RunDirError(LearningError):
    """A run directory is missing, incomplete, or would be overwritten."""


class InputError(LearningError, ValueError):
    """Arrays given to ``predict``/``sample`` have the wrong shape or type."""


class TrainingError(LearningError):
    """Training itself failed (e.g. the loss became NaN)."""

    exit_status = 1
    """The exit status for it (doors.cli.reports_errors): the work, not the flags, failed."""


class EvaluationError(LearningError):
    """A run or a dataset cannot be evaluated; the message says which and why."""


class ExperimentError(LearningError):
    """The grid cannot start: its runs directory belongs to another dataset or other options."""


class RunFailed(ExperimentError):
    """A training run of the grid failed (``learning.train`` printed why)."""

    exit_status = 1
    """The grid's exit status for it (doors.cli.reports_errors): the work, not the flags, failed."""


class ReportError(LearningError):
    """The runs directory holds nothing a report can be made of."""
