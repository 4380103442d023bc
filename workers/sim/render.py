"""Frames of a MuJoCo env for gymnasium's render modes (``rgb_array``, ``depth_array``, ``human``).

Rendering needs an OpenGL backend; none is touched until a frame is asked for,
so an env made with ``render_mode="rgb_array"`` (what SB3's ``make_vec_env``
asks for by default) trains on a machine without any. A frame requested where
no backend works raises :class:`~workers.errors.WorkerError` saying what to set.
Headless Linux defaults to EGL (``workers.sim`` sets ``MUJOCO_GL=egl`` when
neither ``MUJOCO_GL`` nor ``DISPLAY`` is set, before MuJoCo is imported).

``human`` opens MuJoCo's viewer, which needs a display: where there is none (Linux
without ``DISPLAY`` or ``WAYLAND_DISPLAY``) GLFW's failure makes MuJoCo exit the
whole process, so :func:`open_viewer` refuses first with a clear error, and an env's
``metadata["render_modes"]`` (:func:`available_modes`) leaves ``human`` out, so
``check_env``'s render checks try only the modes that can work here.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from typing import Any

import mujoco
import numpy as np

from workers.errors import WorkerError

RENDER_MODES = ("human", "rgb_array", "depth_array")
DEFAULT_SIZE = (240, 320)  # height, width: small enough for a training video


def has_display() -> bool:
    """Whether a window can open here (Linux: ``DISPLAY`` or ``WAYLAND_DISPLAY`` is set)."""
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def available_modes(modes: Iterable[str]) -> list[str]:
    """``modes`` without ``human`` where no display exists (an env's ``metadata["render_modes"]``)."""
    return [m for m in modes if m != "human" or has_display()]


def open_viewer(model: mujoco.MjModel, data: mujoco.MjData) -> Any:
    """MuJoCo's passive viewer; a :class:`WorkerError` (not a process exit) without a display."""
    if not has_display():
        raise WorkerError(
            "render_mode 'human' needs a display: neither DISPLAY nor WAYLAND_DISPLAY is set",
            hint="use render_mode='rgb_array' on a machine without one",
        )
    try:
        import mujoco.viewer

        return mujoco.viewer.launch_passive(model, data)
    except Exception as e:
        raise WorkerError(
            f"render_mode 'human' needs a display: {type(e).__name__}: {e}",
            hint="use render_mode='rgb_array' on a machine without one",
        ) from e


def open_renderer(model: mujoco.MjModel, height: int, width: int) -> Any:
    """A ``mujoco.Renderer``; a :class:`WorkerError` saying what to set where no GL backend works."""
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as e:  # no GL platform: GLFW without a display, no EGL library...
        raise WorkerError(
            f"no OpenGL backend to render frames: {type(e).__name__}: {e}",
            hint="set MUJOCO_GL=egl (GPU or Mesa EGL) or MUJOCO_GL=osmesa, "
            "or train without rendering (render_mode=None)",
        ) from e


class FrameRenderer:
    """Renders ``model``/``data`` from a fixed camera looking at the table."""

    def __init__(self, model: mujoco.MjModel, mode: str, size: tuple[int, int] = DEFAULT_SIZE) -> None:
        if mode not in RENDER_MODES:
            raise WorkerError(f"render_mode {mode!r} is not supported", hint="one of " + ", ".join(RENDER_MODES))
        self.model = model
        self.mode = mode
        self.height = min(size[0], int(model.vis.global_.offheight))
        self.width = min(size[1], int(model.vis.global_.offwidth))
        self._renderer: Any = None
        self._viewer: Any = None
        self.camera = mujoco.MjvCamera()
        self.camera.lookat[:] = (0.0, 0.0, 0.05)
        self.camera.distance, self.camera.azimuth, self.camera.elevation = 0.9, 135.0, -25.0

    def render(self, data: mujoco.MjData) -> np.ndarray | None:
        """The frame (H x W x 3 uint8, or H x W float32 metres for depth); None for ``human``."""
        if self.mode == "human":
            self._show(data)
            return None
        renderer = self._open()
        renderer.update_scene(data, camera=self.camera)
        if self.mode == "depth_array":
            renderer.enable_depth_rendering()
        frame: np.ndarray = renderer.render()
        if self.mode == "depth_array":
            renderer.disable_depth_rendering()
        return frame

    def _open(self) -> Any:
        if self._renderer is None:
            self._renderer = open_renderer(self.model, self.height, self.width)
        return self._renderer

    def _show(self, data: mujoco.MjData) -> None:
        if self._viewer is None:
            self._viewer = open_viewer(self.model, data)
        self._viewer.sync()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
