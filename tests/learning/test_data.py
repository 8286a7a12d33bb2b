"""learning.data: door splits, the SSNP epoch's doors, batches."""

from __future__ import annotations

import numpy as np
import torch

from doors.data.dataset import labeled_mask
from learning.config import TrainConfig
from learning.data import Batch, epoch_doors, split_doors


def test_split_doors_holds_out_labeled_doors_whole():
    labeled = labeled_mask(200, 0.25, seed=2)
    splits = split_doors(labeled, val_fraction=0.1, seed=2)
    assert len(splits.val) == 5 and labeled[splits.val].all()
    assert np.intersect1d(splits.val, splits.all).size == 0
    assert np.array_equal(np.union1d(splits.labeled, splits.val), np.flatnonzero(labeled))
    assert np.array_equal(np.union1d(splits.all, splits.val), np.arange(200))
    again = split_doors(labeled, 0.1, seed=2)
    assert np.array_equal(again.val, splits.val)
    assert not np.array_equal(split_doors(labeled, 0.1, seed=3).val, splits.val)
    small = split_doors(labeled, 0.1, seed=2, max_doors=40)
    assert small.all.max() < 40 and np.isin(small.labeled, np.flatnonzero(labeled[:40])).all()
    assert len(split_doors(labeled_mask(10, 0.1, 0), 0.1, 0).val) == 0  # one labeled door: kept


def test_epoch_doors_repeat_labeled_doors():
    splits = split_doors(labeled_mask(50, 0.2, seed=0), 0.1, seed=0)
    doors = epoch_doors(splits, labeled_repeat=3)
    counts = np.bincount(doors, minlength=50)
    assert (counts[splits.labeled] == 3).all() and (counts[splits.val] == 0).all()
    unlabeled = np.setdiff1d(splits.all, splits.labeled)
    assert (counts[unlabeled] == 1).all()
    assert np.array_equal(epoch_doors(splits, 1), splits.all)


def test_default_labeled_repeat_follows_the_fraction():
    assert [TrainConfig(labeled=k).run_labeled_repeat for k in (0.1, 0.25, 0.5, 1.0)] == [
        5,
        2,
        1,
        1,
    ]
    assert TrainConfig(labeled=0.1, labeled_repeat=1).run_labeled_repeat == 1


def test_batch_shuffles_and_selects_whole_doors():
    batch = Batch(
        features=torch.arange(10.0).view(5, 2, 1).expand(5, 2, 4),
        rewards=torch.arange(10.0).view(5, 2),
        labeled=torch.ones(5, dtype=torch.bool),
    )
    parts = list(batch.shuffled(2, torch.Generator().manual_seed(0)))
    assert [len(p) for p in parts] == [2, 2, 1]
    rewards = torch.cat([p.rewards for p in parts])
    assert sorted(rewards[:, 0].tolist()) == [0.0, 2.0, 4.0, 6.0, 8.0]
    assert torch.equal(rewards[:, 1], rewards[:, 0] + 1)  # rows stay whole
    assert torch.equal(torch.cat([p.features[:, 0, 0] for p in parts]), rewards[:, 0])
