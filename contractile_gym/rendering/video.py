"""Write rendered frames to a video file: MP4 (imageio-ffmpeg) when possible, else a GIF."""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

import numpy as np


def _ffmpeg_available() -> bool:
    try:
        import imageio_ffmpeg

        imageio_ffmpeg.get_ffmpeg_exe()
    except Exception:
        return False
    return True


def _checked(frames: Iterable[np.ndarray]) -> Iterator[np.ndarray]:
    shape = None
    for i, frame in enumerate(frames):
        a = np.asarray(frame)
        if a.ndim != 3 or a.shape[2] != 3:
            raise ValueError(f"frame {i}: expected shape (H, W, 3), got {a.shape}")
        if a.dtype != np.uint8:
            raise ValueError(f"frame {i}: expected dtype uint8, got {a.dtype}")
        if shape is None:
            shape = a.shape
        elif a.shape != shape:
            raise ValueError(f"frame {i}: shape {a.shape} differs from the first frame's {shape}")
        yield a


def _even(frame: np.ndarray) -> np.ndarray:
    """Pad to even height and width (yuv420p needs them) by repeating the last row/column."""
    h, w = frame.shape[:2]
    if h % 2 == 0 and w % 2 == 0:
        return frame
    return np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")


def _write_mp4(first: np.ndarray, rest: Iterator[np.ndarray], path: Path, fps: float) -> None:
    import imageio.v2 as iio

    writer = iio.get_writer(str(path), format="FFMPEG", mode="I", fps=fps, codec="libx264",
                            pixelformat="yuv420p", quality=8, macro_block_size=1,
                            ffmpeg_log_level="error")
    try:
        writer.append_data(_even(first))
        for frame in rest:
            writer.append_data(_even(frame))
    finally:
        writer.close()


def _write_gif(frames: list[np.ndarray], path: Path, fps: float) -> None:
    import imageio.v3 as iio

    # Pillow's GIF plugin: duration in ms per frame; loop=0 repeats forever.  Identical
    # consecutive frames may be merged into one longer frame.
    iio.imwrite(path, np.stack(frames), extension=".gif", duration=1000.0 / fps, loop=0)


def write_video(frames: Iterable[np.ndarray], path: str | Path, fps: float = 50.0) -> Path:
    """Write (H, W, 3) uint8 frames; returns the path actually written.

    A path ending in ``.mp4`` gives an H.264 MP4 through imageio-ffmpeg when an encoder is
    present (frames are streamed, odd sizes padded to even); otherwise, or for any other
    suffix, a GIF is written at the path with its suffix changed to ``.gif``.
    """
    if not fps > 0:
        raise ValueError(f"fps must be > 0, got {fps!r}")
    path = Path(path)
    it = _checked(frames)
    try:
        first = next(it)
    except StopIteration:
        raise ValueError("write_video needs at least one frame") from None
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() == ".mp4" and _ffmpeg_available():
        streamed = [0]

        def counting(src: Iterator[np.ndarray]) -> Iterator[np.ndarray]:
            for frame in src:
                streamed[0] += 1
                yield frame

        try:
            _write_mp4(first, counting(it), path, fps)
            return path
        except (OSError, RuntimeError) as exc:
            if streamed[0]:  # failed after frames were streamed away: cannot fall back
                raise RuntimeError(f"writing {path} failed: {exc}") from exc
            path.unlink(missing_ok=True)
    gif = path.with_suffix(".gif")
    _write_gif(list(itertools.chain([first], it)), gif, fps)
    return gif


def side_by_side(left: Sequence[np.ndarray], right: Sequence[np.ndarray],
                 gap: int = 4) -> list[np.ndarray]:
    """Frames of two films of the same frame size joined left | right with a white gap; the
    shorter film holds its last frame until the longer one ends."""
    if not left or not right:
        raise ValueError("side_by_side needs at least one frame on each side")
    if left[0].shape != right[0].shape:
        raise ValueError(f"frames differ in size: {left[0].shape} and {right[0].shape}")
    spacer = np.full((left[0].shape[0], gap, left[0].shape[2]), 255, dtype=left[0].dtype)
    n = max(len(left), len(right))
    return [np.concatenate([left[min(i, len(left) - 1)], spacer,
                            right[min(i, len(right) - 1)]], axis=1) for i in range(n)]
