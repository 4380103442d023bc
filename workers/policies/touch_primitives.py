"""Seed 004's touch-triggered grasp primitives for the soft hand (``touch-primitives-v1``) and a baseline.

Training (the ``pooled`` fit path, demonstrations of source ``softhand_handle``):
the demonstrations job runs the simulated primitive identification
(:mod:`workers.sim.soft_hand.demonstrations`: a person grasps a tennis ball on a
pole from the 13 directions, 3 times each); the fit averages, per direction, the
window vectors of its demonstrations (renormalised by their maximum) and their
final wrist poses (translation and roll): 13 primitives, each an acceleration
profile and a pose. Nothing is fitted beyond that: the paper's selector is a
nearest-template match, not a learned classifier.

At a trial the policy watches the IMU stream (its observations: raw readings and
the fingertip-to-reference calibration, never the simulator), detects a contact
(0.5 g spike and rebound), rejects it as a bump when the four fingers' mean
flexion rate at the spike exceeds ``reject_dps`` (the paper's 15 deg/s by default:
pushed from above; its gyro rule, see workers.sim.soft_hand.imu), and otherwise
answers the primitive whose profile correlates best with the window. ``touch-close-v1`` is the no-primitive baseline: the same
detection and rejection, then the hand closes in place.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from workers.errors import WorkerError, did_you_mean

if TYPE_CHECKING:
    from workers.policies.context import PolicyContext

PARAMS = {"contact_threshold_g": 0.5, "window_samples": 30, "reject_dps": 15.0}
SCENE = "soft_handover"
"""The sim scene these policies run in (also their registry metadata, which the runner reads)."""


def _params(params: Mapping[str, Any]) -> dict[str, float]:
    unknown = sorted(set(params) - set(PARAMS))
    if unknown:
        raise WorkerError(
            f"touch primitives: unknown parameter(s) {unknown}", hint=did_you_mean(unknown[0], PARAMS)
        )
    out = {**PARAMS, **params}
    if int(out["window_samples"]) != 30:
        raise WorkerError("touch primitives: window_samples must be 30",
                          hint="the stored profiles are 30-sample windows (Sec. III-B)")
    return {k: float(v) for k, v in out.items()}


class TouchPolicy:
    """Detect, reject bumps, then grasp with a primitive (or in place when it has none)."""

    scene = SCENE

    def __init__(self, params: Mapping[str, Any], primitives: Mapping[str, Any] | None) -> None:
        self.params = _params(params)
        self.primitives = primitives
        self.detector: Any = None

    def reset(self, context: PolicyContext) -> None:
        from workers.sim.soft_hand.imu import ContactDetector

        self.detector = ContactDetector(threshold_g=self.params["contact_threshold_g"])

    def act(self, observation: Mapping[str, Any]) -> dict[str, Any] | None:
        from workers.sim.soft_hand.imu import ImuSample, best_match

        sample = ImuSample(float(observation["t"]), np.asarray(observation["acc"]),
                           np.asarray(observation["gyro"]), np.asarray(observation["rot"]))
        contact = self.detector.push(sample)
        if contact is None:
            return None
        if contact.flexion_rate_dps > self.params["reject_dps"]:
            return {"reject": True, "flexion_rate_dps": contact.flexion_rate_dps}
        base = {"contact_t": contact.t, "peak_g": round(contact.peak_g, 3), "peak_imu": contact.peak_imu,
                "flexion_rate_dps": round(contact.flexion_rate_dps, 2),
                "finger_flexion_dps": [round(float(v), 2) for v in contact.finger_flexion_dps]}
        if not self.primitives:
            return {**base, "primitive": "close_in_place", "translation": [0.0, 0.0, 0.0], "roll": 0.0}
        profiles = {n: p["profile"] for n, p in self.primitives.items()}
        name, score = best_match(contact.vector, profiles)
        prim = self.primitives[name]
        return {**base, "primitive": name, "correlation": round(score, 4),
                "translation": list(prim["translation"]), "roll": float(prim["roll"])}


class TouchPrimitivesFactory:
    """``touch-primitives-v1``: ``factory(params, artifact)`` for trials, ``fit`` for its fit job."""

    def __call__(self, params: Mapping[str, Any], artifact: bytes | None) -> TouchPolicy:
        if artifact is None:
            raise WorkerError("touch-primitives-v1 needs its fitted primitives",
                              hint="the campaign's train section makes the fit job")
        data = json.loads(artifact)
        return TouchPolicy(params, data["primitives"])

    @staticmethod
    def demonstration_set(blob: bytes) -> dict[str, Any]:
        """Decode a ``softhand_handle`` demonstrations artifact (JSON)."""
        data: dict[str, Any] = json.loads(blob)
        return data

    def fit(self, sets: Sequence[Mapping[str, Any]], *, object_id: str | None,
            policy_params: Mapping[str, Any], train: Mapping[str, Any], seed: int) -> bytes:
        """Extract the primitives (Sec. III-B) from the demonstrations; the artifact is JSON."""
        _params(policy_params)
        by_dir: dict[str, list[Mapping[str, Any]]] = {}
        for s in sets:
            for demo in s["demonstrations"]:
                if demo.get("vector") is not None:
                    by_dir.setdefault(demo["direction"], []).append(demo)
        if not by_dir:
            raise WorkerError("touch primitives: no demonstration produced a contact window",
                              hint="the contact spikes stayed under the threshold; demonstrate faster")
        primitives: dict[str, Any] = {}
        for direction, demos in sorted(by_dir.items(), key=lambda kv: int(kv[0][1:])):
            verified = [d for d in demos if d["verified"]] or demos
            profile = np.mean([d["vector"] for d in demos], axis=0)
            profile /= max(float(np.max(np.abs(profile))), 1e-12)
            primitives[direction] = {
                "profile": np.round(profile, 5).tolist(),
                "translation": np.round(np.mean([d["translation"] for d in verified], axis=0), 5).tolist(),
                "roll": round(float(np.mean([d["roll"] for d in verified])), 4),
                "demonstrations": len(demos),
                "verified": sum(bool(d["verified"]) for d in demos),
            }
        total = sum(len(s["demonstrations"]) for s in sets)
        meta = {"demonstrations": total, "with_window": sum(len(v) for v in by_dir.values()),
                "directions": len(primitives), "seed": seed}
        return json.dumps({"primitives": primitives, "meta": meta}, sort_keys=True).encode()


def touch_close(params: Mapping[str, Any], artifact: bytes | None) -> TouchPolicy:
    """``touch-close-v1``: the no-primitive baseline (close the hand in place on contact)."""
    return TouchPolicy(params, None)


touch_primitives = TouchPrimitivesFactory()
