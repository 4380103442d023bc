"""The content-addressed store of training artifacts, and the order of a training graph.

An artifact is the bytes a training job produced (a demonstration set, a fitted
policy), stored under the job's key. Keys hash the job's content only, so two
campaigns that need the same fit share one artifact, and an artifact that exists
is never recomputed.

Layout under ``root``::

    <key>.bin    the artifact's bytes
    <key>.json   its sidecar: kind, object, policy_type, size, sha256, created, campaigns

Both are written to a temporary name, fsynced and renamed; the sidecar is written
last and is the commit mark: ``has(key)`` is true only once both are complete, so a
crash mid-``put`` leaves no artifact that looks finished.

Checkpoints of long training jobs live beside them, keyed by the job::

    checkpoints/<key>/<step>.ckpt    a resumable state (opaque bytes of the trainer)
    checkpoints/<key>/<step>.json    its sidecar (step, size, sha256), the commit mark

    checkpoints/<key>/best-<step>-<sha>.model   the model of the job's best evaluation so far
    checkpoints/<key>/best-<step>-<sha>.json    its sidecar (step, score, size, sha256)

written the same way; the newest complete, intact checkpoint is what a re-run resumes
from. Pruning keeps the newest two checkpoints and never touches the best model,
which a new best replaces (written under a new name first, the old one removed
after): a kill at any point leaves one intact best.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import re
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from orchestrator.errors import GraspcampError
from orchestrator.store.durable_files import fsync_dir, write_atomic
from workers.contract import TrainingJob
from workers.provenance import software

_KEY_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,199}$")


class ArtifactError(GraspcampError):
    """A missing, corrupt or unwritable artifact, or a training graph that cannot run."""


@dataclass(frozen=True, slots=True)
class ArtifactInfo:
    """The sidecar of one artifact."""

    key: str
    kind: str
    object: str | None
    policy_type: str | None
    size: int
    sha256: str
    created: float
    campaigns: tuple[str, ...] = field(default_factory=tuple)
    provenance: dict[str, Any] = field(default_factory=dict)
    """``workers.provenance.software()`` of the process that stored it (older sidecars: empty)."""

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["campaigns"] = list(self.campaigns)
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ArtifactInfo:
        d = dict(data)
        d["campaigns"] = tuple(d.get("campaigns", ()))
        d["provenance"] = dict(d.get("provenance") or {})
        return cls(**d)


class ArtifactStore:
    """Training artifacts under ``root`` (created on first write).

    Args:
        root: the directory, usually a store's ``layout.artifacts``.
    """

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.root = Path(root)

    # -- paths -------------------------------------------------------------
    def _check_key(self, key: str) -> str:
        if not isinstance(key, str) or not _KEY_RE.fullmatch(key):
            raise ArtifactError(
                f"invalid artifact key {key!r}",
                hint="keys are 1-200 characters of letters, digits, '_', '.', '-'",
            )
        return key

    def _data_path(self, key: str) -> Path:
        return self.root / f"{self._check_key(key)}.bin"

    def _meta_path(self, key: str) -> Path:
        return self.root / f"{self._check_key(key)}.json"

    @contextlib.contextmanager
    def _locked(self) -> Iterator[None]:
        # Sidecar read-modify-write (adding a campaign) must not lose a concurrent writer's tag.
        self.root.mkdir(parents=True, exist_ok=True)
        with open(self.root / ".lock", "a+b") as fh:
            fcntl.flock(fh, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(fh, fcntl.LOCK_UN)

    # -- reading -----------------------------------------------------------
    def has(self, key: str) -> bool:
        """True when the artifact and its sidecar are both complete."""
        return self._meta_path(key).is_file() and self._data_path(key).is_file()

    def info(self, key: str) -> ArtifactInfo:
        """The sidecar of ``key``; raises ArtifactError when it is missing or unreadable."""
        path = self._meta_path(key)
        try:
            return ArtifactInfo.from_dict(json.loads(path.read_text()))
        except FileNotFoundError:
            raise ArtifactError(
                f"no artifact {key!r} in {self.root}",
                hint="run `graspcamp train SPEC` to produce it",
            ) from None
        except (ValueError, TypeError) as e:
            raise ArtifactError(
                f"{path}: unreadable artifact sidecar: {e}",
                hint=f"delete {path} and its .bin to have it recomputed",
            ) from e

    def get(self, key: str) -> bytes:
        """The bytes of ``key``, checked against the sidecar's size and sha256."""
        info = self.info(key)
        path = self._data_path(key)
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            raise ArtifactError(
                f"artifact {key!r}: sidecar present but {path.name} missing",
                hint=f"delete {self._meta_path(key)} to have it recomputed",
            ) from None
        if len(data) != info.size or hashlib.sha256(data).hexdigest() != info.sha256:
            raise ArtifactError(
                f"artifact {key!r} is corrupt ({path}: {len(data)} bytes, sidecar says {info.size})",
                hint=f"delete {path} and {self._meta_path(key)} to have it recomputed",
            )
        return data

    def entries(self, campaign: str | None = None) -> list[ArtifactInfo]:
        """Every complete artifact, oldest first; only ``campaign``'s when given."""
        if not self.root.is_dir():
            return []
        out = []
        for meta in self.root.glob("*.json"):
            key = meta.name[: -len(".json")]
            if not _KEY_RE.fullmatch(key) or not self._data_path(key).is_file():
                continue
            try:
                info = self.info(key)
            except ArtifactError:
                continue
            if campaign is None or campaign in info.campaigns:
                out.append(info)
        return sorted(out, key=lambda i: (i.created, i.key))

    # -- writing -----------------------------------------------------------
    def put(
        self,
        key: str,
        data: bytes,
        *,
        kind: str,
        object: str | None = None,
        policy_type: str | None = None,
        campaign: str | None = None,
    ) -> ArtifactInfo:
        """Store ``data`` under ``key`` atomically (or only tag ``campaign`` if it exists)."""
        if self.has(key):
            return self.tag(key, campaign) if campaign else self.info(key)
        self.root.mkdir(parents=True, exist_ok=True)
        info = ArtifactInfo(
            key=key, kind=kind, object=object, policy_type=policy_type, size=len(data),
            sha256=hashlib.sha256(data).hexdigest(), created=time.time(),
            campaigns=(campaign,) if campaign else (), provenance=software(),
        )
        with self._locked():
            if self.has(key):  # another process finished it while we computed ours
                return self._tag_unlocked(key, campaign)
            write_atomic(self._data_path(key), data)
            write_atomic(self._meta_path(key), _sidecar_bytes(info))
            fsync_dir(self.root)
        return info

    def tag(self, key: str, campaign: str | None) -> ArtifactInfo:
        """Record that ``campaign`` uses artifact ``key``."""
        with self._locked():
            return self._tag_unlocked(key, campaign)

    def _tag_unlocked(self, key: str, campaign: str | None) -> ArtifactInfo:
        info = self.info(key)
        if not campaign or campaign in info.campaigns:
            return info
        info = ArtifactInfo(**{**asdict(info), "campaigns": (*info.campaigns, campaign)})
        write_atomic(self._meta_path(key), _sidecar_bytes(info))
        return info


    # -- checkpoints of training jobs ---------------------------------------
    def _checkpoint_dir(self, key: str) -> Path:
        return self.root / "checkpoints" / self._check_key(key)

    def put_checkpoint(self, key: str, step: int, blob: bytes, *, keep: int = 2) -> None:
        """Store a resumable state of job ``key`` at ``step`` durably; keep the newest ``keep``."""
        directory = self._checkpoint_dir(key)
        directory.mkdir(parents=True, exist_ok=True)
        name = f"{int(step):012d}"
        meta = {"step": int(step), "size": len(blob), "sha256": hashlib.sha256(blob).hexdigest(),
                "created": time.time()}  # fmt: skip
        write_atomic(directory / f"{name}.ckpt", blob)
        write_atomic(directory / f"{name}.json", (json.dumps(meta, sort_keys=True) + "\n").encode())
        fsync_dir(directory)
        for old in self.checkpoint_steps(key)[:-keep] if keep > 0 else ():
            for suffix in (".json", ".ckpt"):  # sidecar first: a half-deleted one is not complete
                with contextlib.suppress(FileNotFoundError):
                    (directory / f"{old:012d}{suffix}").unlink()

    def checkpoint_steps(self, key: str) -> list[int]:
        """Steps of the job's complete checkpoints, oldest first."""
        directory = self._checkpoint_dir(key)
        if not directory.is_dir():
            return []
        steps = []
        for meta in directory.glob("*.json"):
            if meta.stem.isdigit() and (directory / f"{meta.stem}.ckpt").is_file():
                steps.append(int(meta.stem))
        return sorted(steps)

    def put_best(self, key: str, step: int, score: float, blob: bytes) -> None:
        """Store the model of job ``key``'s best evaluation (at ``step``) durably; drop the earlier best."""
        directory = self._checkpoint_dir(key)
        directory.mkdir(parents=True, exist_ok=True)
        digest = hashlib.sha256(blob).hexdigest()
        name = f"best-{int(step):012d}-{digest[:16]}"
        meta = {"step": int(step), "score": float(score), "size": len(blob), "sha256": digest,
                "created": time.time()}  # fmt: skip
        write_atomic(directory / f"{name}.model", blob)
        write_atomic(directory / f"{name}.json", (json.dumps(meta, sort_keys=True) + "\n").encode())
        fsync_dir(directory)
        for old in directory.glob("best-*.json"):
            if old.stem != name:
                for path in (old, old.with_suffix(".model")):  # sidecar first
                    with contextlib.suppress(FileNotFoundError):
                        path.unlink()

    def best_model(self, key: str) -> tuple[int, float, bytes] | None:
        """(step, score, bytes) of job ``key``'s best evaluated model; None before any evaluation.

        Of two (a kill between writing a new best and removing the old), the newer is taken;
        one whose bytes do not match its sidecar is skipped.
        """
        found: list[tuple[float, int, float, bytes]] = []
        for meta_path in self._checkpoint_dir(key).glob("best-*.json"):
            try:
                meta = json.loads(meta_path.read_text())
                blob = meta_path.with_suffix(".model").read_bytes()
            except (OSError, ValueError):
                continue
            if len(blob) == meta.get("size") and hashlib.sha256(blob).hexdigest() == meta.get("sha256"):
                found.append((float(meta["created"]), int(meta["step"]), float(meta["score"]), blob))
        if not found:
            return None
        _, step, score, blob = max(found, key=lambda f: (f[0], f[1]))
        return step, score, blob

    def latest_checkpoint(self, key: str) -> tuple[int, bytes] | None:
        """(step, bytes) of the newest intact checkpoint of job ``key``; None without one.

        A checkpoint whose bytes do not match its sidecar (a disk that lied) is skipped
        for the one before it.
        """
        directory = self._checkpoint_dir(key)
        for step in reversed(self.checkpoint_steps(key)):
            try:
                meta = json.loads((directory / f"{step:012d}.json").read_text())
                blob = (directory / f"{step:012d}.ckpt").read_bytes()
            except (OSError, ValueError):
                continue
            if len(blob) == meta.get("size") and hashlib.sha256(blob).hexdigest() == meta.get("sha256"):
                return step, blob
        return None


def _sidecar_bytes(info: ArtifactInfo) -> bytes:
    return (json.dumps(info.to_dict(), indent=2, sort_keys=True) + "\n").encode()


def order_jobs(jobs: Sequence[TrainingJob], store: ArtifactStore | None = None) -> list[TrainingJob]:
    """``jobs`` in dependency order (stable: ties keep their given order).

    A dependency must be one of ``jobs`` or already in ``store``.
    """
    by_key: dict[str, TrainingJob] = {}
    for job in jobs:
        if job.key in by_key and by_key[job.key] != job:
            raise ArtifactError(f"two different training jobs share the key {job.key!r}")
        by_key[job.key] = job
    for job in by_key.values():
        for dep in job.depends_on:
            if dep not in by_key and not (store is not None and store.has(dep)):
                raise ArtifactError(
                    f"training job {job.key!r} ({job.kind}) depends on {dep!r}, "
                    "which is neither in the job list nor in the artifact store",
                    hint="pass every job of the campaign's training graph",
                )
    ordered: list[TrainingJob] = []
    state: dict[str, int] = {}  # 1 visiting, 2 done

    def visit(job: TrainingJob, chain: tuple[str, ...]) -> None:
        mark = state.get(job.key)
        if mark == 2:
            return
        if mark == 1:
            raise ArtifactError("training jobs form a cycle: " + " -> ".join((*chain, job.key)))
        state[job.key] = 1
        for dep in job.depends_on:
            if dep in by_key:
                visit(by_key[dep], (*chain, job.key))
        state[job.key] = 2
        ordered.append(job)

    for job in by_key.values():
        visit(job, ())
    return ordered
