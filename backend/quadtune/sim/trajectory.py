"""A compact, serialisable record of one flight: what plots and 3-D playback need.

Stored as a compressed ``.npz`` blob of float32 arrays (about 100 kB for a 30-s flight), the one
format shared by the store, the API and the viser viewer.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # a stored flight is read without the kernel (the service, the viewer)
    from quadtune.sim.core import SimResult

FIELDS = ("t", "position", "reference", "attitude", "wind_force", "control")


@dataclass
class Trajectory:
    t: np.ndarray  # (N+1,) seconds
    position: np.ndarray  # (N+1, 3) x, y, z in m
    reference: np.ndarray  # (N+1, 3)
    attitude: np.ndarray  # (N+1, 3) roll, pitch, yaw in rad
    wind_force: np.ndarray  # (N, 3) N, held over each step
    control: np.ndarray  # (N, 4) U_z, U_phi, U_theta, U_psi
    diverged: bool = False

    @classmethod
    def from_result(cls, result: SimResult) -> Trajectory:
        return cls(
            t=result.t, position=result.position, reference=result.reference, attitude=result.attitude,
            wind_force=result.wind_force, control=result.control, diverged=result.diverged,
        )

    def to_bytes(self) -> bytes:
        buf = io.BytesIO()
        arrays: dict[str, Any] = {k: np.asarray(getattr(self, k), dtype=np.float32) for k in FIELDS}
        np.savez_compressed(buf, diverged=np.array(self.diverged), **arrays)
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes) -> Trajectory:
        with np.load(io.BytesIO(data)) as z:
            return cls(**{k: z[k].astype(np.float64) for k in FIELDS}, diverged=bool(z["diverged"]))

    def to_json(self) -> dict:
        """Plain lists for the REST API and the dashboard's plots."""
        out = {k: np.round(np.asarray(getattr(self, k), dtype=float), 6).tolist() for k in FIELDS}
        out["diverged"] = self.diverged
        return out

    def at(self, time_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position, attitude, wind force) at ``time_s``, linearly interpolated (playback)."""
        t = np.clip(time_s, self.t[0], self.t[-1])
        pos = np.array([np.interp(t, self.t, self.position[:, i]) for i in range(3)])
        att = np.array([np.interp(t, self.t, self.attitude[:, i]) for i in range(3)])
        k = int(min(max(np.searchsorted(self.t, t, side="right") - 1, 0), len(self.wind_force) - 1))
        force = self.wind_force[k] if len(self.wind_force) else np.zeros(3)
        return pos, att, np.asarray(force, dtype=float)
