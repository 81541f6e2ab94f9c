"""The ``contractile-gym`` command line.

Each subcommand is one ``add_subcommand(subparsers)`` function that registers its parser
and sets ``func`` to a handler ``(args) -> exit code``: the two here (``simulate``,
``scenarios``) and those of the installed entry points of ``contractile_gym.commands``
(the agents' ``train``, ``evaluate``, ``benchmark``, ``sweep``, ``quickstart``: see
:mod:`contractile_gym.commands`).

    contractile-gym simulate configs/examples/rigid_disk_drop.yaml --t-end 1 --out run.npz
    contractile-gym simulate fig4_friction --out out/ --video     # a bundled scenario
    contractile-gym scenarios
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from contractile_gym import __version__
from contractile_gym.cli_args import (
    PROG,
    HelpFormatter,
    UsageError,
    check_output_file,
    check_parent,
    check_writable,
    path_arg,
)
from contractile_gym.cli_args import positive_float as _positive_float
from contractile_gym.commands import (
    ENTRY_POINT_GROUP,
    EXIT_OK,
    EXIT_USAGE,
    AddSubcommand,
    dispatch,
    installed_subcommands,
)
from contractile_gym.run_config import ConfigError

# --------------------------------------------------------------------------- simulate


def _add_simulate(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "simulate", help="run one body from a YAML config or a bundled scenario",
        description="Simulate the run of a config file (docs/config.md) or of a bundled "
        "scenario (see 'contractile-gym scenarios') and print a summary.  --out DIR writes "
        "DIR/run.npz and the paper's plots (PNG); --out FILE.npz writes just the "
        "trajectory.", formatter_class=HelpFormatter)
    p.add_argument("config", metavar="CONFIG",
                   help="run config (YAML file) or a scenario name, e.g. fig4_friction")
    p.add_argument("--t-end", type=_positive_float, metavar="T",
                   help="simulated time in s (overrides run.t_end)")
    p.add_argument("--tol", type=_positive_float, metavar="TOL",
                   help="integrator tolerance (overrides run.tol)")
    p.add_argument("--out", metavar="DIR|run.npz", type=path_arg,
                   help="a folder for run.npz and the plots, or a .npz file for the "
                   "trajectory alone (default: nothing saved)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the run.npz (and plots, video) of an earlier run at --out")
    p.add_argument("--video", action="store_true",
                   help="also write a video of the motion (DIR/run.mp4, or beside the .npz; "
                   "a GIF where no MP4 encoder is present); needs --out")
    p.add_argument("--fps", type=_positive_float, default=25.0,
                   help="video frames per second of simulated time")
    p.set_defaults(func=_cmd_simulate)


def _simulate_outputs(out: str, video: bool, overwrite: bool = False
                      ) -> tuple[Path, Path | None, Path | None]:
    """(npz, folder or None, video or None) of ``--out``, checked before the run: the
    location can be written, and an earlier run there is replaced only with
    ``overwrite``."""
    path = Path(out)
    if path.suffix.lower() == ".npz":  # any case: x.NPZ is the file x.NPZ
        npz = check_output_file("--out", path, [".npz"])
        folder = None
    else:
        if path.exists() and not path.is_dir():
            raise UsageError(f"--out {out!r} is a file, not a folder (a trajectory file "
                             "must end in .npz)")
        check_parent("--out", path / "run.npz")
        folder, npz = path, path / "run.npz"
        if npz.is_symlink() or npz.is_dir():
            raise UsageError(f"--out {out!r}: {str(npz)!r} is a symbolic link or a folder; "
                             "refusing to write through it")
    if npz.exists() and not overwrite:
        raise UsageError(f"--out {out!r}: {str(npz)!r} exists already (an earlier run); pass "
                         "--overwrite to replace it, or choose another --out")
    # a location that cannot be written must fail now, not after the whole simulation
    check_writable("--out", npz)
    target = None
    if video:
        target = npz.with_suffix(".mp4")
        for candidate in (target, target.with_suffix(".gif")):  # the GIF fallback too
            if candidate.is_symlink() or candidate.is_dir():
                raise UsageError(f"--video: {str(candidate)!r} is a symbolic link or a "
                                 "folder; refusing to write through it")
    return npz, folder, target


def _refuse_agent_config(path: Path) -> None:
    """An agent config (env_id, ppo, ...) is for 'train', a sweep config (env_id, space, ...)
    for 'sweep'; say so instead of 'unknown key'."""
    from contractile_gym.yaml_reader import read_yaml

    data = read_yaml(path)
    if isinstance(data, dict) and "env_id" in data and "space" in data:
        raise UsageError(f"CONFIG {str(path)!r} is a sweep config (it has env_id and space); "
                         f"run it with 'contractile-gym sweep {path}', or pass a run config "
                         "(docs/config.md) or a scenario name")
    if isinstance(data, dict) and "env_id" in data:
        raise UsageError(f"CONFIG {str(path)!r} is an agent config (it has env_id); run it "
                         f"with 'contractile-gym train {path}', or pass a run config "
                         "(docs/config.md) or a scenario name")


def _cmd_simulate(args: argparse.Namespace) -> int:
    from contractile_gym.run_config import load_config
    from contractile_gym.scenarios import resolve_config
    from contractile_gym.simulate import simulate  # the numba core loads only when needed

    # every argument is checked before the run starts
    if args.video and not args.out:
        raise UsageError("--video needs --out (a folder, or a .npz file beside which the "
                         "video is written)")
    npz, folder, video = _simulate_outputs(args.out, args.video, args.overwrite) if (
        args.out) else (None, None, None)
    try:
        path = resolve_config(args.config)
    except ConfigError:
        if Path(args.config).is_dir():  # resolve_config would call it "no such file"
            raise UsageError(f"CONFIG {args.config!r} is a folder, not a config file; pass "
                             "a run config (YAML file, docs/config.md) or a scenario name "
                             "(see 'contractile-gym scenarios')") from None
        raise
    _refuse_agent_config(path)
    config = load_config(path).with_run(t_end=args.t_end, tol=args.tol)
    traj = simulate(config)
    x, y = traj.p0[-1]
    print(f"simulated {traj.t[-1]:.6g} s in {traj.steps_accepted} steps "
          f"({traj.steps_rejected} rejected), wall time {traj.wall_time:.3g} s for the "
          "stepping loop (with a cold cache, the stepper's compilation included; start-up "
          "and writing not)")
    print(f"energy residual {traj.relative_energy_residual:.3g} of the energy scale "
          f"{traj.energy_scale:.4g} J/m")
    print(f"final position ({x:.6g}, {y:.6g}) m, angle {traj.angle[-1]:.6g} rad, "
          f"min distance {traj.min_distance[-1]:.4g} m")
    if npz is None:
        return EXIT_OK
    npz.parent.mkdir(parents=True, exist_ok=True)
    with open(npz, "wb") as f:  # a file object: numpy would append .npz to "x.NPZ"
        traj.save_npz(f)
    print(f"trajectory ({len(traj.t)} samples) saved to {npz}")
    if folder is not None:
        from contractile_gym.plots import write_plots

        paths = write_plots(traj, folder)
        print(f"plots saved to {folder}: {', '.join(p.name for p in paths)}")
    if video is not None:
        from contractile_gym.plots import write_trajectory_video

        written = write_trajectory_video(traj, video, fps=args.fps)
        print(f"video saved to {written}")
    return EXIT_OK


# --------------------------------------------------------------------------- scenarios


def _add_scenarios(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "scenarios", help="list the bundled scenarios (the paper's runs)",
        description="List the bundled scenarios, one line each: name and description.  "
        "Run one with 'contractile-gym simulate NAME --out DIR'.", formatter_class=HelpFormatter)
    p.set_defaults(func=_cmd_scenarios)


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from contractile_gym.scenarios import scenario_names, scenario_title

    names = scenario_names()
    width = max(len(n) for n in names)
    for name in names:
        print(f"{name:<{width}}  {scenario_title(name)}")
    return EXIT_OK


# --------------------------------------------------------------------------- main

BUILTIN_COMMANDS: list[AddSubcommand] = [_add_simulate, _add_scenarios]
BUILTIN_NAMES = ("simulate", "scenarios")
NOT_INSTALLED = (f"no {ENTRY_POINT_GROUP} entry points are installed, so the agents' "
                 "subcommands (train, evaluate, ...) are missing: reinstall the package "
                 "(pip install -e . in a clone)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog=PROG, description="A soft contractile body on a hard support.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}",
                        help="print the version and exit")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    installed = installed_subcommands()
    if not installed:  # an install whose metadata predates the entry points
        parser.epilog = NOT_INSTALLED
    for add in [*BUILTIN_COMMANDS, *installed]:
        add(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (errors go to stderr, no traceback)."""
    parser = build_parser()
    command = argv_command(argv)
    if parser.epilog == NOT_INSTALLED and command not in (None, *BUILTIN_NAMES):
        print(f"{PROG}: error: {NOT_INSTALLED}", file=sys.stderr)
        return EXIT_USAGE
    return dispatch(parser.parse_args(argv))


def argv_command(argv: Sequence[str] | None) -> str | None:
    """The subcommand named on the command line (its first word not an option)."""
    words = sys.argv[1:] if argv is None else list(argv)
    return next((w for w in words if not w.startswith("-")), None)


if __name__ == "__main__":
    sys.exit(main())
