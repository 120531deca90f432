"""Which frames to show and how to write them: ``.mp4`` (imageio + ffmpeg/libx264), ``.png``, contact sheets.

Every file is written atomically (``r1opt.io.atomic_write_bytes``): a video is encoded in a temporary
folder first, so a failed or interrupted render never leaves a partial file at the output path.
"""

from __future__ import annotations

import io
import tempfile
from collections.abc import Iterable
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
from PIL import Image

from r1opt.errors import R1optError
from r1opt.io.atomic import atomic_write_bytes


def video_frames(num_frames: int, clip_fps: float, video_fps: float, start: int = 0,
                 stop: int | None = None) -> np.ndarray:
    """Clip frames shown at ``video_fps`` over ``[start, stop)``: ``k_i = start + round(i · clip_fps / video_fps)``."""
    start, stop = frame_range(num_frames, start, stop)
    count = int(np.floor((stop - 1 - start) * video_fps / clip_fps)) + 1
    return np.minimum(start + np.rint(np.arange(count) * clip_fps / video_fps).astype(int), stop - 1)


def frame_range(num_frames: int, start: int = 0, stop: int | None = None) -> tuple[int, int]:
    """``[start, stop)`` checked against the clip; negative values count from the end, as in Python."""
    stop = num_frames if stop is None else stop
    start, stop = (v + num_frames if v < 0 else v for v in (start, stop))
    if not 0 <= start < stop <= num_frames:
        raise R1optError(f"frame range [{start}, {stop}): expected 0 <= start < stop <= {num_frames} "
                         "(the clip's frames)")
    return start, stop


def sheet_frames(num_frames: int, rows: int, cols: int, start: int = 0, stop: int | None = None) -> np.ndarray:
    """``rows · cols`` equally spaced frames from ``start`` to ``stop − 1`` (ends included)."""
    start, stop = frame_range(num_frames, start, stop)
    return np.rint(np.linspace(start, stop - 1, rows * cols)).astype(int)


def parse_grid(text: str) -> tuple[int, int]:
    """``"ROWSxCOLS"`` -> (rows, cols), both >= 1."""
    try:
        rows, cols = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise R1optError(f"--sheet: expected ROWSxCOLS such as 3x4, got {text!r}") from None
    if rows < 1 or cols < 1:
        raise R1optError(f"--sheet: expected ROWSxCOLS with both >= 1, got {text!r}")
    return rows, cols


def contact_sheet(images: list[np.ndarray], rows: int, cols: int) -> np.ndarray:
    """Tile ``rows · cols`` equal images row by row into one (rows·H, cols·W, 3) image."""
    if len(images) != rows * cols:
        raise R1optError(f"contact sheet {rows}x{cols}: expected {rows * cols} images, got {len(images)}")
    grid = np.asarray(images)
    _, H, W, C = grid.shape
    return grid.reshape(rows, cols, H, W, C).transpose(0, 2, 1, 3, 4).reshape(rows * H, cols * W, C)


def write_png(path: str | Path, image: np.ndarray) -> None:
    """An RGB image as an optimised PNG."""
    buffer = io.BytesIO()
    Image.fromarray(image).save(buffer, format="PNG", optimize=True)
    atomic_write_bytes(path, buffer.getvalue())


def write_video(path: str | Path, images: Iterable[np.ndarray], fps: float) -> int:
    """H.264 ``.mp4`` (yuv420p, so width and height must be even); returns the number of frames written.

    ffmpeg encodes into a private temporary folder; the finished file is then written atomically.
    """
    count = 0
    with tempfile.TemporaryDirectory(prefix="r1opt-view-") as folder:
        encoded = Path(folder) / "video.mp4"
        writer = imageio.get_writer(encoded, format="FFMPEG", mode="I", fps=fps, codec="libx264",
                                    pixelformat="yuv420p", macro_block_size=2)
        try:
            for image in images:
                writer.append_data(image)
                count += 1
        finally:
            writer.close()
        atomic_write_bytes(path, encoded.read_bytes())
    return count
