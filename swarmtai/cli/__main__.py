"""``python -m swarmtai.cli``: the command line (:func:`swarmtai.cli.main`)."""

from swarmtai.cli import main

main()
