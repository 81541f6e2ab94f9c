"""Draw a :class:`Scene` with pygame: off-screen (``rgb_array``) or in a window (``human``).

World coordinates are metres with y up; the camera maps them to pixels at a fixed scale.
The support (any orientation) is anchored at ~20 % of the view from the edge behind it;
with ``follow`` the camera slides along the support after the body (smoothly), and it
always shifts enough to keep the whole body in view.
"""

from __future__ import annotations

import math
import os

import numpy as np

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
import pygame  # noqa: E402
import pygame.gfxdraw  # noqa: E402

from contractile_gym.rendering.scene import Scene  # noqa: E402

# --- look ------------------------------------------------------------------------
SKY_TOP = (205, 224, 242)
SKY_BOTTOM = (240, 245, 250)
GROUND = (214, 202, 184)
GROUND_HATCH = (160, 146, 126)
SUPPORT_LINE = (72, 62, 52)
TICK = (72, 62, 52)
SOFT_FILL = (208, 84, 76)
SOFT_EDGE = (122, 30, 34)
SOFT_MARK = (236, 150, 140)
RIGID_FILL = (168, 170, 176)
RIGID_EDGE = (78, 80, 88)
RIGID_MARK = (205, 207, 212)
RELAXED = (40, 40, 48)
CENTRE = (25, 25, 30)
TRACE = (52, 92, 168)
FORCE = (22, 128, 62)
TARGET = (212, 150, 20)
ADHESION = (240, 170, 40)  # the contact region, blended in by the adhesion level
TEXT = (28, 28, 34)
TEXT_BOX = (246, 248, 251)
TEXT_BOX_EDGE = (190, 198, 208)

FORCE_LENGTH_AT_WEIGHT = 0.5  # m of arrow for |f| = m|g|
FORCE_MAX_LENGTH = 1.2  # m; longer arrows are clamped (and drawn with a bar at the tip)
FORCE_NEGLIGIBLE = 0.01  # |f| below this fraction of the weight: no arrow
TICK_SPACING = 0.5  # m between ground ticks
SUPPORT_ANCHOR = 0.3  # support at this fraction of the view size from the centre
CAMERA_TAU = 0.25  # s, time constant of the following camera
BODY_MARGIN = 0.08  # fraction of the view kept free around the body
MAX_TRACE_POINTS = 2000
ADHESION_HALF_WIDTH = 0.25  # m of support tinted each side of the contact point
TARGET_HEIGHT = 0.35  # m, the target's flag pole


class Renderer:
    """Renders scenes; one Surface reused across frames."""

    metadata_render_modes = ("rgb_array", "human")

    def __init__(
        self,
        width: int = 480,
        height: int = 320,
        pixels_per_meter: float = 120.0,
        render_mode: str = "rgb_array",
        fps: float = 50.0,
        follow: bool = True,
        window_title: str = "contractile_gym",
    ) -> None:
        if render_mode not in self.metadata_render_modes:
            raise ValueError(f"render_mode must be one of {self.metadata_render_modes}, "
                             f"got {render_mode!r}")
        if not (int(width) > 0 and int(height) > 0):
            raise ValueError(f"width and height must be > 0, got {width!r}, {height!r}")
        if not (math.isfinite(pixels_per_meter) and pixels_per_meter > 0):
            raise ValueError(f"pixels_per_meter must be > 0, got {pixels_per_meter!r}")
        if not (math.isfinite(fps) and fps > 0):
            raise ValueError(f"fps must be > 0, got {fps!r}")
        self.width = int(width)
        self.height = int(height)
        self.ppm = float(pixels_per_meter)
        self.render_mode = render_mode
        self.fps = float(fps)
        self.follow = bool(follow)
        self.window_title = window_title
        self._surface: pygame.Surface | None = None
        self._sky: pygame.Surface | None = None
        self._window: pygame.Surface | None = None
        self._clock: pygame.time.Clock | None = None
        self._font = None  # None: not tried yet, False: unavailable
        self._labels: dict[str, pygame.Surface] = {}
        self._camera: np.ndarray | None = None  # world point at the view's centre
        self._last_time: float | None = None
        self._force_scale = 0.0  # running max |f| when the weight is 0
        self._closed = False

    # --- public -----------------------------------------------------------------
    def render(self, scene: Scene) -> np.ndarray | None:
        """Draw ``scene``; an (H, W, 3) uint8 array in ``rgb_array`` mode, None in ``human``."""
        if self.render_mode == "human":
            surf = self._open_window()
        else:
            if self._surface is None:
                self._surface = pygame.Surface((self.width, self.height))
            surf = self._surface
        self._update_camera(scene)
        self._draw(surf, scene)
        if self.render_mode == "human":
            pygame.event.pump()
            pygame.display.flip()
            self._clock.tick(self.fps)
            return None
        buf = pygame.image.tobytes(surf, "RGB")
        return np.frombuffer(buf, dtype=np.uint8).reshape(self.height, self.width, 3).copy()

    def reset_camera(self) -> None:
        """Forget the camera position: the next frame places it afresh."""
        self._camera = None
        self._last_time = None
        self._force_scale = 0.0

    def close(self) -> None:
        """Release the window (human mode); safe to call more than once."""
        if self._window is not None:
            try:
                pygame.display.quit()
            except pygame.error:
                pass
        self._window = None
        self._clock = None
        self._closed = True

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    # --- window -------------------------------------------------------------------
    def _open_window(self) -> pygame.Surface:
        if self._window is None:
            try:
                pygame.display.init()
                self._window = pygame.display.set_mode((self.width, self.height))
            except pygame.error as exc:
                raise RuntimeError(
                    f"cannot open a window ({exc}); without a display use render_mode="
                    "'rgb_array' or set SDL_VIDEODRIVER=dummy") from exc
            pygame.display.set_caption(self.window_title)
            self._clock = pygame.time.Clock()
            self._closed = False
        return self._window

    # --- camera ---------------------------------------------------------------------
    def _target(self, scene: Scene) -> np.ndarray:
        """Camera centre that puts the support's point below the body at ~20 % of the view."""
        n = np.asarray(scene.support_normal, dtype=float)
        o = np.asarray(scene.support_point, dtype=float)
        c = np.asarray(scene.centre, dtype=float)
        foot = c - float((c - o) @ n) * n
        return foot + SUPPORT_ANCHOR * np.array([n[0] * self.width, n[1] * self.height]) / self.ppm

    def _update_camera(self, scene: Scene) -> None:
        t = float(scene.time)
        target = self._target(scene)
        restart = (self._camera is None or self._last_time is None or t < self._last_time)
        if restart:
            self._camera = target.copy()
            self._force_scale = 0.0
        elif self.follow:
            dt = t - self._last_time
            if dt <= 0:
                dt = 1.0 / self.fps
            alpha = 1.0 - math.exp(-dt / CAMERA_TAU)
            self._camera = self._camera + alpha * (target - self._camera)
        self._last_time = t
        if self.follow or restart:
            self._keep_in_view(np.asarray(scene.outline, dtype=float))

    def _keep_in_view(self, outline: np.ndarray) -> None:
        if outline.size == 0:
            return
        half = np.array([self.width, self.height]) / (2.0 * self.ppm)
        room = half * (1.0 - 2.0 * BODY_MARGIN)
        lo, hi = outline.min(axis=0), outline.max(axis=0)
        cam = self._camera
        for k in range(2):
            if hi[k] - lo[k] > 2.0 * room[k]:
                cam[k] = 0.5 * (lo[k] + hi[k])
            elif hi[k] > cam[k] + room[k]:
                cam[k] = hi[k] - room[k]
            elif lo[k] < cam[k] - room[k]:
                cam[k] = lo[k] + room[k]

    def _to_px(self, pts: np.ndarray) -> np.ndarray:
        """World (…, 2) -> float pixel coordinates (…, 2)."""
        pts = np.asarray(pts, dtype=float)
        out = np.empty(pts.shape)
        out[..., 0] = (pts[..., 0] - self._camera[0]) * self.ppm + 0.5 * self.width
        out[..., 1] = 0.5 * self.height - (pts[..., 1] - self._camera[1]) * self.ppm
        return out

    # --- drawing ----------------------------------------------------------------------
    def _draw(self, surf: pygame.Surface, scene: Scene) -> None:
        if self._sky is None:
            self._sky = _gradient(self.width, self.height, SKY_TOP, SKY_BOTTOM)
        surf.blit(self._sky, (0, 0))
        self._draw_support(surf, scene)
        self._draw_adhesion(surf, scene)
        self._draw_target(surf, scene)
        self._draw_trace(surf, scene)
        self._draw_body(surf, scene)
        self._draw_force(surf, scene)
        self._draw_centre(surf, scene)
        self._draw_text(surf, scene)

    def _draw_support(self, surf: pygame.Surface, scene: Scene) -> None:
        w, h, ppm = self.width, self.height, self.ppm
        n = np.asarray(scene.support_normal, dtype=float)
        o = np.asarray(scene.support_point, dtype=float)
        tau = _tangent(n)
        npx = np.array([n[0], -n[1]])  # normal in pixel axes (y down)
        tpx = np.array([tau[0], -tau[1]])
        # anchor: the support point nearest the view's centre, and its tangential coordinate
        cam = self._camera
        s_cam = float((cam - o) @ tau)
        anchor_w = o + s_cam * tau
        a = self._to_px(anchor_w)
        # the half-space behind the support, clipped to the view
        pad = 8.0
        rect = [(-pad, -pad), (w + pad, -pad), (w + pad, h + pad), (-pad, h + pad)]
        poly = _clip_half_plane(rect, a, npx)
        if len(poly) >= 3:
            pygame.draw.polygon(surf, GROUND, poly)
        reach = float(w + h)
        # hatch: short strokes at 45 deg behind the line, fixed in the world
        spacing_px = 12.0
        spacing = spacing_px / ppm
        k0 = math.floor((s_cam - reach / ppm) / spacing)
        k1 = math.ceil((s_cam + reach / ppm) / spacing)
        depth = 14.0
        stroke = (-npx - tpx) * depth
        if k1 - k0 < 2000:
            p = a + np.outer((np.arange(k0, k1 + 1) * spacing - s_cam) * ppm, tpx)
            lim = 2 * depth
            vis = ((p[:, 0] >= -lim) & (p[:, 0] <= w + lim) & (p[:, 1] >= -lim)
                   & (p[:, 1] <= h + lim))
            for q in p[vis].tolist():
                pygame.draw.aaline(surf, GROUND_HATCH, q, (q[0] + stroke[0], q[1] + stroke[1]))
        # ticks every TICK_SPACING m along the support, labelled at whole metres
        font = self._get_font()
        k0 = math.floor((s_cam - reach / ppm) / TICK_SPACING)
        k1 = math.ceil((s_cam + reach / ppm) / TICK_SPACING)
        if k1 - k0 < 400:
            for k in range(k0, k1 + 1):
                s = k * TICK_SPACING
                p = a + tpx * ((s - s_cam) * ppm)
                if not (-20 <= p[0] <= w + 20 and -20 <= p[1] <= h + 20):
                    continue
                major = k % 2 == 0
                length = 20.0 if major else 12.0
                pygame.draw.line(surf, TICK, p + npx * 5, p - npx * length, 2)
                if major and font:
                    label = self._label(f"{s:g} m")
                    q = p - npx * (length + 9) + tpx * (label.get_width() * 0.5 + 4)
                    surf.blit(label, label.get_rect(center=(int(q[0]), int(q[1]))))
        # the support line itself
        # (offset by half its width: the line lies behind the support, the body sits on it)
        b = a - npx * 2.0
        pygame.draw.line(surf, SUPPORT_LINE, b - tpx * reach, b + tpx * reach, 4)
        if not (0 <= a[0] <= w and 0 <= a[1] <= h):
            self._draw_support_pointer(surf, scene, a, font)

    def _draw_adhesion(self, surf: pygame.Surface, scene: Scene) -> None:
        """The support under the contact tinted by the adhesion level (none at 0)."""
        level, p = scene.adhesion, scene.contact_point
        if level is None or p is None or not level > 0:
            return
        n = np.asarray(scene.support_normal, dtype=float)
        o = np.asarray(scene.support_point, dtype=float)
        t = _tangent(n)
        foot = np.asarray(p, dtype=float) - np.dot(np.asarray(p) - o, n) * n  # on the support
        ends = self._to_px(np.array([foot - ADHESION_HALF_WIDTH * t,
                                     foot + ADHESION_HALF_WIDTH * t]))
        k = min(1.0, float(level))
        colour = tuple(int(round((1 - k) * a + k * b)) for a, b in zip(SUPPORT_LINE, ADHESION,
                                                                       strict=True))
        pygame.draw.line(surf, colour, ends[0], ends[1], 3 + int(round(5 * k)))

    def _draw_target(self, surf: pygame.Surface, scene: Scene) -> None:
        """A flag on the support at the target."""
        if scene.target is None:
            return
        n = np.asarray(scene.support_normal, dtype=float)
        t = _tangent(n)
        base = np.asarray(scene.target, dtype=float)
        top = base + TARGET_HEIGHT * n
        flag = [top, top - 0.1 * n + 0.15 * t, top - 0.2 * n]
        px = self._to_px(np.array([base, top]))
        pygame.draw.line(surf, TARGET, px[0], px[1], 2)
        pygame.draw.polygon(surf, TARGET, self._to_px(np.array(flag)).tolist())

    def _draw_support_pointer(self, surf, scene, a, font) -> None:
        """The support is out of view: a small arrow at the border towards it, with the gap."""
        w, h = self.width, self.height
        c = np.array([0.5 * w, 0.5 * h])
        d = a - c
        dist = float(math.hypot(d[0], d[1]))
        if dist == 0:
            return
        d = d / dist
        inset = 12.0
        lim = [(0.5 * w - inset) / abs(d[0]) if d[0] else math.inf,
               (0.5 * h - inset) / abs(d[1]) if d[1] else math.inf]
        tip = c + d * min(lim)
        side = np.array([-d[1], d[0]])
        base = tip - d * 10
        tri = np.rint([tip, base + side * 6, base - side * 6]).astype(int).tolist()
        pygame.gfxdraw.aapolygon(surf, tri, SUPPORT_LINE)
        pygame.gfxdraw.filled_polygon(surf, tri, SUPPORT_LINE)
        if font:
            n = np.asarray(scene.support_normal, dtype=float)
            o = np.asarray(scene.support_point, dtype=float)
            gap = float(np.min((np.asarray(scene.outline, dtype=float) - o) @ n))
            label = font.render(f"support {gap:.2f} m", True, SUPPORT_LINE)
            q = base - d * 4 - d * 0.5 * np.array(label.get_size())
            rect = label.get_rect(center=(int(q[0]), int(q[1])))
            rect.clamp_ip(surf.get_rect())
            surf.blit(label, rect)

    def _draw_trace(self, surf: pygame.Surface, scene: Scene) -> None:
        tr = scene.trace
        if tr is None or len(tr) < 2:
            return
        tr = np.asarray(tr, dtype=float)
        if len(tr) > MAX_TRACE_POINTS:
            step = math.ceil(len(tr) / MAX_TRACE_POINTS)
            tr = np.concatenate([tr[::step], tr[-1:]])
        pts = self._to_px(np.concatenate([tr, np.asarray(scene.centre, dtype=float)[None]]))
        pygame.draw.aalines(surf, TRACE, False, pts)

    def _draw_body(self, surf: pygame.Surface, scene: Scene) -> None:
        soft = scene.relaxed_outline is not None
        fill, edge, mark = (SOFT_FILL, SOFT_EDGE, SOFT_MARK) if soft else (
            RIGID_FILL, RIGID_EDGE, RIGID_MARK)
        pts = self._to_px(scene.outline)
        ipts = np.rint(pts).astype(int).tolist()
        if len(ipts) >= 3:
            pygame.gfxdraw.filled_polygon(surf, ipts, fill)
        k = len(pts)
        # material lines: images of two reference diameters, so that rolling shows
        if k >= 8 and k % 4 == 0:
            for i in (0, k // 4):
                pygame.draw.aaline(surf, mark, pts[i], pts[i + k // 2])
            pygame.draw.circle(surf, mark, pts[0], 3)
        if len(ipts) >= 3:
            pygame.draw.lines(surf, edge, True, pts, 2)
            pygame.gfxdraw.aapolygon(surf, ipts, edge)
        if soft:
            rel = self._to_px(scene.relaxed_outline)
            m = len(rel)
            for i in range(0, m, 2):  # dashed: every other segment
                pygame.draw.aaline(surf, RELAXED, rel[i], rel[(i + 1) % m])

    def _draw_centre(self, surf: pygame.Surface, scene: Scene) -> None:
        c = np.rint(self._to_px(scene.centre)).astype(int).tolist()
        pygame.gfxdraw.aacircle(surf, c[0], c[1], 3, CENTRE)
        pygame.gfxdraw.filled_circle(surf, c[0], c[1], 3, CENTRE)

    def _draw_force(self, surf: pygame.Surface, scene: Scene) -> None:
        f, p = scene.contact_force, scene.contact_point
        if f is None or p is None:
            return
        f = np.asarray(f, dtype=float)
        mag = float(math.hypot(f[0], f[1]))
        if not math.isfinite(mag):
            return
        if scene.weight > 0:
            ref = scene.weight
        else:  # no gravity: scale by the largest force seen since the camera was placed
            self._force_scale = max(self._force_scale, mag)
            ref = self._force_scale
        if not ref > 0 or mag < FORCE_NEGLIGIBLE * ref:
            return
        length = FORCE_LENGTH_AT_WEIGHT * mag / ref
        clamped = length > FORCE_MAX_LENGTH
        length = min(length, FORCE_MAX_LENGTH) * self.ppm
        d = np.array([f[0], -f[1]]) / mag
        side = np.array([-d[1], d[0]])
        start = self._to_px(p)
        tip = start + d * length
        head = min(13.0, 0.45 * length)
        base = tip - d * head
        # shaft and head as one anti-aliased polygon
        sw, hw = 1.6, head * 0.45
        arrow = [start + side * sw, base + side * sw, base + side * hw, tip,
                 base - side * hw, base - side * sw, start - side * sw]
        pygame.draw.polygon(surf, FORCE, arrow)
        pygame.draw.aalines(surf, FORCE, True, arrow)
        if clamped:
            pygame.draw.line(surf, FORCE, tip + d * 3 + side * 7, tip + d * 3 - side * 7, 2)
        pygame.draw.circle(surf, FORCE, start, 3)

    def _draw_text(self, surf: pygame.Surface, scene: Scene) -> None:
        font = self._get_font()
        if not font:
            return
        text = f"t = {scene.time:.2f} s"
        if scene.caption:
            text += "   " + scene.caption
        label = font.render(text, True, TEXT)
        box = label.get_rect(topleft=(8, 6)).inflate(10, 6)
        pygame.draw.rect(surf, TEXT_BOX, box, border_radius=4)
        pygame.draw.rect(surf, TEXT_BOX_EDGE, box, 1, border_radius=4)
        surf.blit(label, (8, 6))

    # --- text -----------------------------------------------------------------------
    def _get_font(self):
        if self._font is None:
            try:
                if not pygame.font.get_init():
                    pygame.font.init()
                self._font = pygame.font.Font(None, 20)
            except Exception:  # no font support in this pygame build
                self._font = False
        return self._font

    def _label(self, text: str) -> pygame.Surface:
        surf = self._labels.get(text)
        if surf is None:
            if len(self._labels) > 256:
                self._labels.clear()
            surf = self._font.render(text, True, TICK)
            self._labels[text] = surf
        return surf


def _tangent(n: np.ndarray) -> np.ndarray:
    """Unit tangent of the support, pointing right (or up for a vertical support)."""
    tau = np.array([n[1], -n[0]])
    if tau[0] < -1e-12 or (abs(tau[0]) <= 1e-12 and tau[1] < 0):
        tau = -tau
    return tau


def _gradient(width: int, height: int, top, bottom) -> pygame.Surface:
    """A vertical colour gradient, built once."""
    t = np.linspace(0.0, 1.0, height)[:, None]
    col = (1 - t) * np.asarray(top, float) + t * np.asarray(bottom, float)
    img = np.broadcast_to(col[:, None, :], (height, width, 3)).astype(np.uint8)
    return pygame.image.frombuffer(np.ascontiguousarray(img).tobytes(), (width, height),
                                   "RGB").copy()


def _clip_half_plane(poly, a: np.ndarray, npx: np.ndarray) -> list[tuple[float, float]]:
    """Part of a convex polygon where (q - a) . npx <= 0 (Sutherland-Hodgman, one plane)."""
    out: list[tuple[float, float]] = []
    m = len(poly)
    for i in range(m):
        p, q = np.asarray(poly[i]), np.asarray(poly[(i + 1) % m])
        dp, dq = float((p - a) @ npx), float((q - a) @ npx)
        if dp <= 0:
            out.append((float(p[0]), float(p[1])))
        if (dp < 0 < dq) or (dq < 0 < dp):
            s = dp / (dp - dq)
            r = p + s * (q - p)
            out.append((float(r[0]), float(r[1])))
    return out
