"""Rendering: scenes from states, off-screen and window frames, video files."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import dataclasses
import math

import numpy as np
import pytest

from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.params import BodyModel, Material, Support
from contractile_gym.physics.model.shapes import square
from contractile_gym.physics.model.state import initial_state
from contractile_gym.rendering import Renderer, Scene, scene_from_state, write_video
from contractile_gym.rendering import renderer as R

# A soft disk (diameter 1 m) rests with its lowest point at ~1.29 mm (docs/physics.md,
# Contact fields); at 1.3 mm the repulsion is still ~5 % short of the weight.
DISK_REST = 1.29e-3
SQUARE_REST = 2.0e-3  # the calibration distance d0: exact equilibrium for the square


def _scene(model, state, **kw):
    obs = BodyBatch([model], state[None]).observe()[0]
    return scene_from_state(model, state, obs, **kw)


@pytest.fixture(scope="module")
def soft_disk():
    model = BodyModel()
    return model, initial_state(model, clearance=DISK_REST)


@pytest.fixture(scope="module")
def rigid_square():
    model = BodyModel(shape=square(1.0), material=Material(rigid=True))
    return model, initial_state(model, clearance=SQUARE_REST)


# --- scene_from_state -------------------------------------------------------------
def test_scene_of_soft_disk_at_rest(soft_disk):
    model, state = soft_disk
    sc = _scene(model, state, n_points=64, time=1.5, caption="disk")
    assert isinstance(sc, Scene)
    assert sc.outline.shape == (64, 2) and sc.relaxed_outline.shape == (64, 2)
    np.testing.assert_allclose(sc.centre, state[:2])
    radius = np.hypot(*(sc.outline - sc.centre).T)  # P = I
    np.testing.assert_allclose(radius, 0.5, rtol=1e-12)
    np.testing.assert_allclose(sc.relaxed_outline, sc.outline, atol=1e-12)  # G = I
    weight = model.mass * 9.81
    assert sc.weight == pytest.approx(weight)
    f = sc.contact_force
    assert np.hypot(*f) == pytest.approx(weight, rel=0.01)
    assert f @ sc.support_normal / np.hypot(*f) > 1 - 1e-9
    np.testing.assert_allclose(sc.contact_point, [state[0], DISK_REST], atol=1e-12)
    np.testing.assert_allclose(sc.support_normal, [0.0, 1.0])
    assert sc.time == 1.5 and sc.caption == "disk" and sc.trace is None


def test_scene_of_deformed_disk_and_packed_reuse():
    model = BodyModel(support=Support(normal=(-0.3, 1.0)))
    state = initial_state(model, clearance=0.01, angle=0.4, kappa=0.3, chi=0.8,
                          relaxed_shape=(1.25, 0.0, 0.0, 0.8))
    obs = BodyBatch([model], state[None]).observe()[0]
    trace = np.zeros((5, 2))
    a = scene_from_state(model, state, obs, trace=trace)
    b = scene_from_state(model, state, obs, trace=trace, packed=model.pack()[:3])
    for field in ("outline", "relaxed_outline", "contact_point", "contact_force", "trace"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    pm = obs[layout.O_P:layout.O_P + 4].reshape(2, 2)
    ref = model.shape.boundary_points(96)
    np.testing.assert_allclose(a.outline, state[:2] + ref @ pm.T)
    np.testing.assert_allclose(a.relaxed_outline, state[:2] + ref @ np.diag([1.25, 0.8]).T)
    # the contact point is on the outline's ellipse, at the smallest distance
    n = a.support_normal
    gap = (a.contact_point - a.support_point) @ n
    assert gap == pytest.approx(0.01, rel=1e-9)
    assert np.min((a.outline - a.support_point) @ n) >= gap - 1e-12


def test_scene_of_rigid_square_at_rest(rigid_square):
    model, state = rigid_square
    sc = _scene(model, state)
    assert sc.relaxed_outline is None
    assert sc.outline.shape == (4, 2)
    np.testing.assert_allclose(np.abs(sc.outline - sc.centre), 0.5, atol=1e-12)
    f = sc.contact_force
    assert np.hypot(*f) == pytest.approx(sc.weight, rel=0.01)
    assert f @ sc.support_normal / np.hypot(*f) > 1 - 1e-9
    # lying flat: the contact point is the middle of the bottom face
    np.testing.assert_allclose(sc.contact_point, [state[0], SQUARE_REST], atol=1e-9)


# --- Renderer -----------------------------------------------------------------------
def _body_colour_at(frame, ij, colour, tol=30):
    return np.all(np.abs(frame[ij].astype(int) - np.array(colour)) < tol)


def test_rgb_array_frame(soft_disk):
    model, state = soft_disk
    r = Renderer(width=480, height=320, pixels_per_meter=120.0)
    sc = _scene(model, state, trace=state[:2] + np.linspace([-0.5, 0.2], [0, 0], 20))
    frame = r.render(sc)
    assert frame.shape == (320, 480, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 20  # not blank
    # the floor is at ~80 % of the height, the body in the middle (camera follows it)
    floor_row = 0.8 * 320
    centre_px = (int(round(floor_row - state[1] * 120)), 240)
    # a body pixel off the centre dot, the force arrow and the material lines
    probe = (centre_px[0] - 25, centre_px[1] + 25)
    assert _body_colour_at(frame, probe, R.SOFT_FILL)
    assert _body_colour_at(frame, centre_px, R.CENTRE, tol=60)  # the centre dot
    assert _body_colour_at(frame, (315, 20), R.GROUND, tol=40)  # below the floor
    assert _body_colour_at(frame, (100, 20), R.SKY_BOTTOM, tol=40)  # sky
    r.close()
    r.close()


def test_rigid_body_colour_and_frames_differ(rigid_square):
    model, state = rigid_square
    r = Renderer(follow=False)
    sc0 = _scene(model, state, time=0.0)
    f0 = r.render(sc0)
    assert _body_colour_at(f0, (160, 265), R.RIGID_FILL)  # 0.2 m right of the centre
    moved = state.copy()
    moved[0] += 0.3
    f1 = r.render(_scene(model, moved, time=0.02))
    assert not np.array_equal(f0, f1)
    assert _body_colour_at(f1, (160, 310), R.RIGID_FILL)  # moved right
    assert _body_colour_at(f0, (160, 310), R.SKY_BOTTOM, tol=40)
    # a following camera keeps the body centred, but the ground ticks slide by
    rf = Renderer(follow=True)
    g0 = rf.render(sc0)
    rf.reset_camera()
    g1 = rf.render(_scene(model, moved, time=0.0))
    assert not np.array_equal(g0, g1)
    assert _body_colour_at(g1, (160, 265), R.RIGID_FILL)


def test_follow_keeps_a_far_body_in_view(soft_disk):
    model, state = soft_disk
    r = Renderer(follow=True)
    r.render(_scene(model, state, time=0.0))
    far = state.copy()
    far[0] += 25.0
    far[1] += 3.0  # high in the air: the support is out of view
    frame = r.render(_scene(model, far, time=0.02))
    assert np.sum(np.all(frame == np.array(R.SOFT_FILL, dtype=np.uint8), axis=-1)) > 5000


def test_any_support_orientation_and_no_gravity():
    for normal in [(1.0, 0.0), (0.0, -1.0), (-0.5, 1.0)]:
        model = BodyModel(support=Support(normal=normal), gravity=(0.0, 0.0),
                          contact=dataclasses.replace(BodyModel().contact, alpha_r=1e-17))
        state = initial_state(model, clearance=0.0015)
        sc = _scene(model, state)
        assert sc.weight == 0.0
        frame = Renderer().render(sc)
        assert frame.shape == (320, 480, 3)
        assert np.any(np.all(frame == np.array(R.GROUND, dtype=np.uint8), axis=-1))
        assert np.any(np.all(frame == np.array(R.FORCE, dtype=np.uint8), axis=-1))


def test_human_mode_with_dummy_driver(soft_disk):
    model, state = soft_disk
    r = Renderer(render_mode="human", fps=1000.0)
    assert r.render(_scene(model, state, time=0.0)) is None
    assert r.render(_scene(model, state, time=0.02)) is None
    r.close()
    r.close()
    with pytest.raises(ValueError):
        Renderer(render_mode="video")


# --- write_video ----------------------------------------------------------------------
def _frames(n=10, h=64, w=96):
    out = []
    for k in range(n):
        f = np.full((h, w, 3), 230, dtype=np.uint8)
        f[:, k * 8:k * 8 + 8] = (200, 60, 50)
        out.append(f)
    return out


def _count_frames(path):
    import imageio.v2 as iio

    with iio.get_reader(str(path)) as reader:
        return sum(1 for _ in reader)


def test_write_mp4(tmp_path):
    path = write_video(iter(_frames()), tmp_path / "run.mp4", fps=25)
    assert path.exists() and path.stat().st_size > 0
    assert path.suffix in (".mp4", ".gif")
    count = _count_frames(path)
    assert abs(count - 10) <= (1 if path.suffix == ".mp4" else 0)


def test_write_gif_and_odd_sizes(tmp_path):
    path = write_video(_frames(h=33, w=83), tmp_path / "sub" / "run.webm", fps=20)
    assert path == tmp_path / "sub" / "run.gif" and path.stat().st_size > 0
    assert _count_frames(path) == 10
    path = write_video(_frames(h=33, w=83), tmp_path / "odd.mp4")
    assert path.stat().st_size > 0


def test_write_video_rejects_bad_frames(tmp_path):
    with pytest.raises(ValueError):
        write_video([], tmp_path / "empty.mp4")
    with pytest.raises(ValueError):
        write_video([np.zeros((8, 8), dtype=np.uint8)], tmp_path / "gray.gif")
    with pytest.raises(ValueError):
        write_video([np.zeros((8, 8, 3)), np.zeros((8, 8, 3))], tmp_path / "float.gif")


def test_real_frames_to_video(tmp_path, soft_disk):
    model, state = soft_disk
    r = Renderer(width=160, height=96, pixels_per_meter=40.0)
    frames = []
    for k in range(10):
        s = state.copy()
        s[0] += 0.1 * k
        frames.append(r.render(_scene(model, s, time=0.02 * k, caption=f"frame {k}")))
    path = write_video(frames, tmp_path / "disk.mp4", fps=50)
    assert abs(_count_frames(path) - 10) <= 1
    assert math.isfinite(path.stat().st_size)


def test_side_by_side_joins_two_films_and_holds_the_shorter_ones_last_frame():
    from contractile_gym.rendering import side_by_side

    left = [np.full((10, 6, 3), i, np.uint8) for i in range(5)]
    right = [np.full((10, 6, 3), 100 + i, np.uint8) for i in range(3)]
    both = side_by_side(left, right, gap=2)
    assert len(both) == 5 and both[0].shape == (10, 14, 3)
    assert (both[4][:, :6] == 4).all() and (both[4][:, 8:] == 102).all()  # right held
    assert (both[0][:, 6:8] == 255).all()  # the gap
    with pytest.raises(ValueError, match="differ in size"):
        side_by_side(left, [np.zeros((10, 7, 3), np.uint8)])
    with pytest.raises(ValueError, match="at least one frame"):
        side_by_side([], right)
