"""The paper's runs (Figs. 3-9) as bundled scenarios: each must show what the paper describes.

Every scenario is run (shortened where the behaviour appears early) and the behaviour the
paper describes (docs/physics.md, The paper's runs) is asserted in numbers; every run's
energy-balance residual must stay below 1e-5 of its energy scale.  Then the plots, the
video and the CLI.  The measured values quoted in the comments are those of the committed
configs (tol as in each file).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from contractile_gym.cli import main
from contractile_gym.physics.model import layout
from contractile_gym.plots import (
    material_points,
    overview,
    point_distances,
    principal_stretches,
    write_plots,
    write_trajectory_video,
)
from contractile_gym.run_config import ConfigError, load_config
from contractile_gym.scenarios import (
    SCENARIOS,
    load_scenario,
    resolve_config,
    scenario_dir,
    scenario_names,
    scenario_path,
    scenario_title,
)
from contractile_gym.simulate import Trajectory, simulate

RESIDUAL_BOUND = 1e-5  # the core issue's bound on |energy residual| / energy scale
D0 = 0.002
G = 9.81
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@functools.cache
def run(name: str, t_end: float | None = None) -> Trajectory:
    """A scenario's trajectory (cached: several tests look at the same run)."""
    traj = simulate(scenario_path(name), t_end=t_end)
    assert traj.status == "ok"
    return traj


def assert_energy_balance(traj: Trajectory) -> None:
    assert traj.relative_energy_residual < RESIDUAL_BOUND, traj.relative_energy_residual


def first(mask: np.ndarray, start: int = 0) -> int:
    """Index of the first True at or after ``start`` (fails if none)."""
    hits = np.flatnonzero(mask[start:])
    assert hits.size, "expected event never happened"
    return start + int(hits[0])


def path_length(xy: np.ndarray) -> float:
    return float(np.sum(np.hypot(*np.diff(xy, axis=0).T)))


def spectral_peak(t: np.ndarray, x: np.ndarray, f_min: float) -> float:
    """Frequency (Hz) of the largest Hann-windowed Fourier amplitude above f_min."""
    dt = t[1] - t[0]
    f = np.fft.rfftfreq(len(x), dt)
    amp = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(len(x))))
    sel = f > f_min
    return float(f[sel][np.argmax(amp[sel])])


def decay_rate(t: np.ndarray, s: np.ndarray, window: float = 0.25) -> float:
    """Exponential decay rate (1/s) of the peak-to-peak amplitude of s, over windows."""
    starts = np.arange(t[0], t[-1] - window + 1e-9, window)
    amp = np.array([np.ptp(s[(t >= a) & (t < a + window)]) for a in starts])
    return float(-np.polyfit(starts + window / 2, np.log(amp), 1)[0])


def shear_frequency(c1: float, rho: float, radius: float) -> float:
    """Free shear-mode frequency of a disk (Hz): omega^2 = 16 c1 / (rho R^2) (README)."""
    return math.sqrt(16 * c1 / (rho * radius**2)) / (2 * math.pi)


# --------------------------------------------------------------------------- the files


def test_the_twelve_scenarios_are_bundled():
    assert len(SCENARIOS) == 12 == len(set(SCENARIOS))
    assert scenario_names() == list(SCENARIOS)
    on_disk = {p.stem for p in scenario_dir().glob("*.yaml")}
    assert on_disk == set(SCENARIOS)


@pytest.mark.parametrize("name", SCENARIOS)
def test_scenario_loads_and_documents_itself(name):
    cfg = load_scenario(name)
    assert cfg.plots.title and cfg.plots.points
    assert scenario_title(name) == cfg.plots.title
    text = scenario_path(name).read_text()
    assert text.startswith("# Paper Fig. ")  # which figure it reproduces
    assert "legible" in text.lower()  # and what the paper gives vs what was chosen
    again = load_config(cfg.data)  # the normalised form is a config of the same run
    np.testing.assert_array_equal(again.state0, cfg.state0)
    assert again.data == cfg.data


def test_resolve_config():
    assert resolve_config("fig9_crawl") == scenario_path("fig9_crawl")
    assert resolve_config("fig9_crawl.yaml") == scenario_path("fig9_crawl")
    path = scenario_path("fig3_friction")
    assert resolve_config(str(path)) == path  # an existing file wins
    with pytest.raises(ConfigError, match="fig10"):
        resolve_config("fig10")
    with pytest.raises(ConfigError, match="unknown scenario"):
        scenario_path("nope")


# --------------------------------------------------------------------------- Fig. 3


def test_fig3_frictionless_centre_moves_vertically_while_edge_a_slides():
    tr = run("fig3_frictionless")
    assert_energy_balance(tr)
    x = tr.p0[:, 0]
    assert np.max(np.abs(x - x[0])) <= 1e-9
    a = material_points(tr, [[-0.5, -0.5]])[:, 0]
    assert a[-1, 0] - a[0, 0] < -0.4  # A slides leftward (measured -0.494 m)
    # it falls clockwise onto its face and settles flat at d0, above A's start height
    assert tr.angle[0] > 0.77 and np.all(np.diff(tr.angle[tr.t < 0.85]) < 0)
    d = point_distances(tr)
    assert abs(tr.angle[-1]) < 1e-6
    for name in ("A", "B"):
        assert abs(d[name][-1] - D0) < 1e-6
    assert d["A"][0] < 0.8 * d["A"][-1]  # started at 0.723 mm


def test_fig3_friction_edge_a_does_not_slide_and_centre_path_is_longer():
    tr, free = run("fig3_friction"), run("fig3_frictionless")
    assert_energy_balance(tr)
    a = material_points(tr, [[-0.5, -0.5]])[:, 0]
    assert np.max(np.abs(a[:, 0] - a[0, 0])) < 0.01  # < 1 % of L (measured 5.8 mm)
    assert path_length(tr.p0) > 1.5 * path_length(free.p0)  # 0.61 m vs 0.26 m
    d, d_free = point_distances(tr), point_distances(free)
    impact = first(d["B"] < 0.01)
    assert tr.t[impact] > tr.t[first(d_free["B"] < 0.01)] + 0.3  # 1.76 s vs 0.88 s
    # rocking that fades: A lifts off after B lands, then both settle flat at d0
    assert np.max(d["A"][impact:]) > 5 * D0
    assert abs(tr.angle[-1]) < 1e-6 and abs(d["A"][-1] - D0) < 1e-6


# --------------------------------------------------------------------------- Fig. 4


def test_fig4_frictionless_bounces_without_spin():
    tr = run("fig4_frictionless")
    assert_energy_balance(tr)
    np.testing.assert_allclose(tr.v0[:, 0], 5.0, rtol=1e-12)
    assert np.max(np.abs(tr.angular_velocity)) < 1e-12
    impact = first(tr.min_distance < 3 * D0)
    assert np.max(tr.min_distance[impact:]) > 5 * D0  # it bounces (13 mm)


def test_fig4_friction_starts_rolling_at_first_impact():
    tr, free = run("fig4_friction"), run("fig4_frictionless")
    assert_energy_balance(tr)
    radius = 0.5
    impact = first(tr.min_distance < 3 * D0)
    after = first(tr.min_distance > 5 * D0, impact)  # in the air after the first impact
    u, omega = tr.v0[after, 0], tr.angular_velocity[after]
    falling = (tr.t < tr.t[impact]) & (tr.min_distance > 0.02)
    assert np.max(np.abs(tr.angular_velocity[falling])) < 0.02 * abs(omega)  # spin jumps
    assert u < 0.8 * 5.0  # the horizontal speed drops (to 3.27 m/s)
    assert abs(-omega * radius / u - 1) < 0.1  # spin jumps to the rolling value u/R
    # friction leaves the vertical motion as it is without friction
    assert np.max(np.abs(tr.p0[:, 1] - free.p0[:, 1])) < 1e-6  # measured 4e-9 m
    # the spin then decays (faster than the paper's "slowly": see fig4_friction.yaml)
    i1, i3 = first(tr.t >= 1.0), first(tr.t >= 3.0)
    tau = (tr.t[i3] - tr.t[i1]) / math.log(tr.angular_velocity[i1] / tr.angular_velocity[i3])
    assert 0.4 < tau < 1.5  # e-folding time, measured 0.74 s


# --------------------------------------------------------------------------- Fig. 5


def adhesion_limits(cfg) -> tuple[float, float]:
    """(d*, rho_c): distance of a flat face's largest adhesive pull and the density it holds.

    Per unit length of face: pull(d) = beta_a d^-nu_a - (alpha_r + beta_r) d^-nu_r;
    a square of edge L and density rho weighs rho g L^2.
    """
    c = cfg.model.contact
    d = np.geomspace(5e-4, 1e-2, 200_001)
    pull = c.beta_a * d ** -c.nu_a - (cfg.alpha_r + c.beta_r) * d ** -c.nu_r
    k = int(np.argmax(pull))
    edge = cfg.model.shape.size
    return float(d[k]), float(pull[k] * edge / (G * edge**2))


def test_fig5_ceiling_sticks_then_detaches_when_density_passes_threshold():
    cfg = load_scenario("fig5_ceiling")
    tr = run("fig5_ceiling")
    assert_energy_balance(tr)
    d_star, rho_c = adhesion_limits(cfg)
    rho = np.array([cfg.density_ramp.density(cfg.model.material.density, t) for t in tr.t])
    capture = first(tr.min_distance < 1.5e-3)  # it arrives at ~0.2 s
    i0 = first(tr.t >= 0.3)  # settled (the ramp starts at 0.5 s)
    i_c = first(rho >= rho_c)  # the density passes the largest pull (5.53e4 kg/m^3)
    release = first(tr.min_distance > 1.5 * d_star, capture)
    # stuck without bouncing back, near the adhesive equilibrium (1.12 mm ... d* = 1.29 mm)
    assert tr.t[capture] < tr.t[i0] and release > i_c
    assert np.all(tr.min_distance[capture:release] < 1.5 * d_star)
    assert np.all(tr.min_distance[i0:i_c] < 1.02 * d_star)
    assert np.all(tr.min_distance[i0:i_c] > 1.1e-3)
    # friction has stopped the sideways slide (0.2 m/s at the throw)
    assert abs(tr.v0[i0, 0]) < 1e-6
    assert np.ptp(tr.p0[i0:release, 0]) < 1e-6
    # it detaches once the ramped density has passed the threshold
    assert rho[release] <= 1.1 * rho_c  # measured 5.70e4 (1.03 rho_c)
    assert tr.min_distance[-1] > 0.5  # and falls


def test_fig5_wall_friction_holds_until_it_suddenly_detaches():
    cfg = load_scenario("fig5_wall")
    tr = run("fig5_wall")
    assert_energy_balance(tr)
    d_star, rho_c = adhesion_limits(cfg)
    rho = np.array([cfg.density_ramp.density(cfg.model.material.density, t) for t in tr.t])
    d = point_distances(tr)
    capture = first(tr.min_distance < 1.5e-3)  # it arrives at ~0.04 s
    i0 = first(tr.t >= 0.3)  # settled (the ramp starts at 0.5 s)
    release = first(d["A"] > 3e-3, i0)  # the top corner peels off
    stuck = slice(i0, release)
    assert tr.t[capture] < 0.3 and tr.t[release] > 1.5
    assert np.all(tr.min_distance[capture:release] < 1.5 * d_star)
    assert np.all(tr.min_distance[stuck] < 1.02 * d_star)
    # friction holds it: it slides down the wall by less than 2 mm while stuck (1.1 mm)
    assert np.ptp(tr.p0[stuck, 1]) < 2e-3
    # the weight's couple peels it off at a density below the ceiling's threshold
    assert 0.5 * rho_c < rho[release] < rho_c  # measured 4.1e4 (0.75 rho_c)
    assert d["A"][release] > d["B"][release]  # top corner first
    assert tr.angle[-1] < -1.0  # turning clockwise as it falls
    assert tr.p0[-1, 1] < tr.p0[release, 1] - 1.0


# --------------------------------------------------------------------------- Fig. 6-7


def test_fig6_bottom_point_vibrates_at_the_shear_frequency():
    cfg = load_scenario("fig6_soft_low_viscosity")
    tr = run("fig6_soft_low_viscosity")
    assert_energy_balance(tr)
    m = cfg.model.material
    f_shear = shear_frequency(m.c1, m.density, cfg.model.shape.radius)  # 15.6 Hz
    d = point_distances(tr)
    peak = spectral_peak(tr.t, d["B"], f_min=0.4 * f_shear)
    assert abs(peak / f_shear - 1) < 0.1  # measured 14.7 Hz
    # the centre bounces (rebounds ~0.17 m) while B bounces several times per impact
    touch = np.flatnonzero(np.diff((d["B"] < 2 * D0).astype(int)) == 1)
    first_contact = tr.t[touch] < tr.t[touch[0]] + 0.1
    assert np.count_nonzero(first_contact) >= 2
    rebound = first(d["C"] > 0.5 + 0.05, touch[0])
    assert tr.t[rebound] - tr.t[touch[0]] < 0.2


def test_fig6_high_viscosity_damps_at_least_three_times_faster():
    low, high = run("fig6_soft_low_viscosity"), run("fig6_soft_high_viscosity")
    assert_energy_balance(high)
    rates = []
    for tr in (low, high):
        s = principal_stretches(tr.P)
        rates.append(decay_rate(tr.t, s[:, 0] - s[:, 1]))
    r_low, r_high = rates  # measured -0.04 (re-excited by the bounces) and 2.25 1/s
    assert r_high > 1.0
    assert r_high > 3 * max(r_low, 0.0)
    # the bounces die out too: the centre's last rebound is far lower
    assert np.ptp(high.p0[high.t > 2.0, 1]) < 0.1 * np.ptp(low.p0[low.t > 2.0, 1])


def test_fig7_rolls_left_bounces_and_vibrates_faster_than_fig6():
    cfg = load_scenario("fig7_soft_rolling")
    tr, fig6 = run("fig7_soft_rolling"), run("fig6_soft_low_viscosity")
    assert_energy_balance(tr)
    impact = first(tr.min_distance < 3 * D0)
    after = first(tr.min_distance > 10 * D0, impact)  # in the air after the first impact
    u, omega = tr.v0[after, 0], tr.angular_velocity[after]
    assert u < 0 and omega > 0  # leftward, counter-clockwise
    assert abs(omega * 0.5 / -u - 1) < 0.1  # rolling (measured 0.96)
    assert tr.p0[-1, 0] < -1.0  # rolled left (-1.38 m in 2 s)
    # bounces a few times: separate flights with the lowest point above 10 d0
    up = tr.min_distance > 10 * D0
    flights = np.count_nonzero(np.diff(up.astype(int)) == 1)
    assert flights >= 3

    def vertical_stretch(traj):
        b = traj.P @ np.transpose(traj.P, (0, 2, 1))
        return np.sqrt(b[:, 1, 1])

    m = cfg.model.material
    f_shear = shear_frequency(m.c1, m.density, cfg.model.shape.radius)  # 31.2 Hz
    f7 = spectral_peak(tr.t, vertical_stretch(tr), f_min=6.0)
    f6 = spectral_peak(fig6.t, vertical_stretch(fig6), f_min=6.0)
    assert abs(f7 / f_shear - 1) < 0.1  # measured 31.0 Hz
    assert f7 > 1.7 * f6  # vibrates faster (Fig. 6: 14.7 Hz)

    def bounce_interval(traj):
        low = np.flatnonzero(traj.min_distance < 2 * D0)
        starts = low[np.r_[True, np.diff(traj.t[low]) > 0.1]]
        return traj.t[starts[1]] - traj.t[starts[0]]

    assert abs(bounce_interval(tr) / bounce_interval(fig6) - 1) < 0.25  # 0.38 vs 0.43 s


# --------------------------------------------------------------------------- Fig. 8-9


def test_fig8_couple_makes_the_body_jump():
    cfg = load_scenario("fig8_couple_jump")
    tr = run("fig8_couple_jump", 0.6)
    assert_energy_balance(tr)
    rest = tr.min_distance[0]
    assert abs(rest - 1.29e-3) < 2e-5
    assert np.max(tr.min_distance) > 3 * rest  # measured 6.7 cm, 52x, at t = 0.32 s
    assert np.max(tr.min_distance) > 10 * D0
    # the relaxed shape pulses vertically: G = diag(1/gamma, gamma), 1 <= gamma <= e^(2A)
    d = cfg.model.drive
    a = -d.qa_a / cfg.model.material.mu_v / d.omega
    np.testing.assert_allclose(tr.G[:, 1, 1].max(), math.exp(2 * a), rtol=2e-3)
    assert tr.G[:, 1, 1].min() > 1 - 1e-3
    assert np.max(np.abs(tr.G[:, 0, 1])) < 1e-6
    np.testing.assert_allclose(tr.G[:, 0, 0] * tr.G[:, 1, 1], 1.0, atol=1e-6)


def test_fig9_crawls_left_with_friction():
    tr = run("fig9_crawl")
    assert_energy_balance(tr)
    assert tr.t[-1] == 10.0
    assert tr.p0[-1, 0] - tr.p0[0, 0] < -1.0  # measured -1.59 m
    assert tr.angle[-1] > 1.0  # rolling left (counter-clockwise) as it crawls
    assert np.max(tr.min_distance) > 10 * D0  # small hops (up to 0.11 m)


def test_fig9_frictionless_does_not_advance():
    tr = run("fig9_frictionless")
    assert_energy_balance(tr)
    x = tr.p0[:, 0]
    assert np.max(np.abs(x - x[0])) <= 1e-9
    assert np.ptp(tr.p0[:, 1]) > 0.05  # the centre goes up and down


# --------------------------------------------------------------------------- plots, video


def test_write_plots(tmp_path):
    paths = write_plots(run("fig8_couple_jump", 0.6), tmp_path)
    names = {p.name for p in paths}
    assert names == {"trajectory.png", "distances.png", "rotation.png", "stretches.png",
                     "drive.png", "energy.png", "overview.png"}
    for p in paths:
        assert p.read_bytes()[:8] == PNG_MAGIC and p.stat().st_size > 5000
    rigid = {p.name for p in write_plots(run("fig4_friction"), tmp_path / "rigid")}
    assert "stretches.png" not in rigid and "drive.png" not in rigid


def test_gallery_overview_is_small(tmp_path):
    path = overview(run("fig9_crawl"), tmp_path / "g.png", dpi=80, colours=96)
    assert path.read_bytes()[:8] == PNG_MAGIC
    assert 5_000 < path.stat().st_size < 80_000


def test_point_distances_follow_the_support():
    tr = run("fig5_ceiling")
    d = point_distances(tr)
    top = material_points(tr, [[-0.5, 0.5]])[:, 0]
    np.testing.assert_allclose(d["A"], -top[:, 1], atol=1e-12)  # ceiling at y = 0, n = -y
    assert np.all(np.minimum(d["A"], d["B"]) >= tr.min_distance - 1e-12)


def test_the_trajectory_keeps_the_cores_rows():
    tr = run("fig8_couple_jump", 0.6)
    states, obs = tr.states, tr.observations
    assert states.shape == (len(tr.t), layout.NY) and obs.shape == (len(tr.t), layout.NO)
    cfg = load_scenario("fig8_couple_jump")
    np.testing.assert_allclose(states[0], cfg.state0, atol=1e-12)
    # the named arrays are views of the rows, and the contact force is among them
    np.testing.assert_array_equal(tr.P[:, 0, 1], obs[:, layout.O_P + 1])
    resting = tr.min_distance < 2e-3
    assert np.all(tr.contact_force[resting, 1] > 0)  # the floor pushes up where it touches


def test_write_trajectory_video(tmp_path):
    path = write_trajectory_video(run("fig4_friction", 0.4), tmp_path / "v.mp4", fps=25)
    assert path.exists() and path.suffix in (".mp4", ".gif")
    assert path.stat().st_size > 1000


# --------------------------------------------------------------------------- CLI


def test_cli_scenarios(capsys):
    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 12
    for name, line in zip(SCENARIOS, lines, strict=True):
        assert line.split()[0] == name and "Fig." in line


def test_cli_simulate_scenario_to_folder(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["simulate", "fig3_friction", "--t-end", "0.2", "--out", str(out),
                 "--video"]) == 0
    traj = Trajectory.load_npz(out / "run.npz")
    assert traj.t[-1] == 0.2 and traj.config["plots"]["points"]["A"] == [-0.5, -0.5]
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs == ["distances.png", "energy.png", "overview.png", "rotation.png",
                    "trajectory.png"]
    assert all((out / p).stat().st_size > 0 for p in pngs)
    videos = list(out.glob("run.mp4")) + list(out.glob("run.gif"))
    assert len(videos) == 1 and videos[0].stat().st_size > 0
    printed = capsys.readouterr().out
    assert "plots saved" in printed and "video saved" in printed


def test_cli_simulate_npz_only(tmp_path):
    out = tmp_path / "r.npz"
    assert main(["simulate", "fig4_frictionless", "--t-end", "0.05", "--out", str(out)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.npz"]


def test_cli_errors(tmp_path, capsys):
    assert main(["simulate", "fig10_nothing"]) == 2
    assert "fig10_nothing" in capsys.readouterr().err
    assert main(["simulate", "fig4_friction", "--video"]) == 2
    assert "--out" in capsys.readouterr().err


# --------------------------------------------------------------------------- plots schema


@pytest.mark.parametrize("plots, message", [
    ({"colour": "red"}, "unknown key 'plots.colour'"),
    ({"points": [1, 2]}, "plots.points must be a mapping"),
    ({"points": {"1A": [0, 0]}}, "point name"),
    ({"points": {"A": [0, 0, 0]}}, "plots.points.A must be a list of 2 numbers"),
    ({"outline_times": [0.0, -1.0]}, r"plots.outline_times\[1\] must be >= 0"),
    ({"outline_times": []}, "plots.outline_times must be a non-empty list"),
    ({"title": 3}, "plots.title must be a one-line string"),
])
def test_plots_section_is_validated(plots, message):
    cfg = {"body": {"shape": "disk"}, "initial": {"clearance": 0.01}, "plots": plots}
    with pytest.raises(ConfigError, match=message):
        load_config(cfg)


def test_plots_section_defaults():
    cfg = load_config({"body": {"shape": "disk"}, "initial": {"clearance": 0.01}})
    assert cfg.data["plots"] == {"points": {}, "outline_times": None, "title": ""}
    assert cfg.plots.points == {}
