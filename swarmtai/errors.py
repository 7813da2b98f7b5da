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
