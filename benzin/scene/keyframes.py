"""Keyframe samplers evaluated for many tracks and many times at once (glTF 2.0 spec, Appendix C).

A :class:`TrackSet` compiles a list of tracks (a sampler component, or a whole quaternion, and where
its value goes) into flat numpy arrays. ``evaluate(times)`` then costs one ``np.searchsorted`` per
*distinct key-time array* (exporters share one input accessor across a rig's channels) and a fixed
number of vectorised gathers per interpolation mode, whatever the number of tracks, keys or times:
no Python loop per key, track or instance.

Per track with keys t_0 < ... < t_{K-1} at time t: segment k with t_k <= t < t_{k+1}, clamped to the
first/last segment, and s = (t - t_k) / (t_{k+1} - t_k) clamped to [0, 1], so times before the first
key give the first value and times after the last key the last value. One key: that value always.
- STEP: v_k (v_{k+1} once s reaches 1, i.e. at and after the last key);
- LINEAR: (1 - s) v_k + s v_{k+1}; rotations use slerp along the shortest arc (q_{k+1} negated when
  q_k . q_{k+1} < 0), normalised, falling back to normalised lerp when the angle is below 1e-6 rad;
- CUBICSPLINE (Hermite, with t_d = t_{k+1} - t_k, a = in-tangent, b = out-tangent):
  (2s^3 - 3s^2 + 1) v_k + t_d (s^3 - 2s^2 + s) b_k + (-2s^3 + 3s^2) v_{k+1} + t_d (s^3 - s^2) a_{k+1};
  rotations are evaluated per component and normalised (no sign flip: the spline is in the file's space).
A quaternion that evaluates to zero becomes the identity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

IDENTITY_QUAT = np.array([0.0, 0.0, 0.0, 1.0])


@dataclass
class _Block:
    """Tracks of one interpolation mode: row r reads keys ``offset[r] + k`` of timeline ``timeline[r]``."""

    mode: str
    timeline: np.ndarray  # (R,) int
    offset: np.ndarray  # (R, 1) int
    dest: np.ndarray  # (R,) int: where the caller stores row r
    values: np.ndarray  # (total,) scalars or (total, 4) quaternions
    in_tan: np.ndarray | None = None  # CUBICSPLINE only, same shape as values
    out_tan: np.ndarray | None = None
    # LINEAR rotations, per key pair (k, k+1) stored at row k, so one gather serves a segment:
    # ``pairs`` = (q_k, sign * q_{k+1}) with the sign that puts q_{k+1} in q_k's hemisphere (shortest
    # arc), ``arcs`` = (angle, 1/sin(angle), or 0 below 1e-6 rad where lerp weights are used)
    pairs: np.ndarray | None = None  # (total, 8)
    arcs: np.ndarray | None = None  # (total, 2)
    any_small: bool = False


def _normalize_quats(q: np.ndarray) -> np.ndarray:
    n2 = np.einsum("...i,...i->...", q, q)[..., None]
    return np.where(n2 > 0, q * (1.0 / np.sqrt(np.where(n2 > 0, n2, 1.0))), IDENTITY_QUAT)


def slerp_segments(q: np.ndarray, next_q: np.ndarray):
    """(arc, 1/sin(arc) or 0 when the arc is below 1e-6 rad, sign) of the shortest arc q -> next_q."""
    d = np.einsum("...i,...i->...", q, next_q)
    sign = np.where(d < 0, -1.0, 1.0)
    arc = np.arccos(np.minimum(np.abs(d), 1.0))
    sin = np.sin(arc)
    return arc, np.where(sin < 1e-6, 0.0, 1.0 / np.where(sin < 1e-6, 1.0, sin)), sign


def slerp(q0: np.ndarray, q1: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Shortest-arc spherical interpolation of (..., 4) unit quaternions by s (...), normalised."""
    return _slerp_with(q0, q1, s, *slerp_segments(q0, q1))


def _slerp_with(q0, q1, s, arc, inv_sin, sign):
    small = inv_sin == 0
    w0 = np.where(small, 1.0 - s, np.sin((1.0 - s) * arc) * inv_sin)
    w1 = np.where(small, s, np.sin(s * arc) * inv_sin) * sign
    return _normalize_quats(w0[..., None] * q0 + w1[..., None] * q1)


def _slerp_pairs(pairs, arcs, s, any_small: bool):
    """slerp from gathered (..., 8) key pairs and (..., 2) arcs (see ``_Block``): the segment's
    constants are precomputed, so this is a few elementwise operations."""
    arc, inv_sin = arcs[..., 0], arcs[..., 1]
    w0 = np.sin((1.0 - s) * arc) * inv_sin
    w1 = np.sin(s * arc) * inv_sin
    if any_small:
        small = inv_sin == 0
        w0, w1 = np.where(small, 1.0 - s, w0), np.where(small, s, w1)
    q = w0[..., None] * pairs[..., :4] + w1[..., None] * pairs[..., 4:]
    # unit keys on one hemisphere: the result has norm >= cos(pi/4), never 0
    return q * (1.0 / np.sqrt(np.einsum("...i,...i->...", q, q)))[..., None]


def hermite(v0, b0, v1, a1, s, td):
    """The cubic-spline segment of Appendix C (arrays broadcast; ``td`` = t_{k+1} - t_k)."""
    s2 = s * s
    s3 = s2 * s
    return ((2 * s3 - 3 * s2 + 1) * v0 + (td * (s3 - 2 * s2 + s)) * b0 + (-2 * s3 + 3 * s2) * v1
            + (td * (s3 - s2)) * a1)


class TrackSet:
    """Compiled tracks. ``scalar_tracks``: (sampler, component, dest); ``quat_tracks``: (sampler, dest).

    ``evaluate(times)`` -> (scalar values (I, Rs), scalar dests (Rs,), quaternions (I, Rq, 4),
    quaternion dests (Rq,)) for I times; dests are whatever integers the caller gave.
    """

    def __init__(self, scalar_tracks=(), quat_tracks=()):
        self.timelines: list[np.ndarray] = []
        ids: dict[bytes, int] = {}

        def timeline(times):
            key = times.tobytes()
            if key not in ids:
                ids[key] = len(self.timelines)
                self.timelines.append(np.ascontiguousarray(times, np.float64))
            return ids[key]

        self.scalar_blocks = self._blocks([(s, timeline(s.times), c, d) for s, c, d in scalar_tracks], quat=False)
        self.quat_blocks = self._blocks([(s, timeline(s.times), None, d) for s, d in quat_tracks], quat=True)
        self.scalar_dest = np.concatenate([b.dest for b in self.scalar_blocks] + [np.zeros(0, np.int64)])
        self.quat_dest = np.concatenate([b.dest for b in self.quat_blocks] + [np.zeros(0, np.int64)])

    @staticmethod
    def _blocks(tracks, quat: bool) -> list:
        out = []
        for mode in ("STEP", "LINEAR", "CUBICSPLINE"):
            rows = [t for t in tracks if t[0].interpolation == mode]
            if not rows:
                continue
            parts = {"values": [], "in_tan": [], "out_tan": []}
            offsets, start = [], 0
            for sampler, _, comp, _ in rows:
                v = sampler.values if quat else sampler.values[..., comp]
                if mode == "CUBICSPLINE":
                    parts["in_tan"].append(v[:, 0])
                    parts["values"].append(v[:, 1])
                    parts["out_tan"].append(v[:, 2])
                else:
                    parts["values"].append(v)
                offsets.append(start)
                start += len(sampler.times)
            cat = {k: np.ascontiguousarray(np.concatenate(v), np.float64) if v else None for k, v in parts.items()}
            block = _Block(mode=mode, timeline=np.array([r[1] for r in rows], np.int64),
                           offset=np.array(offsets, np.int64)[:, None], dest=np.array([r[3] for r in rows], np.int64),
                           values=cat["values"], in_tan=cat["in_tan"], out_tan=cat["out_tan"])
            if quat and mode == "LINEAR":
                v = block.values = _normalize_quats(block.values)
                nxt = np.concatenate([v[1:], v[-1:]])  # at a track's last key the "next" is never used
                arc, inv_sin, sign = slerp_segments(v, nxt)
                block.pairs = np.ascontiguousarray(np.concatenate([v, sign[:, None] * nxt], axis=1))
                block.arcs = np.ascontiguousarray(np.stack([arc, inv_sin], axis=1))
                block.any_small = bool(np.any(inv_sin == 0))
            out.append(block)
        return out

    def segments(self, times: np.ndarray):
        """(k, s, t_d, has_next), each (timelines, I): the key segment of every timeline at every time."""
        n, m = len(self.timelines), len(times)
        k = np.zeros((n, m), np.int64)
        s = np.zeros((n, m))
        td = np.ones((n, m))
        nxt = np.zeros((n, 1), np.int64)
        for j, keys in enumerate(self.timelines):  # one iteration per distinct key-time array
            if len(keys) < 2:
                continue  # one key: k = 0, s = 0, no next key
            kj = np.clip(np.searchsorted(keys, times, side="right") - 1, 0, len(keys) - 2)
            t0, t1 = keys[kj], keys[kj + 1]
            k[j], td[j], nxt[j] = kj, t1 - t0, 1
            s[j] = np.clip((times - t0) / (t1 - t0), 0.0, 1.0)
        return k, s, td, nxt

    def evaluate(self, times):
        times = np.atleast_1d(np.asarray(times, np.float64))
        k, s, td, nxt = self.segments(times)
        scalars = [self._eval(b, k, s, td, nxt, quat=False) for b in self.scalar_blocks]
        quats = [self._eval(b, k, s, td, nxt, quat=True) for b in self.quat_blocks]
        sv = np.concatenate(scalars, axis=0).T if scalars else np.zeros((len(times), 0))
        qv = np.concatenate(quats, axis=0).transpose(1, 0, 2) if quats else np.zeros((len(times), 0, 4))
        return sv, self.scalar_dest, qv, self.quat_dest

    @staticmethod
    def _eval(b: _Block, k, s, td, nxt, quat: bool) -> np.ndarray:
        i0 = b.offset + k[b.timeline]  # (R, I)
        i1 = i0 + nxt[b.timeline]
        u = s[b.timeline]
        if b.mode == "STEP":
            mask = (u >= 1.0)[..., None] if quat else u >= 1.0
            return np.where(mask, b.values[i1], b.values[i0])
        if b.mode == "LINEAR":
            if quat:
                return _slerp_pairs(b.pairs[i0], b.arcs[i0], u, b.any_small)
            return (1.0 - u) * b.values[i0] + u * b.values[i1]  # exact at both keys
        d = td[b.timeline]
        if quat:
            u, d = u[..., None], d[..., None]
        v = hermite(b.values[i0], b.out_tan[i0], b.values[i1], b.in_tan[i1], u, d)
        return _normalize_quats(v) if quat else v
