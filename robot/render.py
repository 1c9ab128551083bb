"""Headless video of a simulated run (``mujoco.Renderer`` on EGL or OSMesa, H.264 MP4).

MuJoCo picks its OpenGL backend when it is first imported, from ``MUJOCO_GL``. :func:`prepare_gl`
sets ``MUJOCO_GL=egl`` if it is unset; call it before anything imports ``mujoco`` (the CLI does).
Rendering is headless only: :class:`VideoRecorder` refuses any other backend than ``egl`` or
``osmesa`` with a :class:`~robot.exceptions.RenderError` that says how to fix it, and so does any
failure to create the renderer.

Videos:

* ``.mp4``: H.264 (libx264, ``yuv420p``, ``+faststart``), which browsers play, written through
  the ffmpeg binary that ``imageio-ffmpeg`` ships;
* ``.avi``: Motion-JPEG through OpenCV (for tools that want intra-only frames).

Callers that do not construct the recorder themselves (:func:`robot.replay.replay`,
:func:`robot.simulate.simulate` take only ``video_path``) choose frame rate, size and a progress
bar with :func:`video_settings`::

    with video_settings(fps=20.0, width_px=512, height_px=384, progress=True):
        replay(plan, video_path="run.mp4")
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import os
import sys
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from robot.exceptions import RenderError

if TYPE_CHECKING:
    from robot.mujoco_hand import MujocoHand

HEADLESS_BACKENDS: tuple[str, ...] = ("egl", "osmesa")
VIDEO_SUFFIXES: tuple[str, ...] = (".mp4", ".avi")


@dataclass(frozen=True)
class VideoSettings:
    """How :class:`VideoRecorder` renders when its caller gives no explicit value.

    Attributes:
        fps: Frames per second of simulated time [1/s] (> 0).
        width_px, height_px: Frame size [px] (even, >= 16: H.264 with yuv420p needs even sizes).
        camera: Camera name in the scene.
        progress: Show a per-frame tqdm bar on stderr while rendering.
        progress_position: The bar's line below the cursor (tqdm ``position``: 1 to show it
            under another process's bar).
        shadows: Draw shadows. Off by default: with a software OpenGL (llvmpipe) they make a
            frame about 4x slower (~160 ms instead of ~40 ms at 640 x 480), and the side camera
            shows only a faint shadow under the object.
        crf: H.264 constant rate factor (0-51, lower is better quality and larger files).
    """

    fps: float = 30.0
    width_px: int = 640
    height_px: int = 480
    camera: str = "side"
    progress: bool = False
    progress_position: int = 0
    shadows: bool = False
    crf: int = 23

    def __post_init__(self) -> None:
        if self.fps is None or not (math.isfinite(self.fps) and self.fps > 0):
            raise RenderError(f"`fps` must be a positive number, got {self.fps!r}")
        for name in ("width_px", "height_px"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 16 or v % 2:
                raise RenderError(f"`{name}` must be an even integer >= 16 [px], got {v!r}")
        if not isinstance(self.progress_position, int) or self.progress_position < 0:
            raise RenderError(f"`progress_position` must be an integer >= 0, got "
                              f"{self.progress_position!r}")
        if not isinstance(self.crf, int) or not 0 <= self.crf <= 51:
            raise RenderError(f"`crf` must be an integer in [0, 51], got {self.crf!r}")


_SETTINGS: contextvars.ContextVar[VideoSettings] = contextvars.ContextVar(
    "robot_video_settings", default=VideoSettings())


def current_video_settings() -> VideoSettings:
    """The settings in effect (the innermost :func:`video_settings`, else the defaults)."""
    return _SETTINGS.get()


@contextlib.contextmanager
def video_settings(**changes: Any) -> Iterator[VideoSettings]:
    """Within the block, recorders created without explicit values use these settings.

    Args:
        **changes: Fields of :class:`VideoSettings` (``fps``, ``width_px``, ``height_px``,
            ``camera``, ``progress``, ``progress_position``, ``shadows``, ``crf``).

    Raises:
        RenderError: an unknown field or an invalid value.
    """
    unknown = set(changes) - set(VideoSettings.__dataclass_fields__)
    if unknown:
        raise RenderError(f"unknown video setting(s) {sorted(unknown)}; valid: "
                          f"{', '.join(VideoSettings.__dataclass_fields__)}")
    token = _SETTINGS.set(replace(_SETTINGS.get(), **changes))
    try:
        yield _SETTINGS.get()
    finally:
        _SETTINGS.reset(token)


def prepare_gl(default: str = "egl") -> str:
    """Set ``MUJOCO_GL`` to ``default`` unless it is set; returns the value in effect.

    Only effective before ``mujoco`` is imported in this process.
    """
    return os.environ.setdefault("MUJOCO_GL", default)


def _backend_hint() -> str:
    backend = os.environ.get("MUJOCO_GL", "")
    late = "mujoco" in sys.modules
    return (
        f"MUJOCO_GL={backend!r}; headless rendering needs MUJOCO_GL=egl (libEGL) or "
        "MUJOCO_GL=osmesa (libosmesa6), set before mujoco is imported"
        + (" (mujoco was already imported in this process)" if late else "")
    )


def check_headless_backend() -> str:
    """The ``MUJOCO_GL`` backend in effect if it is a headless one.

    Raises:
        RenderError: ``MUJOCO_GL`` is unset or names another backend (glfw needs a display).
    """
    backend = os.environ.get("MUJOCO_GL", "").strip().lower()
    if backend not in HEADLESS_BACKENDS:
        raise RenderError(f"cannot render headless: {_backend_hint()}")
    return backend


class _H264Writer:
    """RGB frames -> H.264 MP4 through imageio-ffmpeg's ffmpeg (libx264, yuv420p, faststart)."""

    def __init__(self, path: Path, size: tuple[int, int], fps: float, crf: int) -> None:
        try:
            import imageio_ffmpeg
        except ImportError as exc:
            raise RenderError(
                "writing an .mp4 video needs the package imageio-ffmpeg (pip install "
                f"imageio-ffmpeg), or give a .avi path for Motion-JPEG: {exc}") from exc
        self._gen = imageio_ffmpeg.write_frames(
            str(path), size, fps=fps, codec="libx264", pix_fmt_in="rgb24",
            pix_fmt_out="yuv420p", quality=None, macro_block_size=2, ffmpeg_log_level="error",
            output_params=["-crf", str(crf), "-preset", "veryfast", "-movflags", "+faststart"])
        try:
            self._gen.send(None)  # starts ffmpeg
        except Exception as exc:  # noqa: BLE001 - ffmpeg reports as RuntimeError or OSError
            raise RenderError(f"cannot start ffmpeg to write {path}: {exc}") from exc

    def write(self, rgb: Any) -> None:
        self._gen.send(rgb)

    def close(self) -> None:
        self._gen.close()


class _MjpgWriter:
    """BGR frames -> Motion-JPEG AVI through OpenCV."""

    def __init__(self, path: Path, size: tuple[int, int], fps: float) -> None:
        import cv2

        self._writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), float(fps),
                                       size)
        if not self._writer.isOpened():
            raise RenderError(f"cannot open video file {path} for writing")

    def write(self, rgb: Any) -> None:
        self._writer.write(rgb[:, :, ::-1].copy())

    def close(self) -> None:
        self._writer.release()


class VideoRecorder:
    """Observer that renders a camera at ``fps`` and writes the video on :meth:`close`.

    Arguments left as ``None`` come from :func:`current_video_settings` (see
    :func:`video_settings`). With ``progress`` a tqdm bar on stderr counts the frames; its total
    is the frame count at the driver's simulated-time limit (an upper bound) and is set to the
    real count on :meth:`close`.

    Args:
        driver: The simulated hand (install with ``driver.add_observer(recorder)``).
        path: Output video path: ``.mp4`` (H.264) or ``.avi`` (Motion-JPEG).
        fps: Frames per second of simulated time [1/s].
        width_px, height_px: Frame size [px] (even).
        camera: Camera name in the scene.
        progress: Show a per-frame progress bar on stderr.

    Raises:
        RenderError: ``MUJOCO_GL`` is not a headless backend, no OpenGL renderer can be created,
            the suffix is not a video suffix, or the video file cannot be opened.
    """

    def __init__(
        self,
        driver: MujocoHand,
        path: str | Path,
        /,
        *,
        fps: float | None = None,
        width_px: int | None = None,
        height_px: int | None = None,
        camera: str | None = None,
        progress: bool | None = None,
    ) -> None:
        given = {"fps": fps, "width_px": width_px, "height_px": height_px, "camera": camera,
                 "progress": progress}
        s = replace(current_video_settings(), **{k: v for k, v in given.items() if v is not None})
        self.settings = s
        self._path = Path(path)
        suffix = self._path.suffix.lower()
        if suffix not in VIDEO_SUFFIXES:
            raise RenderError(f"video path {self._path}: the suffix must be one of "
                              f"{', '.join(VIDEO_SUFFIXES)} (.mp4: H.264, .avi: Motion-JPEG)")
        check_headless_backend()
        import mujoco

        try:
            self._renderer = mujoco.Renderer(driver.model, s.height_px, s.width_px)
        except Exception as exc:  # noqa: BLE001 - every backend fails differently
            raise RenderError(
                f"cannot create an OpenGL renderer ({_backend_hint()}): {exc}"
            ) from exc
        self._shadow_flag = mujoco.mjtRndFlag.mjRND_SHADOW
        self._tmp = self._path.with_name(f".{self._path.name}.tmp{self._path.suffix}")
        size = (s.width_px, s.height_px)
        try:
            self._writer: _H264Writer | _MjpgWriter = (
                _H264Writer(self._tmp, size, s.fps, s.crf) if suffix == ".mp4"
                else _MjpgWriter(self._tmp, size, s.fps))
        except BaseException:
            self._renderer.close()
            self._tmp.unlink(missing_ok=True)
            raise
        self._frame_dt = 1.0 / s.fps
        self._next_t = 0.0
        self.n_frames = 0
        self._bar = None
        if s.progress:
            from tqdm import tqdm

            limit = driver.time_limit_s
            total = (math.floor(limit * s.fps) + 1) if limit is not None else None
            self._bar = tqdm(total=total, desc=f"render {self._path.name}", unit="frame",
                             file=sys.stderr, dynamic_ncols=True, leave=True,
                             position=s.progress_position)

    def __call__(self, driver: MujocoHand) -> None:
        if driver.data.time + 1e-9 < self._next_t:
            return
        self._next_t += self._frame_dt
        self._renderer.update_scene(driver.data, camera=self.settings.camera)
        self._renderer.scene.flags[self._shadow_flag] = int(self.settings.shadows)
        self._writer.write(self._renderer.render())
        self.n_frames += 1
        if self._bar is not None:
            self._bar.update(1)

    def close(self) -> Path:
        """Finish the file (atomic rename) and free the renderer; returns the path."""
        try:
            self._writer.close()
        finally:
            self._renderer.close()
            if self._bar is not None:
                self._bar.total = self.n_frames
                self._bar.close()
        os.replace(self._tmp, self._path)
        return self._path
