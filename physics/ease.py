"""Girth ease between garment layers: the room an outer garment has round an inner one.

Round a hull, a garment's girth at each height is the width of its patterns there
(``PlacedGarment.girth``). The cloth solver keeps layers a ``thickness`` apart, so where two garments
are both round a segment, the outer one needs at least the inner one's girth plus 2π·thickness: with
less, the contacts that push the layers apart and the seams that hold each garment closed pull
against each other, and the layers cross. A pullover sleeve cut 2 cm wider than the shirt sleeve under
it did so at a 3 cm mesh, where the thickness is 5.6 mm and the room needed 3.5 cm. ``tight_layers``
finds such places before a drape. Lengths are in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import permutations

import numpy as np

from physics.hull import SLAB, SegmentHull
from physics.placement import PlacedGarment
from physics.rings import section_girth


@dataclass(frozen=True)
class Tight:
    """Garment ``outer`` over garment ``inner`` round ``hull``: its least ``ease`` (girth over the
    inner's, m) at ``height`` (m along the hull's axis), under the ``needed`` 2π·thickness."""

    outer: str
    inner: str
    hull: str
    height: float
    ease: float
    needed: float

    def __str__(self) -> str:
        return (f"{self.outer} over {self.inner} round {self.hull}: {100 * self.ease:.1f} cm of girth ease at "
                f"{100 * self.height:.0f} cm along the hull, where layers {1000 * self.needed / (2 * math.pi):.1f} mm "
                f"apart need {100 * self.needed:.1f} cm; they may cross there")


PLATEAU = 0.02
"""A garment's girth within this share of its largest round a hull counts as that largest."""


def tight_layers(placed: dict[str, PlacedGarment], hulls: dict[str, SegmentHull], thickness: float) -> list[Tight]:
    """Each pair of garments where every pattern of ``outer`` on a hull lies on a higher layer than
    every pattern of ``inner`` there, and at some height where both are round the hull the outer has
    less than 2π·``thickness`` of girth over the inner: the tightest such height per pair and hull.

    Both are round the hull where each is as wide as the hull's cross-section, at or below the
    highest height of its widest girth there (``PLATEAU``): above that, a sleeve's cap or a bodice's
    armholes meet patterns on other hulls, so the hull's patterns alone do not measure the girth."""
    needed = 2 * math.pi * thickness
    found = []
    for outer, inner in permutations(placed, 2):
        for hull, around in placed[outer].girth.items():
            under = placed[inner].girth.get(hull)
            if under is None or _layers(placed[outer], hull).min() <= _layers(placed[inner], hull).max():
                continue
            section, top = section_girth(hulls[hull]), min(_top(around), _top(under))
            rows = np.arange(len(section))
            ease = np.where((around >= section) & (under >= section) & (rows <= top), around - under, np.inf)
            k = int(np.argmin(ease))
            if ease[k] < needed:
                found.append(Tight(outer, inner, hull, k * SLAB, float(ease[k]), needed))
    return found


def _layers(pg: PlacedGarment, hull: str) -> np.ndarray:
    """The layers of a garment's patterns on ``hull``."""
    return np.array([pg.layer[p] for p, h in pg.hull.items() if h == hull])


def _top(girth: np.ndarray) -> int:
    """The highest profile row where ``girth`` is within ``PLATEAU`` of its largest."""
    return int(np.flatnonzero(girth >= (1 - PLATEAU) * girth.max())[-1])
