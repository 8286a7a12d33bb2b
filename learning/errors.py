"""The error hierarchy of the learning package (all ``ValueError``: bad input of some kind)."""


class LearningError(ValueError):
    """Base class of every error raised on purpose by :mod:`learning`."""


class ConfigError(LearningError):
    """A configuration value is invalid (names the field)."""


class RunDirError(LearningError):
    """A run directory is missing, incomplete, or would be overwritten."""


class InputError(LearningError):
    """Arrays given to ``predict``/``sample`` have the wrong shape or type."""
