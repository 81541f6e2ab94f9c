"""The ``contractile-gym`` command line.

Each subcommand is one ``_add_<name>(subparsers)`` function that registers its parser and
sets ``func`` to a handler ``(args) -> exit code``; add it to ``_COMMANDS`` to enable it.

    contractile-gym simulate configs/examples/rigid_disk_drop.yaml --t-end 1 --out run.npz
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from contractile_gym.config import ConfigError
from contractile_gym.physics.system import IntegrationError

PROG = "contractile-gym"

# exit codes
EXIT_OK = 0
EXIT_FAILED = 1  # the run itself failed (the integrator stopped)
EXIT_USAGE = 2  # a bad config or bad arguments (argparse uses 2 too)


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


# --------------------------------------------------------------------------- simulate


def _add_simulate(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("simulate", help="run one body from a YAML config",
                              description="Simulate the run of a config file (docs/config.md) "
                              "and print a summary.")
    p.add_argument("config", metavar="CONFIG.yaml", help="run config (YAML)")
    p.add_argument("--t-end", type=_positive_float, metavar="T",
                   help="simulated time in s (overrides run.t_end)")
    p.add_argument("--tol", type=_positive_float, metavar="TOL",
                   help="integrator tolerance (overrides run.tol)")
    p.add_argument("--out", metavar="run.npz",
                   help="save the trajectory to this .npz file (default: not saved)")
    p.set_defaults(func=_cmd_simulate)


def _cmd_simulate(args: argparse.Namespace) -> int:
    from contractile_gym.simulate import simulate  # the numba core loads only when needed

    traj = simulate(args.config, t_end=args.t_end, tol=args.tol)
    if args.out:
        traj.save_npz(args.out)
    x, y = traj.p0[-1]
    print(f"simulated {traj.t[-1]:.6g} s in {traj.steps_accepted} steps "
          f"({traj.steps_rejected} rejected), wall time {traj.wall_time:.3g} s")
    print(f"energy residual {traj.relative_energy_residual:.3g} of the energy scale "
          f"{traj.energy_scale:.4g} J/m")
    print(f"final position ({x:.6g}, {y:.6g}) m, angle {traj.angle[-1]:.6g} rad, "
          f"min distance {traj.min_distance[-1]:.4g} m")
    if args.out:
        print(f"trajectory ({len(traj.t)} samples) saved to {args.out}")
    return EXIT_OK


# --------------------------------------------------------------------------- main

_COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [_add_simulate]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog=PROG, description="A soft contractile body on a hard support.")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for add in _COMMANDS:
        add(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (errors go to stderr, no traceback)."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as err:
        print(f"{PROG}: config error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except IntegrationError as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return EXIT_FAILED
    except OSError as err:  # e.g. --out in a missing directory
        print(f"{PROG}: {err}", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
