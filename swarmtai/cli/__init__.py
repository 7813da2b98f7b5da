"""The ``swarmtai`` command line (README, "Command line"), by command family: the commands of one
run (:mod:`swarmtai.cli.run`), those over many runs (:mod:`swarmtai.cli.study`) and the
benchmarks (:mod:`swarmtai.cli.bench`); :mod:`swarmtai.cli.options` holds the options they
share. A command parses its options and calls the function that does the work.

Every user error ends with one line ``error: ...`` on stderr and exit code 2.
"""

from __future__ import annotations

import shlex
import signal
import sys

import click

from swarmtai.cli.bench import bench
from swarmtai.cli.run import evaluate, evolve, presets, replay, save_population
from swarmtai.cli.study import pack, report, reproduce, sweep
from swarmtai.errors import StoppedError, SwarmtaiError


@click.group()
@click.version_option(package_name="swarmtai")
def cli() -> None:
    """Evolve neural controllers for robot swarms (Gomes et al. 2013)."""


COMMANDS: tuple[click.Command, ...] = (evolve, evaluate, replay, save_population, presets)
COMMANDS += (report, pack, sweep, reproduce, bench)  # one run's; many runs', the benchmarks
for command in COMMANDS:
    cli.add_command(command)


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the CLI, turning user errors into one line and exit code 2."""
    try:
        cli.main(args=argv, prog_name="swarmtai", standalone_mode=False)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.exceptions.Abort:
        click.echo("error: aborted", err=True)
        sys.exit(130)
    except click.ClickException as exc:
        click.echo(f"error: {exc.format_message()}", err=True)
        sys.exit(2)
    except StoppedError as exc:  # a sweep or reproduce stopped by Ctrl-C or SIGTERM
        name = "Ctrl-C" if exc.signal == signal.SIGINT else signal.Signals(exc.signal).name
        command = "swarmtai " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
        click.echo(
            f"\nstopped by {name}: {exc}; to continue, run the same command: {command}", err=True
        )
        sys.exit(128 + exc.signal)
    except SwarmtaiError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(2)
    except OSError as exc:  # a path the user gave: unwritable, full disk, not a folder, ...
        where = f" ({exc.filename})" if exc.filename else ""
        click.echo(f"error: {exc.strerror or exc}{where}", err=True)
        sys.exit(2)
    except MemoryError:
        click.echo("error: out of memory; use a smaller batch", err=True)
        sys.exit(2)
    except RecursionError:
        click.echo("error: an input file is nested too deeply", err=True)
        sys.exit(2)
