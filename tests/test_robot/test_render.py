"""Headless video settings and backend checks (the H.264 file itself is tested end to end in
``tests/test_scalegrasp/test_cli_replay.py``)."""

from __future__ import annotations

import pytest

from robot.exceptions import RenderError
from robot.render import (
    VideoSettings,
    check_headless_backend,
    current_video_settings,
    video_settings,
)


def test_only_headless_backends_are_accepted(monkeypatch):
    for backend in ("egl", "osmesa", "EGL"):
        monkeypatch.setenv("MUJOCO_GL", backend)
        assert check_headless_backend() == backend.lower()
    for backend in ("glfw", ""):
        monkeypatch.setenv("MUJOCO_GL", backend)
        with pytest.raises(RenderError, match="MUJOCO_GL=egl .*MUJOCO_GL=osmesa"):
            check_headless_backend()
    monkeypatch.delenv("MUJOCO_GL")
    with pytest.raises(RenderError, match="headless"):
        check_headless_backend()


def test_video_settings_are_validated_and_scoped():
    with pytest.raises(RenderError, match="width_px"):
        VideoSettings(width_px=641)
    with pytest.raises(RenderError, match="fps"):
        VideoSettings(fps=0.0)
    with pytest.raises(RenderError, match="unknown video setting"):
        with video_settings(colour="red"):
            pass
    before = current_video_settings()
    with video_settings(fps=12.5, progress=True) as s:
        assert s.fps == 12.5 and s.progress and current_video_settings() == s
        assert s.width_px == before.width_px  # the others are kept
    assert current_video_settings() == before
