"""The ``contractile-gym`` command line.

Each subcommand is one ``_add_<name>(subparsers)`` function that registers its parser and
sets ``func`` to a handler ``(args) -> exit code``; add it to ``_COMMANDS`` to enable it.

    contractile-gym simulate configs/examples/rigid_disk_drop.yaml --t-end 1 --out run.npz
    contractile-gym simulate fig4_friction --out out/ --video     # a bundled scenario
    contractile-gym scenarios
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from contractile_gym.config import ConfigError
from contractile_gym.physics.batch import IntegrationError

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
    p = subparsers.add_parser(
        "simulate", help="run one body from a YAML config or a bundled scenario",
        description="Simulate the run of a config file (docs/config.md) or of a bundled "
        "scenario (see 'contractile-gym scenarios') and print a summary.  --out DIR writes "
        "DIR/run.npz and the paper's plots (PNG); --out FILE.npz writes just the "
        "trajectory.")
    p.add_argument("config", metavar="CONFIG",
                   help="run config (YAML file) or a scenario name, e.g. fig4_friction")
    p.add_argument("--t-end", type=_positive_float, metavar="T",
                   help="simulated time in s (overrides run.t_end)")
    p.add_argument("--tol", type=_positive_float, metavar="TOL",
                   help="integrator tolerance (overrides run.tol)")
    p.add_argument("--out", metavar="DIR|run.npz",
                   help="a folder for run.npz and the plots, or a .npz file for the "
                   "trajectory alone (default: nothing saved)")
    p.add_argument("--video", action="store_true",
                   help="also write a video of the motion (DIR/run.mp4, or beside the .npz; "
                   "a GIF where no MP4 encoder is present); needs --out")
    p.add_argument("--fps", type=_positive_float, default=25.0,
                   help="video frames per second of simulated time (default 25)")
    p.set_defaults(func=_cmd_simulate)


def _cmd_simulate(args: argparse.Namespace) -> int:
    from contractile_gym.scenarios import resolve_config
    from contractile_gym.simulate import simulate  # the numba core loads only when needed

    if args.video and not args.out:
        raise ConfigError("--video needs --out (a folder, or a .npz file beside which the "
                          "video is written)")
    config = resolve_config(args.config)
    traj = simulate(config, t_end=args.t_end, tol=args.tol)
    x, y = traj.p0[-1]
    print(f"simulated {traj.t[-1]:.6g} s in {traj.steps_accepted} steps "
          f"({traj.steps_rejected} rejected), wall time {traj.wall_time:.3g} s")
    print(f"energy residual {traj.relative_energy_residual:.3g} of the energy scale "
          f"{traj.energy_scale:.4g} J/m")
    print(f"final position ({x:.6g}, {y:.6g}) m, angle {traj.angle[-1]:.6g} rad, "
          f"min distance {traj.min_distance[-1]:.4g} m")
    if not args.out:
        return EXIT_OK
    out = Path(args.out)
    if out.suffix.lower() == ".npz":
        npz, folder = out, None
    else:
        folder = out
        folder.mkdir(parents=True, exist_ok=True)
        npz = folder / "run.npz"
    traj.save_npz(npz)
    print(f"trajectory ({len(traj.t)} samples) saved to {npz}")
    if folder is not None:
        from contractile_gym.plots import write_plots

        paths = write_plots(traj, folder)
        print(f"plots saved to {folder}: {', '.join(p.name for p in paths)}")
    if args.video:
        from contractile_gym.plots import write_trajectory_video

        target = npz.with_suffix(".mp4")
        written = write_trajectory_video(traj, target, fps=args.fps)
        print(f"video saved to {written}")
    return EXIT_OK


# --------------------------------------------------------------------------- scenarios


def _add_scenarios(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "scenarios", help="list the bundled scenarios (the paper's runs)",
        description="List the bundled scenarios, one line each: name and description.  "
        "Run one with 'contractile-gym simulate NAME --out DIR'.")
    p.set_defaults(func=_cmd_scenarios)


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from contractile_gym.scenarios import scenario_names, scenario_title

    names = scenario_names()
    width = max(len(n) for n in names)
    for name in names:
        print(f"{name:<{width}}  {scenario_title(name)}")
    return EXIT_OK


# agents' subcommands: (help, description); each contractile_gym.agents.NAME module
# has build_parser/run
_AGENT_COMMANDS = {
    "train": ("train PPO from an agent config (configs/agents/*.yaml)",
              "Train a controller with PPO on the native vector environment; the run folder "
              "gets the model, normalisation statistics, logs and checkpoints."),
    "evaluate": ("evaluate a run, a model or a paper gait (baseline:fig9|fig8)",
                 "Deterministic episodes with distance, peak clearance, speed, energy and "
                 "cost of transport; optional video and learning curve."),
    "quickstart": ("train a crawler briefly and compare it with the Fig. 9 gait",
                   "Train PPO for a short budget, evaluate it beside the paper's Fig. 9 gait, "
                   "and write a video and the learning curve."),
}


def _agent_command(name: str) -> Callable[[argparse._SubParsersAction], None]:
    """The ``add`` function of the agents' subcommand ``name``."""

    def add(subparsers: argparse._SubParsersAction) -> None:
        import importlib

        module = importlib.import_module(f"contractile_gym.agents.{name}")
        help_, description = _AGENT_COMMANDS[name]
        p = subparsers.add_parser(name, help=help_, description=description)
        module.build_parser(p)
        p.set_defaults(func=module.run)

    return add


# --------------------------------------------------------------------------- main

_COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    _add_simulate, _add_scenarios, *(_agent_command(name) for name in _AGENT_COMMANDS)]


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
