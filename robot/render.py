"""Headless video of a simulated run (``mujoco.Renderer`` on EGL or OSMesa).

MuJoCo picks its OpenGL backend when it is first imported, from ``MUJOCO_GL``. :func:`prepare_gl`
sets ``MUJOCO_GL=egl`` if it is unset; call it before anything imports ``mujoco`` (the CLI does).
Any
failure to create the renderer becomes a :class:`~robot.exceptions.RenderError` that says which
backend was tried and how to fix it.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from robot.exceptions import RenderError

if TYPE_CHECKING:
    from robot.mujoco_hand import MujocoHand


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


class VideoRecorder:
    """Observer that renders the ``side`` camera at ``fps`` and writes an MP4 on :meth:`close`.

    Args:
        driver: The simulated hand (install with ``driver.add_observer(recorder)``).
        path: Output video path (``.mp4``: codec mp4v; ``.avi``: MJPG).
        fps: Frames per second of simulated time.
        width_px, height_px: Frame size [px].
        camera: Camera name in the scene.

    Raises:
        RenderError: no working OpenGL backend, or the video file cannot be opened.
    """

    def __init__(
        self,
        driver: MujocoHand,
        path: str | Path,
        /,
        *,
        fps: float = 30.0,
        width_px: int = 640,
        height_px: int = 480,
        camera: str = "side",
    ) -> None:
        import cv2
        import mujoco

        if not fps > 0:
            raise RenderError(f"`fps` must be positive, got {fps!r}")
        try:
            self._renderer = mujoco.Renderer(driver.model, height_px, width_px)
        except Exception as exc:  # noqa: BLE001 - every backend fails differently
            raise RenderError(
                f"cannot create an OpenGL renderer ({_backend_hint()}): {exc}"
            ) from exc
        self._camera = camera
        self._path = Path(path)
        fourcc = "MJPG" if self._path.suffix.lower() == ".avi" else "mp4v"
        self._tmp = self._path.with_name(f".{self._path.name}.tmp{self._path.suffix}")
        self._writer = cv2.VideoWriter(
            str(self._tmp), cv2.VideoWriter_fourcc(*fourcc), float(fps), (width_px, height_px)
        )
        if not self._writer.isOpened():
            self._renderer.close()
            raise RenderError(f"cannot open video file {self._path} for writing")
        self._frame_dt = 1.0 / fps
        self._next_t = 0.0
        self.n_frames = 0

    def __call__(self, driver: MujocoHand) -> None:
        if driver.data.time + 1e-9 < self._next_t:
            return
        self._next_t += self._frame_dt
        self._renderer.update_scene(driver.data, camera=self._camera)
        rgb = self._renderer.render()
        self._writer.write(rgb[:, :, ::-1].copy())
        self.n_frames += 1

    def close(self) -> Path:
        """Finish the file (atomic rename) and free the renderer; returns the path."""
        self._writer.release()
        self._renderer.close()
        os.replace(self._tmp, self._path)
        return self._path
