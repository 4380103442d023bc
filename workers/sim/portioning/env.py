"""``graspcamp/Portioning-v0``: grasp a target weight of noodles from a tray (seed 003).

One env step is one grasp attempt (the paper's time step t, Fig. 17): the action
picks the grasp, the scene executes and weighs it, the portion is dropped back
into the tray at a random drop pose, and the next observation is taken.

Observation (Dict): ``image`` uint8 (2, 24, 32): channel 0 the depth view as
height above the tray floor (0-255 over 0-6 cm), channel 1 the noodle mask
(255 where noodles are, as the paper's detector gives it); ``weights`` float32
(2,): the last grasped weight w_grasp / 200 g and the tray's weight w_tray /
the nominal tray load, both read from the simulated scale.

Action Box(-1, 1, (4,)): ``p_x``, ``p_y`` over the image columns and rows (a
pixel off the mask moves to the nearest mask pixel, as the paper's spaghetti
marker does), ``d_insert`` onto 0-1 cm below the surface at that pixel, and
``d_gripper`` onto the opening ``WIDTH_RANGE_M``.

Reward: ``c exp(-(w - mu)^2 / (2 sigma^2))`` of the grasped weight w (Eq. 7), in
[0, c]. An episode terminates when |w - mu| <= tolerance (the paper's done), and
is truncated after ``max_grasps`` attempts. The tray is refilled with a fresh
pile every ``replenish_every`` grasps (the paper replaced its spaghetti every
1000), when it holds under ``REFILL_BELOW`` of its load (strands lost over the
walls), and whenever ``reset(options={"new_pile": True})`` asks. A seeded
``reset(seed=s)`` always starts the pile of seed s (cached after its first
settle), so that the same seed and actions give the same grasps (gymnasium's
seeding contract, checked by ``check_env``); an unseeded reset keeps the tray.

``augmentation=True`` applies the paper's data augmentation to what the agent
sees (training only): image noise, a depth gain and offset (the depth analogue
of lighting changes), a shift of up to one pixel (geometric), and Gaussian noise
on both weights (sensor variability and the tray's natural weight fluctuation).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from workers.errors import PhysicsError, WorkerError
from workers.sim.portioning.noodles import bundle_for
from workers.sim.portioning.scene import (
    BRISK,
    CHEAP,
    IMAGE_HW,
    INSERT_MAX_M,
    LEGACY,
    MAX_HEIGHT_M,
    MAX_WEIGHT_G,
    WIDTH_RANGE_M,
    GraspResult,
    PortioningScene,
)
from workers.sim.render import RENDER_MODES, FrameRenderer, available_modes

MASK_MIN_HEIGHT_M = 0.003
REFILL_BELOW = 0.7
"""A fresh pile at the next reset once the tray holds less than this share of its load
(strands left on the walls or the table, as a worker would top the tray up)."""
SCENE_DEFAULTS: Mapping[str, Any] = {
    "bundles": 44, "tray_load_g": 300.0, "max_grasps": 5, "replenish_every": 1000, "physics": "cheap",
}
PHYSICS = {"cheap": CHEAP, "legacy": LEGACY, "brisk": BRISK}
PILE_CACHE_SIZE = 64
"""Settled piles kept per env, by seed: every policy of a campaign meets the same
seeded piles, and settling one costs about as much as a grasp."""


class PortioningEnv(gym.Env[dict[str, np.ndarray], np.ndarray]):
    """Portion ``target_g`` of ``noodle`` from a tray on a scale.

    Args:
        noodle: catalog id (``spaghetti``, ``champon``, ``udon``, ``soba``).
        target_g: mu, the target weight.
        sigma_g: sigma of the reward's Gaussian (the allowable error).
        tolerance_g: |w - mu| that ends an episode as a success.
        reward_scale: c.
        bundles / tray_load_g: the tray's fill (see workers.sim.portioning.noodles).
        max_grasps: attempts per episode before truncation.
        replenish_every: grasps between fresh piles.
        physics: ``cheap`` (default), ``legacy`` (the first build's solver budget and
            phase durations) or ``brisk`` (a cheaper drop, not adopted); see
            :class:`workers.sim.portioning.scene.Physics`.
        augmentation: augment the observations (training).
        recover_physics: on a physics failure (MuJoCo's bad-qacc reset) start a fresh
            pile and truncate the episode instead of raising (training: one bad step
            must not end a run; trials raise, so the failure is an error, not a grasp).
    """

    metadata: dict[str, Any] = {"render_modes": list(RENDER_MODES), "render_fps": 1}  # noqa: RUF012

    def __init__(
        self,
        noodle: str = "spaghetti",
        *,
        target_g: float = 50.0,
        sigma_g: float = 5.0,
        tolerance_g: float = 5.0,
        reward_scale: float = 1.0,
        bundles: int = int(SCENE_DEFAULTS["bundles"]),
        tray_load_g: float = float(SCENE_DEFAULTS["tray_load_g"]),
        max_grasps: int = int(SCENE_DEFAULTS["max_grasps"]),
        replenish_every: int = int(SCENE_DEFAULTS["replenish_every"]),
        augmentation: bool = False,
        recover_physics: bool = False,
        physics: str = str(SCENE_DEFAULTS["physics"]),
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise WorkerError(f"render_mode {render_mode!r} is not supported", hint="one of " + ", ".join(RENDER_MODES))
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_modes": available_modes(RENDER_MODES)}
        self._frames: FrameRenderer | None = None
        if not (0 < target_g < MAX_WEIGHT_G) or sigma_g <= 0 or tolerance_g <= 0 or max_grasps < 1:
            raise WorkerError(
                f"portioning env: target_g={target_g}, sigma_g={sigma_g}, tolerance_g={tolerance_g}, "
                f"max_grasps={max_grasps}",
                hint=f"need 0 < target_g < {MAX_WEIGHT_G:g}, sigma_g > 0, tolerance_g > 0, max_grasps >= 1",
            )
        self.noodle = noodle
        self.target_g = float(target_g)
        self.sigma_g = float(sigma_g)
        self.tolerance_g = float(tolerance_g)
        self.reward_scale = float(reward_scale)
        self.tray_load_g = float(tray_load_g)
        self.max_grasps = int(max_grasps)
        self.replenish_every = int(replenish_every)
        self.augmentation = bool(augmentation)
        self.recover_physics = bool(recover_physics)
        self.physics_errors = 0
        if physics not in PHYSICS:
            raise WorkerError(f"portioning env: physics={physics!r}", hint="one of: " + ", ".join(PHYSICS))
        self.scene = PortioningScene(bundle_for(noodle, tray_load_g, bundles), bundles, PHYSICS[physics])
        self._piles: dict[int, tuple[np.ndarray, Mapping[str, Any]]] = {}
        rows, cols = IMAGE_HW
        self.observation_space = spaces.Dict({  # type: ignore[assignment]
            "image": spaces.Box(0, 255, (2, rows, cols), dtype=np.uint8),
            "weights": spaces.Box(0.0, 5.0, (2,), dtype=np.float32),
        })
        self.action_space = spaces.Box(-1.0, 1.0, (4,), dtype=np.float32)
        self._grasps_on_pile = 0
        self._episode_grasps = 0
        self._last_grasp_g = 0.0
        self._height = np.zeros(IMAGE_HW)
        self._has_pile = False
        self.last_grasp: GraspResult | None = None
        self.total_grasps = 0
        self.episodes = 0

    # ------------------------------------------------------------------ gym API

    def render(self) -> np.ndarray | None:
        """A frame of the tray (one per grasp: ``render_fps`` 1) in ``render_mode``; None without one."""
        if self.render_mode is None:
            return None
        if self._frames is None:
            self._frames = FrameRenderer(self.scene.model, self.render_mode)
        return self._frames.render(self.scene.data)

    def close(self) -> None:
        if self._frames is not None:
            self._frames.close()
            self._frames = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        super().reset(seed=seed)
        options = options or {}
        depleted = self.scene.last_weight_g < REFILL_BELOW * self.tray_load_g
        renew = seed is not None or options.get("new_pile") or self._grasps_on_pile >= self.replenish_every
        if renew or not self._has_pile or depleted:
            self._fresh_pile(seed)
            self._grasps_on_pile = 0
            self._has_pile = True
        self._episode_grasps = 0
        self._last_grasp_g = 0.0
        self.episodes += 1
        return self._observe(), {"tray_g": self.scene.last_weight_g}

    def step(self, action: np.ndarray) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(4), -1.0, 1.0)
        row, col = self.action_pixel(a)
        x, y = self.scene.pixel_xy(row, col)
        surface = float(self._height[row, col])
        insert = (a[2] + 1.0) / 2.0 * INSERT_MAX_M
        lo, hi = WIDTH_RANGE_M
        width = lo + (a[3] + 1.0) / 2.0 * (hi - lo)
        try:
            grasp = self.scene.grasp(x, y, insert, width, surface)
            self.scene.drop(self.np_random)
        except PhysicsError:
            if not self.recover_physics:
                raise
            # Training goes on from a fresh pile; the failed attempt earns nothing.
            self.physics_errors += 1
            self.scene.new_pile(self.np_random)
            self._grasps_on_pile = 0
            self._last_grasp_g = 0.0
            info = {"grasped_g": 0.0, "error_g": -self.target_g, "is_success": False, "physics_error": True,
                    "tray_g": self.scene.last_weight_g, "pixel": (row, col), "insert_m": insert, "width_m": width}
            return self._observe(), 0.0, False, True, info
        self.last_grasp = grasp
        self._grasps_on_pile += 1
        self._episode_grasps += 1
        self.total_grasps += 1
        w = grasp.grasped_g
        self._last_grasp_g = w
        reward = self.reward(w)
        success = abs(w - self.target_g) <= self.tolerance_g
        truncated = not success and self._episode_grasps >= self.max_grasps
        info = {
            "grasped_g": w, "error_g": w - self.target_g, "is_success": success,
            "tray_g": self.scene.last_weight_g, "pixel": (row, col), "insert_m": insert, "width_m": width,
        }
        return self._observe(), reward, success, truncated, info

    # ------------------------------------------------------------------ pieces

    def _fresh_pile(self, seed: int | None) -> None:
        """A new settled pile; for a seeded reset, the cached one of that seed if there is one.

        The cache holds the scene's full integration state and the env's random
        generator as they were after settling, so a cached pile continues exactly as
        a re-settled one would (tests/workers/sim/test_portioning.py checks it).
        """
        cached = self._piles.get(seed) if seed is not None else None
        if cached is not None:
            self.scene.restore(cached[0])
            self.np_random.bit_generator.state = cached[1]
            return
        self.scene.new_pile(self.np_random)
        if seed is not None:
            self._piles[seed] = (self.scene.snapshot(), self.np_random.bit_generator.state)
            while len(self._piles) > PILE_CACHE_SIZE:
                del self._piles[next(iter(self._piles))]

    def reward(self, grasped_g: float) -> float:
        """Eq. 7: the Gaussian of the grasped weight around the target, scaled by c."""
        return float(self.reward_scale * np.exp(-((grasped_g - self.target_g) ** 2) / (2 * self.sigma_g**2)))

    def action_pixel(self, action: np.ndarray) -> tuple[int, int]:
        """The image pixel of an action's (p_x, p_y), moved onto the noodle mask."""
        rows, cols = IMAGE_HW
        col = round((float(action[0]) + 1.0) / 2.0 * (cols - 1))
        row = round((float(action[1]) + 1.0) / 2.0 * (rows - 1))
        mask = self._height > MASK_MIN_HEIGHT_M
        if not mask[row, col] and mask.any():
            rr, cc = np.nonzero(mask)
            k = int(np.argmin((rr - row) ** 2 + (cc - col) ** 2))
            row, col = int(rr[k]), int(cc[k])
        return row, col

    def _observe(self) -> dict[str, np.ndarray]:
        self._height = self.scene.height_map()
        depth = self._height / MAX_HEIGHT_M * 255.0
        mask = (self._height > MASK_MIN_HEIGHT_M).astype(np.float64) * 255.0
        w_grasp, w_tray = self._last_grasp_g, self.scene.last_weight_g
        if self.augmentation:
            depth, mask, w_grasp, w_tray = self._augment(depth, mask, w_grasp, w_tray)
        image = np.stack([depth, mask]).clip(0, 255).astype(np.uint8)
        weights = np.array(
            [np.clip(w_grasp, 0, MAX_WEIGHT_G) / MAX_WEIGHT_G, np.clip(w_tray / self.tray_load_g, 0.0, 5.0)],
            dtype=np.float32,
        )
        return {"image": image, "weights": weights}

    def _augment(
        self, depth: np.ndarray, mask: np.ndarray, w_grasp: float, w_tray: float
    ) -> tuple[np.ndarray, np.ndarray, float, float]:
        rng = self.np_random
        depth = depth * rng.uniform(0.9, 1.1) + rng.uniform(-8.0, 8.0) + rng.normal(0.0, 4.0, depth.shape)
        shift = (int(rng.integers(-1, 2)), int(rng.integers(-1, 2)))
        depth = np.roll(depth, shift, axis=(0, 1))
        mask = np.roll(mask, shift, axis=(0, 1))
        return depth, mask, w_grasp + rng.normal(0.0, 2.0), w_tray + rng.normal(0.0, 5.0)


__all__ = ["SCENE_DEFAULTS", "PortioningEnv"]
