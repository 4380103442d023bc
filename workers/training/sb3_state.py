"""Save and restore stable-baselines3 models without pickle: tensors, arrays and JSON only.

SB3's own ``save``/``load`` keep spaces, schedules and classes as cloudpickle
inside the zip, so loading one runs whatever code it names. graspcamp's formats
are zips of exactly these members, each read by a loader that executes nothing:

- ``meta.json``: format, algorithm, policy class name, observation and action
  spaces (Box, Discrete, MultiDiscrete, MultiBinary, Dict of them), policy kwargs
  (classes named ``module:qualname`` and resolved only inside torch,
  stable_baselines3 and sb3_contrib);
- ``policy.pt`` (model) or ``tensors.pt`` (checkpoint): state dicts and tensors,
  read with ``torch.load(weights_only=True)``;
- ``state.json`` (checkpoint): the algorithm's scalar attributes (timesteps,
  update counters...), RNG states, the episode windows;
- ``replay.npz`` (checkpoint of an off-policy algorithm): the filled part of the
  replay buffer, read with ``numpy.load(allow_pickle=False)``.

Anything else (a pickle, a zip with other members, a tensor file holding
objects) is refused with :class:`UnsafeCheckpointError`.
"""

from __future__ import annotations

import importlib
import io
import json
import random
import zipfile
from collections import deque
from collections.abc import Mapping
from typing import Any

import numpy as np

from workers.errors import WorkerError

MODEL_FORMAT = "graspcamp-sb3-model-v1"
CHECKPOINT_FORMAT = "graspcamp-sb3-checkpoint-v1"
_MEMBERS = {
    MODEL_FORMAT: {"meta.json", "policy.pt"},
    CHECKPOINT_FORMAT: {"meta.json", "tensors.pt", "state.json", "replay.npz"},
}
_CLASS_MODULES = ("torch.", "stable_baselines3.", "sb3_contrib.", "workers.policies.")
_SKIP_SCALARS = {"verbose", "device", "tensorboard_log", "_custom_logger", "start_time"}


class UnsafeCheckpointError(WorkerError):
    """A model or checkpoint that is not in graspcamp's pickle-free format."""


# ------------------------------------------------------------------ spaces, classes


def space_to_json(space: Any) -> dict[str, Any]:
    from gymnasium import spaces

    if isinstance(space, spaces.Box):
        return {"type": "Box", "low": space.low.tolist(), "high": space.high.tolist(),
                "shape": list(space.shape), "dtype": str(space.dtype)}  # fmt: skip
    if isinstance(space, spaces.Discrete):
        return {"type": "Discrete", "n": int(space.n), "start": int(space.start)}
    if isinstance(space, spaces.MultiDiscrete):
        return {"type": "MultiDiscrete", "nvec": space.nvec.tolist()}
    if isinstance(space, spaces.MultiBinary):
        return {"type": "MultiBinary", "n": np.asarray(space.n).tolist()}
    if isinstance(space, spaces.Dict):
        return {"type": "Dict", "spaces": {k: space_to_json(s) for k, s in space.spaces.items()}}
    raise WorkerError(f"cannot save a {type(space).__name__} space", hint="Box, Discrete, MultiDiscrete, MultiBinary, Dict")


def space_from_json(data: Mapping[str, Any]) -> Any:
    from gymnasium import spaces

    kind = data.get("type")
    if kind == "Box":
        dtype = np.dtype(str(data["dtype"]))
        low = np.asarray(data["low"], dtype=dtype)
        return spaces.Box(low, np.asarray(data["high"], dtype=dtype), tuple(data["shape"]), dtype)
    if kind == "Discrete":
        return spaces.Discrete(int(data["n"]), start=int(data.get("start", 0)))
    if kind == "MultiDiscrete":
        return spaces.MultiDiscrete(np.asarray(data["nvec"], dtype=np.int64))
    if kind == "MultiBinary":
        return spaces.MultiBinary(data["n"])
    if kind == "Dict":
        return spaces.Dict({k: space_from_json(v) for k, v in dict(data["spaces"]).items()})
    raise UnsafeCheckpointError(f"unknown space type {kind!r} in a model file")


def _encode(value: Any) -> Any:
    """Policy kwargs as JSON: classes as {"class": "module:qualname"}."""
    if isinstance(value, type):
        return {"class": f"{value.__module__}:{value.__qualname__}"}
    if isinstance(value, Mapping):
        return {"dict": {str(k): _encode(v) for k, v in value.items()}}
    if isinstance(value, list | tuple):
        return [_encode(v) for v in value]
    if value is None or isinstance(value, bool | int | float | str):
        return value
    raise WorkerError(f"cannot save policy kwarg value {value!r}", hint="use numbers, strings, lists and classes")


def _decode(value: Any) -> Any:
    if isinstance(value, list):
        return [_decode(v) for v in value]
    if isinstance(value, dict) and "class" in value:
        return resolve_class(str(value["class"]))
    if isinstance(value, dict) and "dict" in value:
        return {k: _decode(v) for k, v in dict(value["dict"]).items()}
    return value


def resolve_class(name: str) -> Any:
    """``module:qualname`` -> the class, only inside torch / SB3 / sb3-contrib / workers.policies
    (policy networks of our own, such as seed 003's depth-and-weights extractor)."""
    module, _, qualname = name.partition(":")
    if not (module + ".").startswith(_CLASS_MODULES):
        raise UnsafeCheckpointError(f"model file names class {name!r} outside torch, SB3 and graspcamp's policies: refused")
    obj: Any = importlib.import_module(module)
    for part in qualname.split("."):
        obj = getattr(obj, part)
    if not isinstance(obj, type):
        raise UnsafeCheckpointError(f"model file names {name!r}, which is not a class")
    return obj


# ------------------------------------------------------------------ zip container


def _zip(members: Mapping[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_STORED) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return buf.getvalue()


def _unzip(blob: bytes, fmt: str, what: str) -> dict[str, bytes]:
    if not zipfile.is_zipfile(io.BytesIO(blob)):
        raise UnsafeCheckpointError(
            f"{what} is not a graspcamp zip (a pickle, or SB3's own zip?): refused, nothing was loaded",
            hint="graspcamp loads only its pickle-free format (workers.training.sb3_state)",
        )
    with zipfile.ZipFile(io.BytesIO(blob)) as z:
        names = set(z.namelist())
        if not names <= _MEMBERS[fmt] or "meta.json" not in names:
            raise UnsafeCheckpointError(f"{what} holds unexpected members {sorted(names - _MEMBERS[fmt])}: refused")
        members = {n: z.read(n) for n in names}
    meta = json.loads(members["meta.json"])
    if meta.get("format") != fmt:
        raise UnsafeCheckpointError(f"{what} has format {meta.get('format')!r}, expected {fmt!r}")
    return members


def _torch_bytes(obj: Any) -> bytes:
    import torch

    buf = io.BytesIO()
    torch.save(obj, buf)
    return buf.getvalue()


def _torch_load(data: bytes, what: str) -> Any:
    import pickle

    import torch

    try:
        return torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as e:  # weights_only found something that is not a tensor
        raise UnsafeCheckpointError(f"{what}: tensor file holds objects, not only tensors: refused ({e})") from e


def _meta(model: Any, policy: str, fmt: str) -> dict[str, Any]:
    return {
        "format": fmt,
        "algorithm": f"{type(model).__module__}:{type(model).__qualname__}",
        "policy": policy,
        "policy_class": f"{type(model.policy).__module__}:{type(model.policy).__qualname__}",
        "observation_space": space_to_json(model.observation_space),
        "action_space": space_to_json(model.action_space),
        "policy_kwargs": _encode(dict(model.policy_kwargs or {})),
    }


# ------------------------------------------------------------------ final models


def model_bytes(model: Any, policy: str) -> bytes:
    """The trained policy network, for inference (no optimizer, no buffer)."""
    meta = _meta(model, policy, MODEL_FORMAT)
    return _zip({"meta.json": json.dumps(meta).encode(), "policy.pt": _torch_bytes(model.policy.state_dict())})


class LoadedPolicy:
    """A trained SB3 policy network: ``predict`` as ``BaseAlgorithm.predict``; ``policy`` the net."""

    def __init__(self, policy: Any, meta: Mapping[str, Any]) -> None:
        self.policy = policy
        self.meta = dict(meta)
        self.observation_space = policy.observation_space
        self.action_space = policy.action_space

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = False) -> tuple[Any, Any]:  # fmt: skip
        prediction: tuple[Any, Any] = self.policy.predict(observation, state, episode_start, deterministic)
        return prediction


def load_model(artifact: bytes) -> LoadedPolicy:
    """Rebuild the policy network of :func:`model_bytes` (refuses anything else)."""
    members = _unzip(artifact, MODEL_FORMAT, "model artifact")
    meta = json.loads(members["meta.json"])
    policy_cls = resolve_class(str(meta["policy_class"]))
    policy = policy_cls(
        space_from_json(meta["observation_space"]), space_from_json(meta["action_space"]),
        lambda _: 0.0, **_decode(meta["policy_kwargs"]),
    )  # fmt: skip
    policy.load_state_dict(_torch_load(members["policy.pt"], "model artifact"))
    policy.set_training_mode(False)
    return LoadedPolicy(policy, meta)


# ------------------------------------------------------------------ checkpoints


def checkpoint_bytes(model: Any, policy: str, extra: Mapping[str, Any]) -> bytes:
    """Everything an exact resume needs; ``extra`` is the runner's JSON-able state."""
    import torch

    _, variables = model._get_torch_save_params()
    tensors = {
        "params": model.get_parameters(),
        "variables": {n: _attr(model, n).detach().clone() for n in variables},
        "torch_rng": torch.get_rng_state(),
    }
    np_state: Any = np.random.get_state()
    space_rng = getattr(model.action_space, "_np_random", None)
    state = {
        "scalars": {
            k: v for k, v in vars(model).items() if isinstance(v, bool | int | float) and k not in _SKIP_SCALARS
        },
        "ep_info_buffer": list(model.ep_info_buffer or []),
        "ep_success_buffer": [bool(x) for x in (model.ep_success_buffer or [])],
        "py_rng": _jsonable(random.getstate()),
        "np_rng": [np_state[0], np_state[1].tolist(), *(_jsonable(x) for x in np_state[2:])],
        "space_rng": space_rng.bit_generator.state if space_rng is not None else None,
        "extra": dict(extra),
    }
    members = {
        "meta.json": json.dumps(_meta(model, policy, CHECKPOINT_FORMAT)).encode(),
        "tensors.pt": _torch_bytes(tensors),
        "state.json": json.dumps(state, default=_numpy_scalar).encode(),
    }
    buffer = getattr(model, "replay_buffer", None)
    if buffer is not None:
        members["replay.npz"] = _replay_bytes(buffer)
    return _zip(members)


def restore_checkpoint(model: Any, blob: bytes) -> dict[str, Any]:
    """Load a checkpoint into a freshly built ``model``; returns the runner's ``extra``."""
    import torch

    members = _unzip(blob, CHECKPOINT_FORMAT, "checkpoint")
    meta = json.loads(members["meta.json"])
    if meta["algorithm"] != f"{type(model).__module__}:{type(model).__qualname__}":
        raise WorkerError(f"checkpoint of {meta['algorithm']} cannot resume a {type(model).__name__}")
    tensors = _torch_load(members["tensors.pt"], "checkpoint")
    state = json.loads(members["state.json"])
    model.set_parameters(tensors["params"], exact_match=True, device="cpu")
    for name, value in tensors["variables"].items():
        _attr(model, name).data.copy_(value)
    for key, value in state["scalars"].items():
        setattr(model, key, value)
    window = int(getattr(model, "_stats_window_size", 100))
    model.ep_info_buffer = deque(state["ep_info_buffer"], maxlen=window)
    model.ep_success_buffer = deque(state["ep_success_buffer"], maxlen=window)
    if "replay.npz" in members:
        _restore_replay(model.replay_buffer, members["replay.npz"])
    random.setstate(_tuples(state["py_rng"]))
    kind, keys, pos, has_gauss, cached = state["np_rng"]
    np.random.set_state((kind, np.asarray(keys, dtype=np.uint32), int(pos), int(has_gauss), float(cached)))
    torch.set_rng_state(tensors["torch_rng"])
    if state["space_rng"] is not None:
        model.action_space.np_random.bit_generator.state = state["space_rng"]
    return dict(state["extra"])


def _attr(obj: Any, dotted: str) -> Any:
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


def _jsonable(value: Any) -> Any:
    if isinstance(value, tuple | list):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _numpy_scalar(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON serializable")


def _tuples(value: Any) -> Any:
    return tuple(_tuples(v) for v in value) if isinstance(value, list) else value


_REPLAY_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def _replay_bytes(buffer: Any) -> bytes:
    n = buffer.buffer_size if buffer.full else buffer.pos
    arrays: dict[str, np.ndarray] = {"pos": np.asarray(buffer.pos), "full": np.asarray(buffer.full)}
    for name in _REPLAY_ARRAYS:
        value = getattr(buffer, name, None)
        if isinstance(value, dict):
            arrays.update({f"{name}/{k}": v[:n] for k, v in value.items()})
        elif isinstance(value, np.ndarray):
            arrays[name] = value[:n]
    buf = io.BytesIO()
    np.savez(buf, **arrays)  # type: ignore[arg-type]
    return buf.getvalue()


def _restore_replay(buffer: Any, data: bytes) -> None:
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        for key in z.files:
            if key in ("pos", "full"):
                continue
            name, _, sub = key.partition("/")
            target = getattr(buffer, name)
            target = target[sub] if sub else target
            value = z[key]
            target[: len(value)] = value
        buffer.pos, buffer.full = int(z["pos"]), bool(z["full"])


__all__ = [
    "CHECKPOINT_FORMAT", "MODEL_FORMAT", "LoadedPolicy", "UnsafeCheckpointError", "checkpoint_bytes",
    "load_model", "model_bytes", "resolve_class", "restore_checkpoint", "space_from_json", "space_to_json",
]  # fmt: skip
