"""The rings that pre-positioning wraps a garment's patterns on, round the legs' hulls.

The paper wraps patterns on the hull itself, a convex cylinder as wide as the segment's widest part,
so a trouser hem hangs 10 cm from the ankle, and the seams that close it pull straight across the
leg. On the legs' hulls (``LEGS``), the ring at each height here is the hull's cross-section there
(``SegmentHull.profile``) grown toward the paper's cylinder until it has the garment's own girth at
that height (``girths``, with ``SLACK``), never beyond the cylinder; beyond the hull's ends it turns
into the cylinder (``BEYOND``). A garment looser than the leg keeps its own width; one closer than
the cylinder is wrapped close to the leg, its seams nearly shut. Every ring is then moved the
pattern's offset further out. Arc length runs round a ring from the front (angle 0) toward increasing
angle; between the profile's heights the rings are interpolated linearly. Lengths are in metres.
"""

from __future__ import annotations

import numpy as np

from physics.hull import PROFILE_ANGLES, SLAB, SegmentHull

SLACK = 1.2
"""A ring's girth over the patterns' width round it, so that neighbouring patterns start apart."""

LEGS = ("leftLeg", "rightLeg")
"""The hulls with fitted rings. The other hulls keep the paper's cylinders: on the trunk, garments
on different hulls overlap (a shirt on the torso tucked into trousers on the legs); an arm's hull is
narrow, and fitted rings there caught a jumpsuit's torso panels round the arm's root."""

BEYOND = 0.1
"""Beyond a hull's ends, where its cross-sections are not known, the rings turn into the paper's
cylinder over this length (m): a trouser waist above the leg hulls is wrapped as the paper does."""

GRID = 2 * np.pi * np.arange(PROFILE_ANGLES + 1) / PROFILE_ANGLES
"""The ring's sampled angles (rad), the first repeated at 2 pi."""


class Rings:
    """Ring radii and arc lengths per (hull, offset), built on first use. ``girths`` maps a hull's name
    to the garment's width round it at each profile height (m, see ``girths``); a hull without one
    keeps the paper's cylinder."""

    def __init__(self, girths: dict[str, np.ndarray] | None = None) -> None:
        self.girths = girths or {}
        self._tables: dict[tuple[str, float], tuple[np.ndarray, np.ndarray]] = {}

    def table(self, hull: SegmentHull, offset: float) -> tuple[np.ndarray, np.ndarray]:
        """(radius, arc length from angle 0), each (T + 1, len(GRID)): one row per profile height,
        then the paper's cylinder."""
        key = (hull.name, offset)
        if key not in self._tables:
            cylinder = np.broadcast_to(hull.radius(GRID), (len(hull.profile), len(GRID)))
            r = cylinder
            if hull.name in self.girths:
                section = np.concatenate([hull.profile, hull.profile[:, :1]], axis=1)
                tight, loose = section_girth(hull, offset), _arcs(cylinder + offset)[:, -1]
                grow = np.clip((SLACK * self.girths[hull.name] - tight) / np.maximum(loose - tight, 1e-9), 0.0, 1.0)
                r = section + grow[:, None] * (cylinder - section)
            r = np.vstack([r, cylinder[:1]]) + offset
            self._tables[key] = (r, _arcs(r))
        return self._tables[key]

    def _rows(self, hull: SegmentHull, offset: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Radius and arc rows at heights ``t``: between profile heights interpolated, beyond the
        hull's ends turning into the cylinder over ``BEYOND``."""
        r, s = self.table(hull, offset)
        t = np.asarray(t, dtype=np.float64)
        x = np.clip(t / SLAB, 0.0, len(r) - 2)
        i = np.floor(x).astype(np.int64)
        j, f = np.minimum(i + 1, len(r) - 2), (x - i)[:, None]
        w = np.clip(np.maximum(-t, t - hull.length) / BEYOND, 0.0, 1.0)[:, None]
        return ((1 - w) * ((1 - f) * r[i] + f * r[j]) + w * r[-1],
                (1 - w) * ((1 - f) * s[i] + f * s[j]) + w * s[-1])

    def length(self, hull: SegmentHull, offset: float, t: np.ndarray) -> np.ndarray:
        """The rings' girths (m) at heights ``t`` (N,)."""
        return self._rows(hull, offset, t)[1][:, -1]

    def arc(self, hull: SegmentHull, offset: float, t: np.ndarray, angle: np.ndarray) -> np.ndarray:
        """Arc length (m) from the front to ``angle`` (N,) on the rings at heights ``t`` (N,)."""
        _, s = self._rows(hull, offset, t)
        return _at(s, np.mod(angle, 2 * np.pi) / GRID[1])

    def points(self, hull: SegmentHull, offset: float, t: np.ndarray, arc: np.ndarray) -> np.ndarray:
        """World points (N, 3) at heights ``t`` (N,) and arc lengths ``arc`` (N, m, taken round the ring)."""
        r, s = self._rows(hull, offset, t)
        arc = np.mod(arc, s[:, -1])
        j = np.clip((s <= arc[:, None]).sum(axis=1) - 1, 0, PROFILE_ANGLES - 1)
        rows = np.arange(len(s))
        step = np.maximum(s[rows, j + 1] - s[rows, j], 1e-12)
        x = j + np.clip((arc - s[rows, j]) / step, 0.0, 1.0)
        return hull.point(t, x * GRID[1], _at(r, x))


def section_girth(hull: SegmentHull, offset: float = 0.0) -> np.ndarray:
    """The girth (m) of each of the hull's cross-sections (``SegmentHull.profile``), ``offset`` further out."""
    return _arcs(np.concatenate([hull.profile, hull.profile[:, :1]], axis=1) + offset)[:, -1]


def girth(outlines: list[tuple[np.ndarray, np.ndarray]], hull: SegmentHull) -> np.ndarray:
    """A garment's width round ``hull`` at each of its profile heights (m; 0 where no pattern reaches):
    the sum over its patterns on the hull of each outline's width across at that height. ``outlines``
    lists, per pattern, its outline as (heights along the axis, positions across), both (K,) round the
    closed outline."""
    heights = SLAB * np.arange(len(hull.profile))
    return sum((_width(t, a, heights) for t, a in outlines), np.zeros(len(heights)))


def girths(around: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The garment's ``girth`` round each of the ``LEGS`` that ``around`` (hull name -> girth) holds,
    and beyond the patterns' ends the width at the nearest height they reach."""
    found = {}
    for name, width in ((n, w) for n, w in around.items() if n in LEGS):
        reached = np.flatnonzero(width > 0)
        if len(reached):  # beyond the patterns' ends, their width at the nearest height they reach
            heights = SLAB * np.arange(len(width))
            found[name] = np.interp(heights, heights[reached], width[reached])
    return found


def _width(t: np.ndarray, across: np.ndarray, heights: np.ndarray) -> np.ndarray:
    """Width across (m) of a closed outline at each of ``heights``: from its leftmost to its rightmost
    crossing of that height; 0 where it does not reach."""
    t2, a2 = np.roll(t, -1), np.roll(across, -1)
    lo, hi = np.minimum(t, t2), np.maximum(t, t2)
    h = heights[:, None]
    cross = (lo <= h) & (h < hi)
    with np.errstate(divide="ignore", invalid="ignore"):
        at = across + (h - t) * (a2 - across) / (t2 - t)
    wide = np.where(cross, at, -np.inf).max(axis=1) - np.where(cross, at, np.inf).min(axis=1)
    return np.where(cross.any(axis=1), wide, 0.0)


def _arcs(r: np.ndarray) -> np.ndarray:
    """Cumulative arc length (T, len(GRID)) along rings of radii ``r`` at the angles ``GRID``."""
    xy = np.stack([r * np.cos(GRID), r * np.sin(GRID)], axis=-1)
    step = np.linalg.norm(np.diff(xy, axis=1), axis=-1)
    return np.concatenate([np.zeros((len(r), 1)), np.cumsum(step, axis=1)], axis=1)


def _at(table: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Row-wise linear interpolation of ``table`` (N, len(GRID)) at fractional columns ``x`` (N,)."""
    rows = np.arange(len(table))
    j = np.clip(np.floor(x).astype(np.int64), 0, PROFILE_ANGLES - 1)
    f = x - j
    return (1 - f) * table[rows, j] + f * table[rows, j + 1]
