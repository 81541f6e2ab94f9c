"""A training run's learning curve (its ``progress.csv``) as a figure or a PNG."""

from __future__ import annotations

from pathlib import Path


def learning_curve_figure(rows: list[dict[str, str]], title: str = ""):
    """The figure of a run's progress.csv rows: the mean return of the last 100 episodes
    (SB3's ``rollout/ep_rew_mean``) against timesteps, or a message while no episode
    has finished."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import EngFormatter, MaxNLocator

    pts = [(float(r["time/total_timesteps"]), float(r["rollout/ep_rew_mean"]))
           for r in rows if r.get("rollout/ep_rew_mean") not in (None, "")]
    fig = Figure(figsize=(5, 3.2), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    if pts:
        ax.plot(*zip(*pts, strict=True), marker=".", lw=1.0)
    else:
        steps = max((float(r.get("time/total_timesteps") or 0) for r in rows), default=0.0)
        ax.text(0.5, 0.5, f"no episode has finished yet\n({steps:,.0f} timesteps trained)",
                ha="center", va="center", transform=ax.transAxes, fontsize=9, color="0.3")
    ax.xaxis.set_major_formatter(EngFormatter())  # 1M, not 1000000: labels stay apart
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel("timesteps")
    ax.set_ylabel("mean return (last 100 episodes)")
    ax.set_title(title, fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_learning_curve(run_dir: str | Path, out: str | Path) -> Path:
    """Write the learning curve of a run (see :func:`learning_curve_figure`)."""
    import csv

    with open(Path(run_dir) / "progress.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    fig = learning_curve_figure(rows, Path(run_dir).name)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    return out
