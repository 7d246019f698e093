"""Hash grids: cubic cells of a side in metres hashed into a power-of-two number of buckets, each
bucket's list kept in one array by a counting sort (``start`` / ``count`` / ``cursor``, see ``table``).
Cells sharing a bucket are told apart by the cell of the element (``cell_of``) or by its key
(``key_of``). Boxes spanning more than ``MAX_SPAN`` cells along an axis, or not finite, are left out
by ``box_cells`` (a cloth that blew up).
"""

import numpy as np
import taichi as ti

from physics.cloth.launch import kernel
from physics.cloth.ndarrays import I1, V3

MAX_SPAN = 256
"""Cells along an axis beyond which a box is left out (a cloth that blew up)."""

KEY_BITS = 21
"""Bits per axis of a cell's key: keys are exact within ±2**20 cells of the origin."""


@ti.func
def cell_of(p, inv_cell):
    return ti.cast(ti.floor(p * inv_cell), ti.i32)


@ti.func
def bucket_of(c, size, garment=0):
    """Cell ``c``'s bucket among ``size``, a power of two (with ``garment``: that garment's in the cell)."""
    return ((c[0] * 73856093) ^ (c[1] * 19349663) ^ (c[2] * 83492791) ^ (garment * 50331653)) & (size - 1)


@ti.func
def key_of(c):
    k = ti.cast(c, ti.i64) & ti.cast((1 << KEY_BITS) - 1, ti.i64)
    return (k[0] << (2 * KEY_BITS)) | (k[1] << KEY_BITS) | k[2]


@ti.func
def box_cells(lo, hi, pad, inv_cell):
    """The cells ``lo..hi`` (inclusive) that the box ``lo..hi`` (m) grown by ``pad`` overlaps, and
    whether it is finite and within ``MAX_SPAN`` cells and the keys' range."""
    lo, hi = (lo - pad) * inv_cell, (hi + pad) * inv_cell
    ok = (hi - lo).max() < MAX_SPAN and ti.max(-lo, hi).max() < (1 << (KEY_BITS - 1))  # false for NaN
    return ti.cast(ti.floor(lo), ti.i32), ti.cast(ti.floor(hi), ti.i32), ok


@ti.func
def cells_of(x: ti.template(), t, pad, inv_cell):
    """The cells that triangle ``t``'s box grown by ``pad`` (m) overlaps (``box_cells``)."""
    a, b, c = x[t[0]], x[t[1]], x[t[2]]
    return box_cells(ti.min(a, b, c), ti.max(a, b, c), pad, inv_cell)


@kernel
def bin_vertices(x: V3, inv_cell: ti.f32, start: I1, count: I1, cursor: I1, ids: I1):
    """Counting sort of the vertices by the bucket of their cell."""
    size = count.shape[0]
    for h in range(size):
        count[h], cursor[h] = 0, 0
    for i in range(x.shape[0]):
        ti.atomic_add(count[bucket_of(cell_of(x[i], inv_cell), size)], 1)
    ti.loop_config(serialize=True)
    for h in range(size):  # bucket h's list begins at start[h]
        start[h + 1] = start[h] + count[h]
    for i in range(x.shape[0]):
        c = cell_of(x[i], inv_cell)
        h = bucket_of(c, size)
        ids[start[h] + ti.atomic_add(cursor[h], 1)] = i


@kernel
def most_moved(x: V3, x_build: V3) -> ti.f32:
    """The largest distance (m) of a vertex from its position in ``x_build``."""
    most = 0.0
    for i in range(x.shape[0]):
        ti.atomic_max(most, (x[i] - x_build[i]).norm())
    return most


def table(n: int) -> tuple[ti.Ndarray, ti.Ndarray, ti.Ndarray]:
    """``start`` (buckets + 1, zeroed), ``count`` and ``cursor`` for a power of two ≥ 2n buckets."""
    size = int(2 ** np.ceil(np.log2(2 * max(n, 1) + 1)))
    start = ti.ndarray(ti.i32, shape=size + 1)
    start.fill(0)
    return start, ti.ndarray(ti.i32, shape=size), ti.ndarray(ti.i32, shape=size)


class Pairs:
    """A list of candidate pairs that grows to hold what a search finds."""

    def __init__(self, capacity: int):
        self.pairs = ti.Vector.ndarray(2, ti.i32, shape=max(capacity, 1))
        self.counter = ti.ndarray(ti.i32, shape=1)
        self.n = 0

    def find(self, search, *args, keep: int = 0) -> None:
        """Run ``search(*args, pairs, counter)`` (a search kernel) after the first ``keep`` pairs,
        again in a larger list if it did not hold them."""
        self.counter.fill(keep)
        self.n = int(search(*args, self.pairs, self.counter))
        if self.n > self.pairs.shape[0]:
            grown = np.zeros((int(1.5 * self.n), 2), dtype=np.int32)
            grown[:keep] = self.pairs.to_numpy()[:keep]
            self.pairs = ti.Vector.ndarray(2, ti.i32, shape=len(grown))
            self.pairs.from_numpy(grown)
            self.counter.fill(keep)
            self.n = int(search(*args, self.pairs, self.counter))
