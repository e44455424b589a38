"""The two kinds of failure a user sees."""


class InputError(ValueError):
    """Bad user input. The message names the field and what is allowed (CLI exit code 2)."""


class SimulationError(RuntimeError):
    """A run that went wrong mid-way (NaN, runaway overlap, no convergence).

    The CLI stops with this message (exit code 3) and keeps what was already written.
    """
