"""Content keys and seeds: what every hash of graspcamp is taken of.

- ``canonical_json(data)``: the one JSON serialisation hashed anywhere (sorted keys,
  no spaces, UTF-8 kept).
- ``canonical(spec)`` / ``spec_hash(spec)``: the whole spec as JSON-able data with
  defaults filled in, and its sha256 (64 hex), independent of YAML key order.
- ``digest(data)``: sha256 bytes of ``canonical_json(data)``; trial and job keys are
  ``KEY_HEX`` hex digits of such digests (see ``orchestrator.campaign.expand``).
- ``seeds(entropy, digest, n)``: ``n`` 63-bit seeds from
  ``SeedSequence(entropy, spawn_key=digest)``; seed *i* does not depend on ``n``.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

import numpy as np

from orchestrator.campaign.models import CampaignFields, Resources

KEY_HEX = 32


def canonical_json(data: Any) -> str:
    """The one JSON serialisation every hash in graspcamp is taken of."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def canonical(spec: CampaignFields) -> dict[str, Any]:
    """The spec as JSON-able data, defaults filled in, overrides as the user set them."""
    data = spec.model_dump(mode="json")
    data["objects"] = {k: v.overrides() for k, v in spec.objects.items()}
    # Fields added later are left out while unused, so older specs keep their hash.
    default_resources = Resources().model_dump(mode="json")
    for entry in data["policies"].values():
        if not entry.get("sweep"):
            entry.pop("sweep", None)
        train = entry.get("train")
        if train and train.get("resources") == default_resources:
            train.pop("resources")
    return data


def spec_hash(spec: CampaignFields) -> str:
    """sha256 hex of the canonical spec: equal for specs that differ only in key order."""
    return hashlib.sha256(canonical_json(canonical(spec)).encode()).hexdigest()


def digest(data: Any) -> bytes:
    """sha256 of ``canonical_json(data)``."""
    return hashlib.sha256(canonical_json(data).encode()).digest()


def _words(digest: bytes) -> tuple[int, ...]:
    return tuple(int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4))


def seeds(entropy: int, digest: bytes, n: int) -> list[int]:
    """``n`` seeds of one scene (or job), shifted to 63 bits so they fit SQLite integers."""
    state = np.random.SeedSequence(entropy=entropy, spawn_key=_words(digest)).generate_state(
        n, np.uint64
    )
    out: list[int] = (state >> np.uint64(1)).tolist()
    return out
