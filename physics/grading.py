"""Pattern grading: sewing patterns drafted for a reference body, scaled to the body they are dressed on.

Each pattern is scaled in its own 2D frame, about its origin: along its up-direction (the hull axis:
its anchor's up-vector, else the axis seen through its GarmentCode placement, as pre-positioning
wraps it) by the ratio of the body heights, and across it (around the hull) by a girth factor.
The body is measured at the landmark heights of ``physics.feature_points``: tape-measure girths of
the trunk at bust, waist and hips and its width at the armpits (across the shoulders), which the
parametric mannequin reproduces for GarmentCode's mean body (the hulls' perimeters do not: they
differ by up to 20 %, at the arms). A hull's factor is the largest ratio among the measures it
spans, so that a pattern keeps at least its drafted ease everywhere. Patterns on the neck and the
arms (collars, sleeves) follow the seams that join them to the others: their girth factor is the one
by which those seams' edges on the other patterns were graded, as a collar follows its neckline and
a sleeve cap its armhole. Lengths are in metres.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from kb.pattern import Edge, GarmentFile, Panel, euler_xyz
from physics.body import Body
from physics.feature_points import SLAB, girth, trunk_vertices
from physics.hull import SegmentHull

_TORSO, _LEGS = ("shoulders", "bust", "waist"), ("waist", "hips")
HULL_MEASURES: dict[str, tuple[str, ...]] = {
    "neck": _TORSO, "leftArm": _TORSO, "rightArm": _TORSO, "torso": _TORSO,
    "leftLeg": _LEGS, "rightLeg": _LEGS, "bothLegs": _LEGS, "torsoAndLegs": ("shoulders", "bust", "waist", "hips"),
}
"""Hull -> the body measures whose ratios set the girth factor of the patterns lying on it."""

FOLLOWERS = ("neck", "leftArm", "rightArm")
"""Hulls whose patterns take their girth factor from their seams to patterns on other hulls (the
hull's own factor when they have none)."""

TOLERANCE = 0.01
"""Ratios within this of 1 are taken as 1: the tape measures of GarmentCode's mean body and of its
parametric rebuild (``mannequin:mean``) agree to within it."""


@dataclass(frozen=True)
class Grade:
    """Scale factors from a reference body to a body: ``length`` along a pattern's up-direction
    (height ratio) and ``girth[hull]`` across a pattern lying on that hull."""

    length: float
    girth: dict[str, float]


def measurements(body: Body) -> dict[str, float]:
    """``body``'s height, the tape-measure girths of its trunk at bust, waist and hips, and the
    trunk's width at the armpits (``shoulders``), metres."""
    v = body.vertices
    heights = body.heights
    trunk = trunk_vertices(body.segments)
    armpits = trunk[np.abs(v[trunk, 1] - heights["armpit"]) < SLAB]
    tape = {k: girth(v, trunk, heights[k]) for k in ("bust", "waist", "hips")}
    return {"height": float(np.ptp(v[:, 1])), "shoulders": float(np.ptp(v[armpits, 0])), **tape}


def grade_factors(body: Body, reference: Body) -> Grade:
    """The grade from ``reference`` (the body the patterns are drafted for) to ``body``."""
    have, drafted = measurements(body), measurements(reference)
    ratio = {k: _snapped(have[k] / drafted[k]) for k in have}
    return Grade(ratio["height"], {hull: max(ratio[k] for k in keys) for hull, keys in HULL_MEASURES.items()})


def grade_garment(gf: GarmentFile, grade: Grade, lying: dict[str, str],
                  hulls: dict[str, SegmentHull]) -> tuple[GarmentFile, dict[str, float]]:
    """``gf`` with every pattern graded (see the module docstring): its outline, curvatures and
    anchor; and the girth factor of each pattern. ``lying`` maps each panel to the hull it lies on;
    ``hulls`` give the axis of unanchored patterns."""
    factor = {n: grade.girth[lying[n]] for n in gf.panels}
    leads = {n: _scaled(p, _scale(p, hulls[lying[n]], grade.length, factor[n]))
             for n, p in gf.panels.items() if lying[n] not in FOLLOWERS}
    for name in set(gf.panels) - set(leads):
        sewn = [s.b if s.a[0] == name else s.a for s in gf.stitches if name in (s.a[0], s.b[0])]
        sewn = [(panel, edge) for panel, edge in sewn if panel in leads]  # (panel, edge) across the seam
        drafted = sum(gf.panels[p].edges[e].length(gf.panels[p].vertices) for p, e in sewn)
        if drafted > 0:
            factor[name] = _snapped(sum(leads[p].edges[e].length(leads[p].vertices) for p, e in sewn) / drafted)
    panels = {n: leads[n] if n in leads else _scaled(p, _scale(p, hulls[lying[n]], grade.length, factor[n]))
              for n, p in gf.panels.items()}
    return dataclasses.replace(gf, panels=panels), factor


def _snapped(ratio: float) -> float:
    """``ratio``, or 1 within ``TOLERANCE`` of it."""
    return 1.0 if abs(ratio - 1.0) < TOLERANCE else ratio


def _scale(panel: Panel, hull: SegmentHull, along: float, across: float) -> np.ndarray:
    """The 2x2 map of the panel frame that scales by ``along`` its up-direction on ``hull`` and by
    ``across`` perpendicular to it."""
    if along == across:  # exactly, whatever the up-direction
        return along * np.eye(2)
    if panel.anchor is not None:
        up = np.asarray(panel.anchor.up, dtype=np.float64)
    else:  # the hull axis in the panel frame, as pre-positioning fits unanchored patterns
        up = (euler_xyz(panel.rotation).T @ hull.axis)[:2]
        up = up if np.linalg.norm(up) > 1e-6 else np.array([0.0, 1.0])
    up = up / np.linalg.norm(up)
    side = np.array([up[1], -up[0]])
    return along * np.outer(up, up) + across * np.outer(side, side)


def _scaled(panel: Panel, m: np.ndarray) -> Panel:
    """``panel`` mapped by the 2x2 linear map ``m`` of its frame (itself for the identity)."""
    if np.array_equal(m, np.eye(2)):
        return panel
    vertices = panel.vertices @ m.T
    anchor = panel.anchor
    if anchor is not None:
        anchor = dataclasses.replace(anchor, position=tuple(float(c) for c in m @ np.asarray(anchor.position)))
    edges = [_scaled_edge(e, panel.vertices, vertices, m) for e in panel.edges]
    return dataclasses.replace(panel, vertices=vertices, edges=edges, anchor=anchor)


def _scaled_edge(edge: Edge, old: np.ndarray, new: np.ndarray, m: np.ndarray) -> Edge:
    """``edge`` with its curvature re-expressed for the mapped endpoints ``new``. Bezier control
    points map exactly; a circular arc becomes the circle with the mapped arc's height (sagitta)."""
    kind = edge.curvature.kind
    if kind not in ("quadratic", "cubic", "circle"):
        return edge
    a, d = new[edge.start], new[edge.end] - new[edge.start]
    inner = edge.control_points(old)[1:-1] @ m.T  # a circle's middle point is the arc's midpoint
    rel = (inner - a) @ np.column_stack([d, [-d[1], d[0]]]) / (d @ d)  # along, across the edge
    if kind == "circle":
        chord = float(np.linalg.norm(d))
        height = float(rel[0, 1]) * chord
        radius = (chord**2 / 4 + height**2) / (2 * abs(height))
        params: tuple = (radius, abs(height) > radius, height < 0)
    else:
        params = tuple((float(x), float(y)) for x, y in rel)
    return dataclasses.replace(edge, curvature=dataclasses.replace(edge.curvature, params=params))
