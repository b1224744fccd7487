"""Exceptions and warnings of granshear. The Rust core raises the first two by name."""


class ParameterError(ValueError):
    """A parameter is out of its allowed range; the message names it and the range."""


class SimulationError(RuntimeError):
    """The simulation reached a state it cannot continue from (for example a non-finite value)."""


class CheckpointError(ValueError):
    """A checkpoint file is truncated, corrupt or does not match what it is resumed with."""


class NoSteadyStateWarning(UserWarning):
    """The run did not reach a steady state; its stresses are those of the last period."""
