"""The subcommands of ``contractile-gym``: how one runs, and where they are found.

A subcommand is an ``add_subcommand(subparsers)`` function that adds its parser and sets
``func`` to a handler ``(args) -> exit code``.  The package's own are in
:mod:`contractile_gym.cli`; others (the agents', a third-party package's) are entry
points of the group ``contractile_gym.commands``, found here, so that the command line
names none of them.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Callable, Sequence
from importlib import metadata

from contractile_gym.cli_args import PROG, HelpFormatter, UsageError

ENTRY_POINT_GROUP = "contractile_gym.commands"

# exit codes
EXIT_OK = 0
EXIT_FAILED = 1  # the run itself failed (the integrator stopped)
EXIT_USAGE = 2  # a bad config or bad arguments (argparse uses 2 too)
EXIT_INTERRUPTED = 130  # Ctrl-C, as a shell reports it

AddSubcommand = Callable[[argparse._SubParsersAction], None]


def add_parser(subparsers: argparse._SubParsersAction, name: str, help: str,
               description: str, build_parser: Callable[[argparse.ArgumentParser], object],
               run: Callable[[argparse.Namespace], int]) -> argparse.ArgumentParser:
    """Add the subcommand ``name``: its arguments from ``build_parser``, run by ``run``."""
    p = subparsers.add_parser(name, help=help, description=description,
                              formatter_class=HelpFormatter)
    build_parser(p)
    p.set_defaults(func=run)
    return p


def installed_subcommands() -> list[AddSubcommand]:
    """The ``add_subcommand`` functions of the ``contractile_gym.commands`` entry points,
    in the order their packages declare them; one that fails to load is skipped with a
    warning naming it."""
    found, seen = [], set()
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in seen:  # a package found twice on the path
            continue
        seen.add(ep.name)
        try:
            found.append(ep.load())
        except Exception as err:  # one broken plug-in must not take the others down
            warnings.warn(f"{PROG}: the subcommand {ep.name!r} ({ep.value}) could not be "
                          f"loaded: {type(err).__name__}: {err}", RuntimeWarning, stacklevel=2)
    return found


def dispatch(args: argparse.Namespace) -> int:
    """Run a parsed command; returns the exit code (errors go to stderr, no traceback)."""
    from contractile_gym.physics.batch import IntegrationError
    from contractile_gym.run_config import ConfigError

    prog = f"{PROG} {args.command}"
    try:
        return args.func(args)
    except (UsageError, ConfigError) as err:  # ConfigError: a bad config file or key
        print(f"{prog}: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except IntegrationError as err:
        print(f"{prog}: {err}", file=sys.stderr)
        return EXIT_FAILED
    except OSError as err:  # e.g. a full disk while writing
        print(f"{prog}: {err}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def run_subcommand(add: AddSubcommand, argv: Sequence[str]) -> int:
    """Run the one subcommand that ``add`` registers on ``argv`` (its arguments), as
    ``contractile-gym NAME ...`` would: for a module's ``python -m`` entry."""
    parser = argparse.ArgumentParser(prog=PROG)
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    add(subparsers)
    (name,) = subparsers.choices
    return dispatch(parser.parse_args([name, *argv]))
