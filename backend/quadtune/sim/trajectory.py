"""A compact, serialisable record of one flight: what plots and 3-D playback need.

Stored as float32 (the metrics are computed from the full float64 flight before it is stored, in
the worker), each array's bit patterns delta-coded along time and byte-shuffled, then zlib'd
(``FORMAT``): smooth signals have small deltas whose high bytes are runs of zeros that zlib
collapses, where zlib on raw floats barely compresses. The round trip is exact in float32.
``from_bytes`` still reads the older ``.npz`` blobs (about 92 kB a 30-s flight). One format shared
by the store, the API and the viser viewer.
"""

from __future__ import annotations

import io
import json
import zlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # a stored flight is read without the kernel (the service, the viewer)
    from quadtune.sim.core import SimResult

FIELDS = ("t", "position", "reference", "attitude", "wind_force", "control")
FORMAT = b"QTTRAJ1\n"  # then a JSON line of shapes, then zlib(delta-coded, byte-shuffled float32 arrays)
ZLIB_LEVEL = 9


def _pack(a: np.ndarray) -> bytes:
    """float32 bits, delta-coded along axis 0 (mod 2^32), bytes grouped by significance."""
    bits = np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)
    delta = bits.copy()
    delta[1:] -= bits[:-1]
    return np.ascontiguousarray(delta.reshape(-1).view(np.uint8).reshape(-1, 4).T).tobytes()


def _unpack(raw: bytes, shape: tuple[int, ...]) -> np.ndarray:
    n = int(np.prod(shape))
    delta = np.frombuffer(raw, dtype=np.uint8).reshape(4, n).T.copy().view(np.uint32).reshape(shape)
    return np.cumsum(delta, axis=0, dtype=np.uint32).view(np.float32)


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
        arrays: dict[str, Any] = {k: np.asarray(getattr(self, k), dtype=np.float32) for k in FIELDS}
        head = json.dumps({"diverged": bool(self.diverged), "shapes": {k: list(v.shape) for k, v in arrays.items()}})
        body = b"".join(_pack(arrays[k]) for k in FIELDS)
        return FORMAT + head.encode() + b"\n" + zlib.compress(body, ZLIB_LEVEL)

    @classmethod
    def from_bytes(cls, data: bytes) -> Trajectory:
        if not data.startswith(FORMAT):  # a blob stored before this format: compressed npz
            with np.load(io.BytesIO(data)) as z:
                return cls(**{k: z[k].astype(np.float64) for k in FIELDS}, diverged=bool(z["diverged"]))
        head_end = data.index(b"\n", len(FORMAT))
        head = json.loads(data[len(FORMAT):head_end])
        body = zlib.decompress(data[head_end + 1:])
        arrays, at = {}, 0
        for k in FIELDS:
            shape = tuple(head["shapes"][k])
            size = 4 * int(np.prod(shape))
            arrays[k] = _unpack(body[at:at + size], shape).astype(np.float64)
            at += size
        return cls(**arrays, diverged=bool(head["diverged"]))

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
