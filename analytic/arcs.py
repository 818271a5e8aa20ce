"""Solution spaces on the circle of aligned attitudes: batched unions of closed arcs of psi.

An `ArcSet` holds, per scenario, up to k disjoint closed intervals of psi cut at +-pi
(`start <= stop` in [-pi, pi], valid ones first, in no particular order); an arc through
+-pi is stored as two intervals and reported as one. Public views follow docs/architecture.md:
arcs `[lo, lo + length]` with `lo` in [-pi, pi) and `length` in [0, 2 pi]. Angles in radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analytic import kernels

PI = np.pi
TWO_PI = 2.0 * np.pi
PSI_TOL = 1e-12
"""Slack (rad) when deciding that closed intervals touch or overlap."""


def wrap(psi: np.ndarray) -> np.ndarray:
    """Angle(s) wrapped to [-pi, pi) (rad)."""
    psi = np.asarray(psi, dtype=np.float64)
    w = psi - TWO_PI * np.floor((psi + PI) * (1.0 / TWO_PI))
    return np.where(w >= PI, w - TWO_PI, np.where(w < -PI, w + TWO_PI, w))


def _normalise(start: np.ndarray, stop: np.ndarray, valid: np.ndarray) -> ArcSet:
    """Sort, merge overlapping or touching intervals, and trim the capacity to what is used."""
    key = np.where(valid, start, np.inf)
    order = np.argsort(key, axis=-1, kind="stable")
    start = np.take_along_axis(start, order, -1)
    stop = np.take_along_axis(stop, order, -1)
    valid = np.take_along_axis(valid, order, -1)
    reach = np.maximum.accumulate(np.where(valid, stop, -np.inf), axis=-1)
    prev = np.concatenate([np.full((*reach.shape[:-1], 1), -np.inf), reach[..., :-1]], -1)
    first = valid & (start > prev + PSI_TOL)
    nxt_new = np.concatenate([first[..., 1:] | ~valid[..., 1:],
                              np.ones((*first.shape[:-1], 1), bool)], -1)
    last = valid & nxt_new
    lo = np.sort(np.where(first, start, np.inf), axis=-1)
    hi = np.sort(np.where(last, reach, np.inf), axis=-1)
    ok = np.isfinite(lo)
    k = max(1, int(ok.sum(axis=-1).max(initial=0)))
    lo, hi, ok = lo[..., :k], hi[..., :k], ok[..., :k]
    return ArcSet(np.where(ok, lo, 0.0), np.where(ok, hi, 0.0), ok)


def _cut(lo: np.ndarray, length: np.ndarray, valid: np.ndarray) -> tuple[np.ndarray, ...]:
    """Arcs (..., j) as intervals (..., 2j) of [-pi, pi], unsorted: (start, stop, valid)."""
    lo, length, valid = np.broadcast_arrays(lo, length, np.asarray(valid, bool))
    length = np.clip(length, 0.0, TWO_PI)
    full = length >= TWO_PI
    lo = wrap(lo)
    end = lo + length
    over = valid & ~full & (end > PI)
    return (np.concatenate([np.where(full, -PI, lo), np.full(lo.shape, -PI)], -1),
            np.concatenate([np.where(full, PI, np.minimum(end, PI)),
                            np.where(over, end - TWO_PI, -PI)], -1),
            np.concatenate([valid, over], -1))


def _compact(start: np.ndarray, stop: np.ndarray, valid: np.ndarray) -> ArcSet:
    """Drop invalid intervals (no sorting, no merging) and trim the capacity to what is used."""
    shape, j = valid.shape[:-1], valid.shape[-1]
    v = valid.reshape(-1, j)
    k = max(1, int(v.sum(axis=-1).max(initial=0)))
    rows, cols = np.nonzero(v)
    pos = (np.cumsum(v, axis=-1, dtype=np.int16) - 1)[rows, cols]
    out = [np.zeros((v.shape[0], k)), np.zeros((v.shape[0], k)), np.zeros((v.shape[0], k), bool)]
    out[0][rows, pos] = start.reshape(-1, j)[rows, cols]
    out[1][rows, pos] = stop.reshape(-1, j)[rows, cols]
    out[2][rows, pos] = True
    return ArcSet(*(x.reshape((*shape, k)) for x in out))


@dataclass(frozen=True)
class ArcSet:
    """Batched union of closed arcs of psi (rad): disjoint intervals (..., k) of [-pi, pi].

    Valid intervals come first; their order is unspecified (`arcs` and `to_list` sort).
    """

    start: np.ndarray
    stop: np.ndarray
    valid: np.ndarray

    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape."""
        return self.start.shape[:-1]

    def __repr__(self) -> str:
        """One scenario's arcs (`to_list`, 6 digits); for a batch its shape and capacity."""
        if self.shape:
            return f"<ArcSet shape={self.shape} capacity={self.start.shape[-1]}>"
        arcs = ", ".join(f"({lo:.6g}, {hi:.6g})" for lo, hi in self.to_list())
        return f"<ArcSet [{arcs}]>"

    @classmethod
    def from_arcs(cls, lo: np.ndarray, length: np.ndarray, valid: np.ndarray) -> ArcSet:
        """From arcs [lo, lo + length] (..., j), any lo (rad), length clipped to [0, 2 pi].

        Examples
        --------
        Overlapping arcs merge; one through pi is stored cut in two and reported whole:

        >>> from analytic import ArcSet
        >>> ArcSet.from_arcs([0.0, 0.5, 3.0], [1.0, 1.0, 0.5], [True, True, True]).to_list()
        [(0.0, 1.5), (3.0, 3.5)]
        >>> ArcSet.from_arcs([[0.0], [1.0]], [[1.0], [7.0]], [[True], [True]])
        <ArcSet shape=(2,) capacity=1>
        """
        return _normalise(*_cut(lo, length, valid))

    @classmethod
    def points(cls, psi: np.ndarray, valid: np.ndarray | None = None) -> ArcSet:
        """Zero-length arcs at psi (..., j) (rad)."""
        psi = wrap(psi)
        v = np.ones(psi.shape, bool) if valid is None else valid
        return _normalise(psi, psi, np.broadcast_to(v, psi.shape))

    @classmethod
    def circle(cls, shape: tuple[int, ...]) -> ArcSet:
        """The whole circle, for every scenario of `shape`."""
        return ArcSet(np.full((*shape, 1), -PI), np.full((*shape, 1), PI),
                      np.ones((*shape, 1), bool))

    def arcs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lo, length, valid) (..., k): sorted arcs, lo in [-pi, pi), the one through pi joined."""
        s = _normalise(self.start, self.stop, self.valid)
        n = s.valid.sum(axis=-1)
        idx_last = np.maximum(n - 1, 0)[..., None]
        last_stop = np.take_along_axis(s.stop, idx_last, -1)[..., 0]
        last_start = np.take_along_axis(s.start, idx_last, -1)[..., 0]
        join = (n >= 2) & (s.start[..., 0] == -PI) & (last_stop == PI)
        lo = s.start.copy()
        length = s.stop - s.start
        valid = s.valid.copy()
        lo[..., 0] = np.where(join, last_start, lo[..., 0])
        length[..., 0] = np.where(join, PI - last_start + s.stop[..., 0] + PI, length[..., 0])
        np.put_along_axis(valid, idx_last, ~join[..., None] & np.take_along_axis(
            valid, idx_last, -1), -1)
        full = (length[..., 0] >= TWO_PI) & valid[..., 0]
        lo[..., 0] = np.where(full, -PI, wrap(lo[..., 0]))
        return np.where(valid, lo, 0.0), np.where(valid, length, 0.0), valid

    def to_list(self, i: int = 0) -> list[tuple[float, float]]:
        """Arcs [(lo, hi), ...] of scenario i (flat index; hi = lo + length may exceed pi).

        Examples
        --------
        >>> from analytic import ArcSet
        >>> arcs = ArcSet.from_arcs([[0.0, 2.0], [-1.0, 0.0]], [[1.0, 0.5], [2.0, 0.0]],
        ...                         [[True, True], [True, False]])
        >>> arcs.to_list(0), arcs.to_list(1)
        ([(0.0, 1.0), (2.0, 2.5)], [(-1.0, 1.0)])
        >>> ArcSet.circle(()).to_list()  # the whole circle: [-pi, pi]
        [(-3.141592653589793, 3.141592653589793)]
        """
        k = self.start.shape[-1]
        one = ArcSet(*(x.reshape(-1, k)[i:i + 1] for x in (self.start, self.stop, self.valid)))
        lo, length, valid = (x[0] for x in one.arcs())
        return sorted((float(a), float(a + b)) for a, b, v in zip(lo, length, valid, strict=True)
                      if v)

    def is_circle(self) -> bool:
        """Whether every scenario's set is the whole circle (as built by `circle`)."""
        return bool(np.all(self.valid[..., 0]) and np.all(self.start[..., 0] == -PI)
                    and np.all(self.stop[..., 0] == PI))

    def compact(self) -> ArcSet:
        """The same sets with invalid intervals dropped and the capacity trimmed."""
        return _compact(self.start, self.stop, self.valid)

    def is_empty(self) -> np.ndarray:
        """Mask (...) of scenarios whose set is empty."""
        return ~self.valid.any(axis=-1)

    def measure(self) -> np.ndarray:
        """Total length (rad) of the set, (...)."""
        return np.where(self.valid, self.stop - self.start, 0.0).sum(axis=-1)

    def _gaps(self, psi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = wrap(psi)[..., None]
        s, e = self.start[..., None, :], self.stop[..., None, :]
        inside = (s - PSI_TOL <= x) & (x <= e + PSI_TOL)
        ds = np.abs(wrap(x - s))
        de = np.abs(wrap(x - e))
        return inside, ds, de

    def contains(self, psi: np.ndarray) -> np.ndarray:
        """Membership (..., M) of the angles psi (..., M) (rad), closed with PSI_TOL slack."""
        inside, ds, de = self._gaps(psi)
        near = np.minimum(ds, de) <= PSI_TOL
        return ((inside | near) & self.valid[..., None, :]).any(axis=-1)

    def distance(self, psi: np.ndarray) -> np.ndarray:
        """Circular distance (rad) (..., M) from psi (..., M) to the set; inf if it is empty."""
        inside, ds, de = self._gaps(psi)
        d = np.where(inside, 0.0, np.minimum(ds, de))
        return np.where(self.valid[..., None, :], d, np.inf).min(axis=-1)

    def nearest(self, psi: np.ndarray) -> np.ndarray:
        """The point of the set (rad) (...) nearest to psi (...); psi itself if the set is empty.

        Equidistant points: the smaller angle in [-pi, pi).
        """
        psi = np.asarray(psi, dtype=np.float64)
        inside, ds, de = (g[..., 0, :] for g in self._gaps(psi[..., None]))
        x = wrap(psi)[..., None]
        cand = wrap(np.where(inside, x, np.where(ds <= de, self.start, self.stop)))
        d = np.where(self.valid, np.where(inside, 0.0, np.minimum(ds, de)), np.inf)
        tied = d <= d.min(axis=-1, keepdims=True)
        best = np.where(tied, cand, np.inf).min(axis=-1)
        return np.where(self.is_empty(), wrap(psi), best)

    def intersection(self, other: ArcSet) -> ArcSet:
        """Set intersection, scenario by scenario (compiled: analytic.kernels.intersection)."""
        shape = np.broadcast_shapes(self.shape, other.shape)

        def flat(x: np.ndarray) -> np.ndarray:
            return np.ascontiguousarray(np.broadcast_to(x, shape + x.shape[-1:]).reshape(
                -1, x.shape[-1]))

        N, k = int(np.prod(shape)), self.start.shape[-1] * other.start.shape[-1]
        start, stop, count = np.empty((N, k)), np.empty((N, k)), np.empty(N, np.int64)
        kernels.intersection(flat(self.start), flat(self.stop), flat(self.valid),
                             flat(other.start), flat(other.stop), flat(other.valid), start,
                             stop, count)
        return from_counts(start, stop, count).reshape(shape)

    def union(self, other: ArcSet) -> ArcSet:
        """Set union, scenario by scenario."""
        shape = np.broadcast_shapes(self.shape, other.shape)

        def cat(x: np.ndarray, y: np.ndarray) -> np.ndarray:
            return np.concatenate([np.broadcast_to(x, shape + x.shape[-1:]),
                                   np.broadcast_to(y, shape + y.shape[-1:])], -1)

        return _normalise(cat(self.start, other.start), cat(self.stop, other.stop),
                          cat(self.valid, other.valid))

    def where(self, mask: np.ndarray, other: ArcSet) -> ArcSet:
        """Scenario-wise choice: self where mask, other elsewhere."""
        k = max(self.start.shape[-1], other.start.shape[-1])
        x, y = self.padded(k), other.padded(k)
        m = np.asarray(mask)[..., None]
        return ArcSet(np.where(m, x.start, y.start), np.where(m, x.stop, y.stop),
                      np.where(m, x.valid, y.valid))

    def take(self, i: np.ndarray) -> ArcSet:
        """Scenarios i (indices into a flat batch)."""
        return ArcSet(self.start[i], self.stop[i], self.valid[i])

    def put(self, i: np.ndarray, other: ArcSet) -> ArcSet:
        """A copy with scenarios i (flat batch) replaced by `other`."""
        k = max(self.start.shape[-1], other.start.shape[-1])
        x, y = self.padded(k), other.padded(k)
        start, stop, valid = x.start.copy(), x.stop.copy(), x.valid.copy()
        start[i], stop[i], valid[i] = y.start, y.stop, y.valid
        return ArcSet(start, stop, valid)

    def padded(self, k: int) -> ArcSet:
        """The same set with capacity k (>= the current one)."""
        extra = k - self.start.shape[-1]
        if extra <= 0:
            return self
        pad = [(0, 0)] * (self.start.ndim - 1) + [(0, extra)]
        return ArcSet(np.pad(self.start, pad), np.pad(self.stop, pad), np.pad(self.valid, pad))

    def reshape(self, shape: tuple[int, ...]) -> ArcSet:
        """The same sets with a new batch shape."""
        k = self.start.shape[-1]
        return ArcSet(self.start.reshape((*shape, k)), self.stop.reshape((*shape, k)),
                      self.valid.reshape((*shape, k)))


def from_counts(start: np.ndarray, stop: np.ndarray, count: np.ndarray) -> ArcSet:
    """Flat ArcSet (N,) from intervals (N, k) of which the first count[i] are used."""
    N, k = count.shape[0], max(1, int(count.max(initial=0)))
    out = np.empty((N, k)), np.empty((N, k)), np.empty((N, k), bool)
    kernels.compact(start, stop, count, *out)
    return ArcSet(*out)


def concatenate(sets: list[ArcSet]) -> ArcSet:
    """Join flat batches (n_i, k_i) of arc sets into one (sum n_i, max k_i)."""
    k = max(s.start.shape[-1] for s in sets)
    ps = [s.padded(k) for s in sets]
    return ArcSet(*(np.concatenate([getattr(p, f) for p in ps]) for f in ("start", "stop",
                                                                          "valid")))


def band_half_widths(m: np.ndarray, r: np.ndarray, lo: np.ndarray,
                     hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(a1, a2, ok): lo <= m + r cos(x) <= hi  <=>  ok and a2 <= |x| <= a1 (rad)."""
    pos = r > 0
    rs = np.where(pos, r, 1.0)
    with np.errstate(over="ignore"):  # tiny r: |x| overflows to inf, which the clip handles
        x_lo = np.where(pos, (lo - m) / rs, np.where(lo <= m, -2.0, 2.0))
        x_hi = np.where(pos, (hi - m) / rs, np.where(m <= hi, 2.0, -2.0))
    a1 = np.arccos(np.clip(x_lo, -1.0, 1.0))  # cos(x) >= x_lo  <=>  |x| <= a1
    a2 = np.arccos(np.clip(x_hi, -1.0, 1.0))  # cos(x) <= x_hi  <=>  |x| >= a2
    return a1, a2, (x_lo <= 1.0) & (x_hi >= -1.0) & (a2 <= a1)


def band(m: np.ndarray, r: np.ndarray, psi0: np.ndarray, lo: np.ndarray, hi: np.ndarray,
         raw: bool = False) -> ArcSet:
    """{psi : lo <= m + r cos(psi - psi0) <= hi}: at most two arcs symmetric about psi0 (rad).

    r >= 0; r = 0 is the constant case (the whole circle or nothing). raw: skip sorting and
    merging (the intervals are still disjoint), for use as an operand of `intersection`.
    """
    m, r, psi0, lo, hi = np.broadcast_arrays(*(np.asarray(x, dtype=np.float64)
                                               for x in (m, r, psi0, lo, hi)))
    a1, a2, ok = band_half_widths(m, r, lo, hi)
    width = a1 - a2
    one = a2 == 0.0  # the two arcs join at psi0
    lo_arcs = np.stack([np.where(one, psi0 - a1, psi0 + a2), psi0 - a1], -1)
    len_arcs = np.stack([np.where(one, 2.0 * a1, width), width], -1)
    valid = np.stack([ok, ok & ~one], -1)
    cut = _cut(lo_arcs, len_arcs, valid)
    return ArcSet(*cut) if raw else _normalise(*cut)
