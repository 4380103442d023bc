"""The Tactile-Driven DCNN of seed 001 (Sec. 3.3, 4.4): objects recognised from pressure images.

Input: the hand's fingertip pressure matrix, one image per snapshot, fingers
stacked row-wise (the paper's 25 x 5 for five 5 x 5 pads), normalised to [0, 1]
by the sensor range (0-5 N per taxel in the paper). Architecture as Sec. 3.3:
four 3x3 convolutions with 32, 64, 128, 256 filters, each with batch
normalisation, ReLU and 2x2 max-pooling (``ceil_mode``, so a 5-wide image
survives four poolings), dropout 0.5, a 512-unit ReLU layer and a softmax over
the classes. Training follows Sec. 4.4: Adam (lr 1e-3), batches of 32, early
stopping after 10 epochs without a better validation loss; the loss is Sec.
3.3's mean squared error between the softmax and the one-hot class (``loss:
cross_entropy`` is the usual alternative). Classes are balanced the standard way
(scikit-learn's ``class_weight="balanced"``): each training snapshot's loss is
weighted ``n / (k n_c)`` for its class's count ``n_c`` among ``n`` snapshots of ``k``
classes, so a class with many snapshots (a long successful hold) does not buy the
network's accuracy; the logistic regression uses the same weights.

Snapshots are split by *grasp*, never by frame: every frame of one grasp goes to
the same split, so the test set holds grasps the network never saw. A
logistic regression on the same flattened images is trained alongside as the
second classifier a McNemar test compares against (``results.classification``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from workers.errors import WorkerError

SENSOR_RANGE_N = 5.0  # the paper's taxels read 0-5 N


@dataclass(slots=True)
class SnapshotSet:
    """Tactile images (n, rows, cols) with their class and the grasp they come from."""

    images: np.ndarray
    labels: np.ndarray
    grasps: np.ndarray
    classes: tuple[str, ...]

    def __len__(self) -> int:
        return int(self.labels.shape[0])


def tactile_image(f_prs: np.ndarray, n_fingers: int, cols: int) -> np.ndarray:
    """The pressure matrix of one snapshot: each finger's taxels as ``rows x cols``, stacked."""
    f = np.asarray(f_prs, dtype=np.float32)
    per = f.size // n_fingers
    if per % cols:
        raise WorkerError(f"{per} taxels per finger do not form rows of {cols}", hint="check taxel_cols")
    return f[: per * n_fingers].reshape(n_fingers * (per // cols), cols)


def split_by_grasp(grasps: np.ndarray, labels: np.ndarray, fractions: tuple[float, float] = (0.6, 0.2),
                   seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Index arrays (train, validation, test): each class's grasps shuffled and cut by ``fractions``."""
    rng = np.random.default_rng([seed, 33])
    parts: list[list[int]] = [[], [], []]
    for c in np.unique(labels):
        ids = np.unique(grasps[labels == c])
        rng.shuffle(ids)
        n_tr = max(1, round(fractions[0] * len(ids)))
        n_va = max(1, round(fractions[1] * len(ids))) if len(ids) > 2 else 0
        for k, chunk in enumerate((ids[:n_tr], ids[n_tr : n_tr + n_va], ids[n_tr + n_va :])):
            parts[k].extend(np.flatnonzero(np.isin(grasps, chunk) & (labels == c)).tolist())
    return tuple(np.array(sorted(p), dtype=np.int64) for p in parts)  # type: ignore[return-value]


def build_model(rows: int, cols: int, n_classes: int, dropout: float = 0.5) -> Any:
    import torch
    from torch import nn

    layers: list[nn.Module] = []
    channels, h, w = 1, rows, cols
    for filters in (32, 64, 128, 256):
        layers += [nn.Conv2d(channels, filters, 3, padding=1), nn.BatchNorm2d(filters), nn.ReLU(),
                   nn.MaxPool2d(2, ceil_mode=True)]
        channels, h, w = filters, -(-h // 2), -(-w // 2)
    layers += [nn.Dropout(dropout), nn.Flatten(), nn.Linear(channels * h * w, 512), nn.ReLU(),
               nn.Linear(512, n_classes)]
    torch.manual_seed(0)
    return nn.Sequential(*layers)


@dataclass(slots=True)
class DCNNResult:
    """What training produced: curve, held-out predictions, the weights."""

    classes: tuple[str, ...]
    curve: list[dict[str, float]] = field(default_factory=list)
    y_true: list[int] = field(default_factory=list)
    y_pred: list[int] = field(default_factory=list)
    y_pred_baseline: list[int] = field(default_factory=list)
    best_epoch: int = 0
    n_train: int = 0
    n_test: int = 0
    state_dict: bytes = b""

    def summary(self) -> dict[str, Any]:
        acc = float(np.mean(np.array(self.y_true) == np.array(self.y_pred))) if self.y_true else 0.0
        return {"classes": list(self.classes), "test_accuracy": round(acc, 4), "best_epoch": self.best_epoch,
                "n_train": self.n_train, "n_test": self.n_test, "curve": self.curve,
                "y_true": self.y_true, "y_pred": self.y_pred, "y_pred_baseline": self.y_pred_baseline}


def train_dcnn(
    data: SnapshotSet,
    *,
    seed: int = 0,
    max_epochs: int = 300,
    patience: int = 10,
    lr: float = 1e-3,
    batch_size: int = 32,
    loss: str = "mse",
    sensor_range_n: float = SENSOR_RANGE_N,
    threads: int = 1,
    on_epoch: Any = None,
) -> DCNNResult:
    """Train the DCNN with early stopping; evaluate it and the baseline on the held-out grasps.

    Args:
        on_epoch: ``on_epoch(epoch, metrics)`` after each epoch (a session's ``log``).
    """
    import torch
    from sklearn.linear_model import LogisticRegression

    if loss not in ("mse", "cross_entropy"):
        raise WorkerError(f"dcnn loss {loss!r}", hint="mse (the paper's) or cross_entropy")
    if len(np.unique(data.labels)) < 2:
        raise WorkerError("the DCNN needs snapshots of at least two objects")
    torch.set_num_threads(max(1, threads))
    tr, va, te = split_by_grasp(data.grasps, data.labels, seed=seed)
    if len(va) == 0 or len(te) == 0:
        raise WorkerError(f"too few grasps to hold out ({len(np.unique(data.grasps))})",
                          hint="collect more grasps per object (at least 3)")
    x = np.clip(data.images / sensor_range_n, 0.0, 1.0).astype(np.float32)[:, None]
    y = data.labels.astype(np.int64)
    n_classes = len(data.classes)
    model = build_model(x.shape[2], x.shape[3], n_classes)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    gen = torch.Generator().manual_seed(seed)
    xt, yt = torch.from_numpy(x), torch.from_numpy(y)

    weights = torch.from_numpy(balanced_class_weights(y[tr], n_classes).astype(np.float32))

    def batch_loss(logits: Any, target: Any) -> Any:
        w = weights[target]
        if loss == "mse":
            onehot = torch.nn.functional.one_hot(target, n_classes).float()
            per = ((torch.softmax(logits, dim=1) - onehot) ** 2).mean(dim=1)
        else:
            per = torch.nn.functional.cross_entropy(logits, target, reduction="none")
        return (w * per).sum() / w.sum()

    def evaluate(idx: np.ndarray) -> tuple[float, float, np.ndarray]:
        model.eval()
        with torch.no_grad():
            logits = model(xt[idx])
            pred = logits.argmax(dim=1)
            return float(batch_loss(logits, yt[idx])), float((pred == yt[idx]).float().mean()), pred.numpy()

    result = DCNNResult(tuple(data.classes), n_train=len(tr), n_test=len(te))
    best, best_state, waited = float("inf"), None, 0
    tr_t = torch.from_numpy(tr)
    for epoch in range(1, max_epochs + 1):
        model.train()
        order = tr_t[torch.randperm(len(tr), generator=gen)]
        for k in range(0, len(order), batch_size):
            b = order[k : k + batch_size]
            if len(b) < 2:  # batch norm needs two samples
                continue
            opt.zero_grad()
            batch_loss(model(xt[b]), yt[b]).backward()
            opt.step()
        tr_loss, tr_acc, _ = evaluate(tr)
        va_loss, va_acc, _ = evaluate(va)
        point = {"train_loss": tr_loss, "train_accuracy": tr_acc, "val_loss": va_loss, "val_accuracy": va_acc}
        result.curve.append({"epoch": epoch, **{k: round(v, 5) for k, v in point.items()}})
        if on_epoch is not None:
            on_epoch(epoch, point)
        if va_loss < best - 1e-6:
            best, waited, result.best_epoch = va_loss, 0, epoch
            best_state = {k: v.clone() for k, v in model.state_dict().items()}
        else:
            waited += 1
            if waited >= patience:
                break
    if best_state is not None:
        model.load_state_dict(best_state)
    _, _, pred = evaluate(te)
    result.y_true, result.y_pred = y[te].tolist(), pred.tolist()
    flat = x.reshape(len(x), -1)
    baseline = LogisticRegression(max_iter=2000, class_weight="balanced").fit(flat[tr], y[tr])
    result.y_pred_baseline = baseline.predict(flat[te]).astype(int).tolist()
    import io

    buf = io.BytesIO()
    torch.save(model.state_dict(), buf)
    result.state_dict = buf.getvalue()
    return result


def balanced_class_weights(labels: np.ndarray, n_classes: int) -> np.ndarray:
    """Per-class loss weights ``n / (k n_c)`` (scikit-learn's ``class_weight="balanced"``).

    ``n`` snapshots, ``k`` classes present, ``n_c`` of class c; an absent class weighs 0.
    Every class then carries the same total weight in the loss, whatever its snapshot count.
    """
    counts = np.bincount(np.asarray(labels, dtype=np.int64), minlength=n_classes).astype(np.float64)
    k = max(1, int(np.count_nonzero(counts)))
    return np.asarray(np.where(counts > 0, counts.sum() / (k * np.maximum(counts, 1.0)), 0.0))


def snapshots_from_episodes(episodes: Sequence[Mapping[str, Any]], classes: Sequence[str], n_fingers: int,
                            cols: int) -> SnapshotSet:
    """A :class:`SnapshotSet` from recorded grasps: ``{"object", "frames": [f_prs...]}`` each."""
    images, labels, grasps = [], [], []
    for g, ep in enumerate(episodes):
        label = list(classes).index(ep["object"])
        for f in ep["frames"]:
            images.append(tactile_image(np.asarray(f), n_fingers, cols))
            labels.append(label)
            grasps.append(g)
    if not images:
        raise WorkerError("no tactile snapshot was recorded", hint="the DCNN learns from successful grasps")
    return SnapshotSet(np.stack(images), np.array(labels), np.array(grasps), tuple(classes))


__all__ = ["DCNNResult", "SnapshotSet", "balanced_class_weights", "build_model", "snapshots_from_episodes", "split_by_grasp",
           "tactile_image", "train_dcnn"]
