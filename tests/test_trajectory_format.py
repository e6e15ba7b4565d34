"""Stored flights (issue 21, "Storage"): the compact format round-trips exactly in float32, older
npz blobs still read, and it is smaller than the npz of the same arrays."""

from __future__ import annotations

import io

import numpy as np

from quadtune.sim.trajectory import FIELDS, FORMAT, Trajectory


def _flight(n: int = 3001, seed: int = 0) -> Trajectory:
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.01
    smooth = np.stack([np.cos(0.5 * t), np.sin(0.5 * t), 1 - np.exp(-t)], axis=1)
    return Trajectory(t=t, position=smooth + 1e-3 * rng.standard_normal((n, 3)), reference=smooth,
                      attitude=0.1 * smooth, wind_force=rng.standard_normal((n - 1, 3)),
                      control=np.c_[9.81 + 0.01 * rng.standard_normal(n - 1), 0.1 * smooth[:-1]], diverged=True)


def _npz(tr: Trajectory) -> bytes:
    buf = io.BytesIO()
    np.savez_compressed(buf, diverged=np.array(tr.diverged),
                        **{k: np.asarray(getattr(tr, k), dtype=np.float32) for k in FIELDS})
    return buf.getvalue()


def test_round_trip_is_exact_in_float32_and_old_blobs_read():
    tr = _flight()
    blob = tr.to_bytes()
    assert blob.startswith(FORMAT)
    back, old = Trajectory.from_bytes(blob), Trajectory.from_bytes(_npz(tr))
    for k in FIELDS:
        want = np.asarray(getattr(tr, k), dtype=np.float32).astype(np.float64)
        assert np.array_equal(getattr(back, k), want) and np.array_equal(getattr(old, k), want), k
    assert back.diverged is True and old.diverged is True
    empty = Trajectory(t=np.zeros(1), position=np.zeros((1, 3)), reference=np.zeros((1, 3)),
                       attitude=np.zeros((1, 3)), wind_force=np.zeros((0, 3)), control=np.zeros((0, 4)))
    assert Trajectory.from_bytes(empty.to_bytes()).wind_force.shape == (0, 3)


def test_smaller_than_the_npz_it_replaces():
    tr = _flight()
    assert len(tr.to_bytes()) < 0.85 * len(_npz(tr))
