"""The paper's plots of a run, drawn from a :class:`~contractile_gym.simulate.Trajectory`.

Everything needed is in the trajectory (its ``config`` is the normalised run config, with
the named points of its ``plots`` section).  Matplotlib draws off-screen (Agg canvas, no
pyplot, so no global backend is set); the files are PNG.

>>> paths = write_plots(traj, "out/")          # trajectory.png, distances.png, ...
>>> overview(traj, "fig.png", dpi=80)           # one small figure (the gallery's)
>>> write_trajectory_video(traj, "run.mp4")     # pygame renderer; a GIF without ffmpeg

Also the quantities behind the plots: :func:`point_distances` (named points' distances from
the support), :func:`principal_stretches`, :func:`outline_at`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from contractile_gym.physics.model import layout, shapes
from contractile_gym.physics.model.params import BodyModel
from contractile_gym.simulate import Trajectory

__all__ = [
    "PLOT_FILES",
    "material_points",
    "outline_at",
    "outline_indices",
    "overview",
    "plot_distances",
    "plot_drive",
    "plot_energy",
    "plot_rotation",
    "plot_stretches",
    "plot_trajectory",
    "point_distances",
    "principal_stretches",
    "support_frame",
    "write_plots",
    "write_trajectory_video",
]

# file name -> what it shows (write_plots writes those that apply to the run)
PLOT_FILES = {
    "trajectory.png": "centre's path, outlines at selected times, relaxed shape (dashed)",
    "distances.png": "distance of each named point (and of the nearest point) from the support",
    "rotation.png": "rotation angle and angular velocity",
    "stretches.png": "principal stretches of P (soft bodies)",
    "drive.png": "the drive: couple Q and relaxed-shape stretches (driven soft bodies)",
    "energy.png": "energy budget: each term, and the balance residual",
    "overview.png": "trajectory, distances, rotation/stretch/drive, energy in one figure",
}

_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


# --------------------------------------------------------------------------- quantities


def _config(traj: Trajectory) -> dict:
    if not traj.config or "body" not in traj.config:
        raise ValueError("the trajectory has no config (simulate() records one)")
    return traj.config


def _model(traj: Trajectory) -> BodyModel:
    if traj.model is None:
        raise ValueError("the trajectory has no body model (simulate() records one)")
    return traj.model


def _shape(traj: Trajectory) -> shapes.Shape:
    return _model(traj).shape


def _rigid(traj: Trajectory) -> bool:
    return _model(traj).material.rigid


def _drive_kind(traj: Trajectory) -> str:
    return str(_config(traj).get("drive", {}).get("kind", "passive"))


def _title(traj: Trajectory) -> str:
    return str((_config(traj).get("plots") or {}).get("title") or "")


def support_frame(traj: Trajectory) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(point o, unit normal n, unit tangent tau) of the support; tau = n rotated by -90 deg."""
    s = _config(traj).get("support") or {}
    o = np.asarray(s.get("point", [0.0, 0.0]), dtype=float)
    n = np.asarray(s.get("normal", [0.0, 1.0]), dtype=float)
    n = n / np.hypot(*n)
    return o, n, np.array([n[1], -n[0]])


def material_points(traj: Trajectory, ref: np.ndarray) -> np.ndarray:
    """World positions (n, k, 2) of material points ``ref`` (k, 2) (reference, about x0)."""
    ref = np.asarray(ref, dtype=float).reshape(-1, 2)
    return traj.p0[:, None, :] + np.einsum("nij,kj->nki", traj.P, ref)


def point_distances(traj: Trajectory) -> dict[str, np.ndarray]:
    """Distance from the support (n,) of each named point of the config's ``plots.points``."""
    pts = (_config(traj).get("plots") or {}).get("points") or {}
    if not pts:
        return {}
    o, n, _ = support_frame(traj)
    world = material_points(traj, np.array(list(pts.values()), dtype=float))
    d = (world - o) @ n
    return {name: d[:, k] for k, name in enumerate(pts)}


def principal_stretches(mats: np.ndarray) -> np.ndarray:
    """Singular values (n, 2) of 2x2 matrices, largest first (Lambda, lambda of eq. (40))."""
    return np.linalg.svd(np.asarray(mats, dtype=float), compute_uv=False)


def outline_at(traj: Trajectory, i: int, n_points: int = 128, relaxed: bool = False
               ) -> np.ndarray:
    """Closed outline (k+1, 2) of the body at sample ``i`` (the relaxed shape G if asked)."""
    ref = _shape(traj).boundary_points(n_points)
    m = traj.G[i] if relaxed else traj.P[i]
    pts = traj.p0[i] + ref @ m.T
    return np.vstack([pts, pts[:1]])


def outline_indices(traj: Trajectory, times: Sequence[float] | None = None) -> list[int]:
    """Samples nearest the config's ``plots.outline_times`` (default: 6 evenly spaced)."""
    if times is None:
        times = (_config(traj).get("plots") or {}).get("outline_times")
    if not times:
        times = np.linspace(traj.t[0], traj.t[-1], 6)
    idx = [int(np.argmin(np.abs(traj.t - t))) for t in times if t <= traj.t[-1] + 1e-9]
    return sorted(set(idx)) or [0]


# --------------------------------------------------------------------------- panels


def _support_line(ax, traj: Trajectory, lo: np.ndarray, hi: np.ndarray) -> None:
    """The support as a line with a hatched band on the far side, across the box lo..hi."""
    o, n, tau = support_frame(traj)
    corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
    s = (corners - o) @ tau
    a, b = s.min(), s.max()
    p, q = o + a * tau, o + b * tau
    depth = 0.04 * max(hi[0] - lo[0], hi[1] - lo[1], 1e-3)
    band = np.array([p, q, q - depth * n, p - depth * n])
    ax.fill(band[:, 0], band[:, 1], facecolor="0.85", edgecolor="none", hatch="///", zorder=0)
    ax.plot([p[0], q[0]], [p[1], q[1]], color="0.25", lw=1.2, zorder=1)


def plot_trajectory(ax, traj: Trajectory, times: Sequence[float] | None = None,
                    legend: bool = True) -> None:
    """Centre's path, body outlines at selected times and (soft) the relaxed shape."""
    idx = outline_indices(traj, times)
    soft = not _rigid(traj)
    outlines = [outline_at(traj, i) for i in idx]
    pts = np.vstack(outlines + [traj.p0])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.08 * max(hi[0] - lo[0], hi[1] - lo[1])
    lo, hi = lo - pad, hi + pad
    _support_line(ax, traj, lo, hi)
    named = (_config(traj).get("plots") or {}).get("points") or {}
    ref = np.array(list(named.values()), dtype=float).reshape(-1, 2)
    cmap = matplotlib.colormaps["viridis"]
    for k, (i, out) in enumerate(zip(idx, outlines, strict=True)):
        colour = cmap(0.85 * k / max(len(idx) - 1, 1))
        ax.plot(out[:, 0], out[:, 1], color=colour, lw=1.0, label=f"t = {traj.t[i]:.3g} s")
        if soft:
            rel = outline_at(traj, i, relaxed=True)
            ax.plot(rel[:, 0], rel[:, 1], color=colour, lw=0.6, ls="--")
        if len(ref):
            w = traj.p0[i] + ref @ traj.P[i].T
            ax.plot(w[:, 0], w[:, 1], "o", ms=2.5, color=colour)
            if k == 0:
                for name, xy in zip(named, w, strict=True):
                    ax.annotate(name, xy, xytext=(3, 3), textcoords="offset points",
                                fontsize=7)
    if soft:
        ax.plot([], [], color="0.3", lw=0.6, ls="--", label="relaxed shape")
    ax.plot(traj.p0[:, 0], traj.p0[:, 1], color="tab:red", lw=1.0, label="centre")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if legend:
        ax.legend(fontsize=6, loc="best", framealpha=0.7)


def plot_distances(axes, traj: Trajectory, log: bool = False) -> None:
    """Distances from the support: one axes per named point plus the nearest point.

    ``axes`` is a single axes (everything in it; ``log`` for a log scale) or a sequence
    with one axes per named point and a last one for the nearest boundary point.
    """
    dist = point_distances(traj)
    series = list(dist.items()) + [("nearest point", traj.min_distance)]
    d0 = float(_config(traj)["contact"]["d0"])
    if not isinstance(axes, (list, tuple, np.ndarray)):
        ax = axes
        for k, (name, d) in enumerate(series):
            ax.plot(traj.t, d, lw=0.9, color=_COLOURS[k % len(_COLOURS)],
                    ls=":" if name == "nearest point" else "-", label=name)
        ax.axhline(d0, color="0.5", lw=0.6, ls="--", label="d0")
        if log:
            ax.set_yscale("log")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("distance from support (m)")
        ax.legend(fontsize=7, loc="best", framealpha=0.7)
        return
    axes = list(np.ravel(axes))
    if len(axes) != len(series):
        raise ValueError(f"plot_distances needs {len(series)} axes, got {len(axes)}")
    for k, (ax, (name, d)) in enumerate(zip(axes, series, strict=True)):
        ax.plot(traj.t, d, lw=0.9, color=_COLOURS[k % len(_COLOURS)])
        ax.axhline(d0, color="0.5", lw=0.6, ls="--")
        ax.set_ylabel(f"{name} (m)", fontsize=8)
    axes[-1].set_xlabel("t (s)")


def plot_rotation(ax_angle, ax_rate, traj: Trajectory) -> None:
    """Rotation angle theta of P = R(theta) U, and its rate."""
    ax_angle.plot(traj.t, traj.angle, lw=0.9, color="tab:blue")
    ax_angle.set_ylabel("angle (rad)")
    ax_rate.plot(traj.t, traj.angular_velocity, lw=0.9, color="tab:orange")
    ax_rate.set_ylabel("angular velocity (rad/s)")
    ax_rate.set_xlabel("t (s)")


def plot_stretches(ax, traj: Trajectory) -> None:
    """Principal stretches Lambda >= lambda of P (and of G, dashed, when it changes)."""
    s = principal_stretches(traj.P)
    ax.plot(traj.t, s[:, 0], lw=0.9, color="tab:blue", label="Λ (largest)")
    ax.plot(traj.t, s[:, 1], lw=0.9, color="tab:orange", label="λ (smallest)")
    if _drive_kind(traj) != "passive":
        g = principal_stretches(traj.G)
        ax.plot(traj.t, g[:, 0], lw=0.7, ls="--", color="tab:blue", label="relaxed G")
        ax.plot(traj.t, g[:, 1], lw=0.7, ls="--", color="tab:orange")
    ax.axhline(1.0, color="0.5", lw=0.5)
    ax.set_ylabel("principal stretch")
    ax.set_xlabel("t (s)")
    ax.legend(fontsize=7, loc="best", framealpha=0.7)


def plot_drive(ax_q, ax_g, traj: Trajectory) -> None:
    """The drive: Q in the support's frame (n n and n tau parts), and G's stretches."""
    _, n, tau = support_frame(traj)
    q_nn = np.einsum("i,nij,j->n", n, traj.Q, n)
    q_nt = np.einsum("i,nij,j->n", n, traj.Q, tau)
    kind = _drive_kind(traj)
    ax_q.plot(traj.t, q_nn, lw=0.9, color="tab:blue", label="Q·(n⊗n)")
    ax_q.plot(traj.t, q_nt, lw=0.9, color="tab:orange", label="Q·(n⊗τ)")
    ax_q.set_ylabel("Q (Pa)" + (" (reactive)" if kind != "couple" else ""))
    ax_q.legend(fontsize=7, loc="best", framealpha=0.7)
    g = principal_stretches(traj.G)
    ax_g.plot(traj.t, g[:, 0], lw=0.9, color="tab:green", label="G: largest stretch")
    ax_g.plot(traj.t, g[:, 1], lw=0.9, color="tab:red", label="G: smallest")
    g_nn = np.einsum("i,nij,j->n", n, traj.G, n)
    p_nn = np.einsum("i,nij,j->n", n, traj.P, n)
    ax_g.plot(traj.t, g_nn, lw=0.7, ls=":", color="0.3", label="G·(n⊗n)")
    ax_g.plot(traj.t, p_nn, lw=0.7, ls="-.", color="tab:purple", label="P·(n⊗n)")
    ax_g.axhline(1.0, color="0.5", lw=0.5)
    ax_g.set_ylabel("stretch")
    ax_g.set_xlabel("t (s)")
    ax_g.legend(fontsize=6, loc="best", framealpha=0.7, ncol=2)


def plot_energy(ax_terms, ax_residual, traj: Trajectory) -> None:
    """Energy budget since t = 0 (J/m): each term, and the balance residual / scale."""
    terms = {
        "kinetic K": traj.energy_kinetic,
        "gravity U − U0": traj.energy_gravity - traj.energy_gravity[0],
        "elastic Φ": traj.energy_elastic,
        "contact W − W0": traj.energy_contact - traj.energy_contact[0],
        "dissipated": traj.dissipated - traj.dissipated[0],
        "external work": traj.external_work - traj.external_work[0],
    }
    for k, (name, v) in enumerate(terms.items()):
        if np.any(v != 0):
            ax_terms.plot(traj.t, v, lw=0.9, color=_COLOURS[k], label=name)
    ax_terms.set_ylabel("energy (J/m)")
    ax_terms.legend(fontsize=6, loc="best", framealpha=0.7, ncol=2)
    scale = traj.energy_scale
    res = traj.energy_residual / scale if scale > 0 else traj.energy_residual
    if ax_residual is None:
        return
    ax_residual.plot(traj.t, res, lw=0.9, color="k")
    ax_residual.set_ylabel("residual / scale")
    ax_residual.set_xlabel("t (s)")
    ax_residual.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    ax_residual.set_title(f"max |residual| = {traj.relative_energy_residual:.2g} of "
                          f"{scale:.4g} J/m", fontsize=8)


# --------------------------------------------------------------------------- figures


def _figure(width: float, height: float, dpi: float) -> Figure:
    fig = Figure(figsize=(width, height), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _suptitle(fig: Figure, traj: Trajectory, size: float = 9) -> None:
    title = _title(traj)
    if title:
        fig.suptitle(title, fontsize=size)


def _save(fig: Figure, path: Path, colours: int | None = None) -> Path:
    """Write a PNG; with ``colours`` as a palette image of that many colours (small files)."""
    if colours is None:
        fig.savefig(path, format="png")
        return path
    from PIL import Image

    canvas = fig.canvas
    canvas.draw()
    rgb = Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba()
                           ).convert("RGB")
    rgb.quantize(colors=colours, method=Image.Quantize.MEDIANCUT).save(
        path, format="PNG", optimize=True)
    return path


def overview(traj: Trajectory, path: str | Path, dpi: float = 80,
             size: tuple[float, float] = (8.0, 5.6), colours: int | None = None) -> Path:
    """One figure: trajectory, distances (log), rotation / stretches / drive, energy.

    ``colours``: save as a palette PNG of that many colours (the gallery's small files).
    """
    fig = _figure(*size, dpi)
    _suptitle(fig, traj, 9)
    grid = fig.subplots(2, 2)
    plot_trajectory(grid[0, 0], traj)
    plot_distances(grid[0, 1], traj, log=True)
    ax = grid[1, 0]
    if _rigid(traj):
        ax.plot(traj.t, traj.angle, lw=0.9, color="tab:blue", label="angle (rad)")
        ax.plot(traj.t, traj.angular_velocity, lw=0.9, color="tab:orange",
                label="angular velocity (rad/s)")
        ax.set_xlabel("t (s)")
        ax.legend(fontsize=7, loc="best", framealpha=0.7)
    elif _drive_kind(traj) == "passive":
        plot_stretches(ax, traj)
    else:
        s = principal_stretches(traj.P)
        g = principal_stretches(traj.G)
        ax.plot(traj.t, s[:, 0], lw=0.9, color="tab:blue", label="Λ of P")
        ax.plot(traj.t, s[:, 1], lw=0.9, color="tab:orange", label="λ of P")
        ax.plot(traj.t, g[:, 0], lw=0.8, ls="--", color="tab:green", label="largest of G")
        ax.set_ylabel("stretch")
        ax.set_xlabel("t (s)")
        ax.legend(fontsize=7, loc="best", framealpha=0.7)
    plot_energy(grid[1, 1], None, traj)
    grid[1, 1].set_xlabel("t (s)")
    grid[1, 1].set_title(f"energy residual ≤ {traj.relative_energy_residual:.1g} of scale",
                         fontsize=8)
    return _save(fig, Path(path), colours)


def write_plots(traj: Trajectory, out_dir: str | Path, dpi: float = 100) -> list[Path]:
    """Write the paper's plots of ``traj`` into ``out_dir`` (created); returns the paths.

    See :data:`PLOT_FILES`; ``stretches.png`` only for a soft body, ``drive.png`` only for
    a driven one.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []

    fig = _figure(6.4, 5.0, dpi)
    _suptitle(fig, traj)
    plot_trajectory(fig.subplots(), traj)
    paths.append(_save(fig, out / "trajectory.png"))

    n = len(point_distances(traj)) + 1
    fig = _figure(6.4, 1.2 + 1.3 * n, dpi)
    _suptitle(fig, traj)
    plot_distances(list(np.ravel(fig.subplots(n, 1, sharex=True))), traj)
    paths.append(_save(fig, out / "distances.png"))

    fig = _figure(6.4, 4.2, dpi)
    _suptitle(fig, traj)
    plot_rotation(*fig.subplots(2, 1, sharex=True), traj)
    paths.append(_save(fig, out / "rotation.png"))

    if not _rigid(traj):
        fig = _figure(6.4, 3.2, dpi)
        _suptitle(fig, traj)
        plot_stretches(fig.subplots(), traj)
        paths.append(_save(fig, out / "stretches.png"))
        if _drive_kind(traj) != "passive":
            fig = _figure(6.4, 4.6, dpi)
            _suptitle(fig, traj)
            plot_drive(*fig.subplots(2, 1, sharex=True), traj)
            paths.append(_save(fig, out / "drive.png"))

    fig = _figure(6.4, 4.6, dpi)
    _suptitle(fig, traj)
    plot_energy(*fig.subplots(2, 1, sharex=True), traj)
    paths.append(_save(fig, out / "energy.png"))

    paths.append(overview(traj, out / "overview.png", dpi=dpi))
    return paths


# --------------------------------------------------------------------------- video


def write_trajectory_video(traj: Trajectory, path: str | Path, fps: float = 25.0,
                           width: int = 480, height: int = 320,
                           pixels_per_meter: float = 120.0, caption: str | None = None,
                           trace: bool = True) -> Path:
    """Render the run with :mod:`contractile_gym.rendering` and write an MP4 (GIF fallback).

    Frames are the samples nearest each 1/fps of simulated time (real-time playback; a
    run sampled more coarsely than 1/fps plays at its own sampling rate).  Returns the
    path written (``.gif`` when no MP4 encoder is available).
    """
    from contractile_gym.rendering import Renderer, scene_from_state, write_video

    model = _model(traj)
    _, iprm, verts, _ = model.pack(alpha_r=float(traj.parameters[0, layout.P_ALPHA_R]))
    dt = float(np.median(np.diff(traj.t))) if len(traj.t) > 1 else 1.0
    stride = max(1, int(round(1.0 / (fps * dt))))
    play_fps = 1.0 / (stride * dt) if len(traj.t) > 1 else fps
    if caption is None:
        caption = _title(traj).split(":")[0]
    renderer = Renderer(width=width, height=height, pixels_per_meter=pixels_per_meter,
                        render_mode="rgb_array", fps=play_fps, follow=True)

    def frames():
        for i in range(0, len(traj.t), stride):
            # the sample's own parameters: the weight arrow follows a ramped density
            scene = scene_from_state(model, traj.states[i], traj.observations[i],
                                     trace=traj.p0[:i + 1] if trace else None,
                                     time=float(traj.t[i]), caption=caption,
                                     packed=(traj.parameters[i], iprm, verts))
            yield renderer.render(scene)

    try:
        return write_video(frames(), path, fps=play_fps)
    finally:
        renderer.close()
