"""Exceptions and warnings of granshear. The Rust core raises the first two by name."""


class ParameterError(ValueError):
    """A parameter is out of its allowed range; the message names it and the range."""


class KeywordError(ParameterError, TypeError):
    """A keyword the call does not take; the message names it and what it takes. A
    ParameterError like every bad input, and a TypeError as Python's own for an unexpected
    keyword."""


class SimulationError(RuntimeError):
    """The simulation reached a state it cannot continue from (for example a non-finite value)."""


class CheckpointError(ValueError):
    """A checkpoint file is truncated, corrupt or does not match what it is resumed with."""


class NoSteadyStateWarning(UserWarning):
    """The run did not reach a steady state; its stresses are those of the last period."""


class ToleranceWarning(UserWarning):
    """The overlap method's step controller did not hold its tolerance: the measured period's
    mean overlap (``Result.mean_overlap``) is well beyond it, and so is the stresses' error."""


#: The warnings of a run that its Result (and a sweep's row) says as well: ``steady``,
#: ``mean_overlap`` against ``tolerance``. The pilots and sweeps, which read those, ignore them.
RUN_WARNINGS = (NoSteadyStateWarning, ToleranceWarning)
