"""User-facing errors.

Every problem caused by input (a malformed genome, an unknown task, a bad poses file, ...) is
raised as a :class:`SwarmtaiError`; the CLI prints its message on one line and exits with code 2.
"""


class SwarmtaiError(Exception):
    """An error caused by user input; its message names the problem."""


class GenomeError(SwarmtaiError):
    """A genome file or genome object that is not valid."""


class PosesError(SwarmtaiError):
    """A start-poses file or array that is not valid for the task."""


class StoppedError(Exception):
    """A sweep (or reproduce) stopped by Ctrl-C or SIGTERM. Its message says what was kept;
    ``signal`` is the number of the signal, so the exit code can be 128 + signal."""

    def __init__(self, message: str, signal: int) -> None:
        super().__init__(message)
        self.signal = signal
