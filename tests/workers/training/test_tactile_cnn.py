"""The tactile DCNN: the paper's layers on 25x5 images, grasp-level splits, real training."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from workers.errors import WorkerError
from workers.training.tactile_cnn import (
    SnapshotSet,
    balanced_class_weights,
    build_model,
    split_by_grasp,
    tactile_image,
    train_dcnn,
)


@pytest.mark.parametrize("shape", [(25, 5), (27, 1)])
def test_four_poolings_fit_the_papers_image_and_a_one_column_one(shape: tuple[int, int]) -> None:
    model = build_model(*shape, n_classes=4)
    convs = [m for m in model if isinstance(m, torch.nn.Conv2d)]
    assert [c.out_channels for c in convs] == [32, 64, 128, 256]
    assert all(c.kernel_size == (3, 3) for c in convs)
    model.eval()
    assert model(torch.zeros(2, 1, *shape)).shape == (2, 4)


def test_tactile_image_stacks_the_fingers() -> None:
    f = np.arange(125, dtype=float)
    img = tactile_image(f, 5, 5)
    assert img.shape == (25, 5) and img[5, 0] == 25.0  # finger 2's first taxel starts row 5
    with pytest.raises(WorkerError, match="do not form rows"):
        tactile_image(np.zeros(27), 3, 5)


def _synthetic(n_grasps: int = 5, frames: int = 16) -> SnapshotSet:
    rng = np.random.default_rng(0)
    centres = [(5, 2), (12, 2), (20, 2)]
    images, labels, grasps = [], [], []
    for c, (r0, c0) in enumerate(centres):
        for g in range(n_grasps):
            for _ in range(frames):
                img = rng.uniform(0, 0.3, (25, 5))
                img[r0 - 2 : r0 + 3, c0 - 1 : c0 + 2] += 3.0 * rng.uniform(0.7, 1.0)
                images.append(img)
                labels.append(c)
                grasps.append(c * 100 + g)
    return SnapshotSet(np.stack(images), np.array(labels), np.array(grasps), ("a", "b", "c"))


def test_splits_never_share_a_grasp_and_cover_every_class() -> None:
    data = _synthetic()
    tr, va, te = split_by_grasp(data.grasps, data.labels)
    sets = [set(data.grasps[i]) for i in (tr, va, te)]
    assert not (sets[0] & sets[1] or sets[0] & sets[2] or sets[1] & sets[2])
    for idx in (tr, va, te):
        assert set(data.labels[idx]) == {0, 1, 2}


def test_training_learns_held_out_grasps_far_above_chance() -> None:
    points: list[int] = []
    res = train_dcnn(_synthetic(), max_epochs=5, patience=3, batch_size=16, on_epoch=lambda e, m: points.append(e))
    assert points == list(range(1, len(res.curve) + 1))
    acc = np.mean(np.array(res.y_true) == np.array(res.y_pred))
    assert acc > 0.8  # chance is 1/3
    assert len(res.y_pred_baseline) == len(res.y_true) == res.n_test
    assert res.state_dict


def test_one_class_is_refused() -> None:
    d = _synthetic()
    one = SnapshotSet(d.images[d.labels == 0], d.labels[d.labels == 0], d.grasps[d.labels == 0], ("a",))
    with pytest.raises(WorkerError, match="at least two objects"):
        train_dcnn(one)


def test_balanced_weights_give_every_class_the_same_total_weight() -> None:
    # 12 paper-cup frames, 3 doll frames, no ball: each present class weighs 7.5 in all.
    labels = np.array([3] * 12 + [0] * 3)
    w = balanced_class_weights(labels, 4)
    assert w[1] == w[2] == 0.0
    assert w[3] * 12 == pytest.approx(w[0] * 3) == pytest.approx(len(labels) / 2)
