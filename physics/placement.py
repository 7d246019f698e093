"""Pre-positioning: cloth patterns wrapped around the body segment hulls, from anchors and seams.

An anchored pattern is wrapped onto its anchor's hull: the anchor position lands on the feature
point moved radially onto that hull's ring, at the point's own height along the axis (also beyond
the hull's end: a waist-to-hip point lies above the leg hulls), the anchor's up-vector follows the
hull axis, and the pattern's across-direction (up turned a quarter clockwise) becomes arc length
round the ring in one fixed sense (increasing hull angle, so that the pattern's +z side faces out).
Each pattern sits ``clearance + layer * layer_gap`` metres outside its ring. Unanchored patterns
follow their seams (see ``place_garment``). The rings are first the paper's hulls; once every
pattern has its hull, the garment is wrapped again, on rings fitted to its girth round the legs
(``physics.rings``). ``place_outfit`` then keeps each layer outside the ones below it. Lengths are
in metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from kb.anatomy import FEATURE_POINTS_ON_SEGMENT
from kb.errors import InputError
from kb.pattern import GarmentFile, Panel, euler_xyz
from physics.body import Body
from physics.hull import SegmentHull
from physics.meshing import GarmentMesh, mesh_garment
from physics.rings import Rings, girth, girths
from physics.sdf import SDF

PUSH_ITERATIONS = 10
"""Steps along the SDF gradient that move vertices out of the body (or over a lower layer)."""

NEIGHBOURS = 8
"""Lower-layer vertices that each vertex is kept outside of (the nearest within reach)."""


@dataclass
class PlacedGarment:
    """A pre-positioned garment: its mesh, world ``positions`` (n, 3, metres) of the mesh vertices,
    per panel the ``hull`` it was wrapped on and its ``layer``, and per hull its patterns lie on the
    garment's ``girth`` round it at each of the hull's profile heights (m, ``physics.rings.girth``)."""

    mesh: GarmentMesh
    positions: np.ndarray
    hull: dict[str, str]
    layer: dict[str, int]
    girth: dict[str, np.ndarray]

    def panel_positions(self, panel: str) -> np.ndarray:
        """World positions (metres) of one panel's mesh vertices."""
        start = self.mesh.offsets[panel]
        return self.positions[start:start + len(self.mesh.panels[panel].vertices2d)]


@dataclass(frozen=True)
class _Wrap:
    """How a pattern lies on a hull's rings: panel point ``origin`` (2D) goes to height ``t`` and the
    share ``phase`` of the ring's girth from the front; ``up`` (2D unit) follows the axis; ``sense``
    +1 maps the across direction to increasing angle, -1 to decreasing."""

    hull: SegmentHull
    offset: float
    origin: np.ndarray
    up: np.ndarray
    sense: float
    t: float
    phase: float

    def across(self) -> np.ndarray:
        return np.array([self.up[1], -self.up[0]])

    def points(self, rings: Rings, uv: np.ndarray) -> np.ndarray:
        """World points (N, 3) of panel points ``uv`` (N, 2)."""
        rel = uv - self.origin
        t = self.t + rel @ self.up
        arc = self.phase * rings.length(self.hull, self.offset, t) + self.sense * (rel @ self.across())
        return rings.points(self.hull, self.offset, t, arc)


def place_garment(gf: GarmentFile, body: Body, hulls: dict[str, SegmentHull],
                  layers: dict[str, int] | None = None, clearance: float = 0.02,
                  layer_gap: float = 0.01, edge_length: float = 0.01,
                  sdf: SDF | None = None) -> PlacedGarment:
    """Pre-position every pattern of ``gf`` around ``body`` (metres).

    ``layers`` maps panel names to layer numbers (default 0); a pattern of layer L lies
    ``clearance + L * layer_gap`` outside its hull. Anchored patterns are wrapped onto their anchor's
    hull (see the module docstring). Then, repeatedly, the unplaced pattern with the most seam
    vertices sewn to placed patterns is wrapped where those seams fit best. Its up-vector and the
    sense of the wrap come from its own GarmentCode placement (the hull axis in its frame; the
    sense that keeps its outer side outside); on each hull the axial offset and the angular offset
    are the least-squares fit of its seam vertices to their partners. A fit's residual is the
    median squared seam gap (robust to seams that a cylinder cannot close, such as shoulders) plus
    the mean squared overhang of the outline beyond the hull's ends. The best fit wins among the
    hulls its partners lie on, so a back goes opposite its front and a sleeve half next to its
    partner; a pattern whose extent along the axis would lie mostly beyond those hulls' ends (a
    collar above the torso) takes the best of the other hulls it mostly lies within (the neck),
    else the best of all. All this is done on the paper's hulls, then once more, each pattern on the
    hull it got, on rings fitted to the garment's girth round the legs (``physics.rings``).

    Finally every vertex closer to the body than ``clearance / 2`` (by the body's SDF; ``sdf`` is
    built with 1 cm spacing when not given) is pushed out along the SDF gradient, so that no pattern
    vertex is inside the body.
    """
    layers = layers or {}
    mesh = mesh_garment(gf, edge_length)
    sdf = sdf or SDF.from_mesh(body.mesh, 0.01)
    offset = {p: clearance + layers.get(p, 0) * layer_gap for p in gf.panels}
    wraps, positions = _wrap(gf, mesh, body, hulls, offset, Rings())
    around = _girth_per_hull(gf, wraps, hulls)
    fitted = girths(around)
    if fitted:  # some pattern lies on a leg
        wraps, positions = _wrap(gf, mesh, body, hulls, offset, Rings(fitted), {n: w.hull.name for n, w in wraps.items()})
        around = _girth_per_hull(gf, wraps, hulls)
    push_out(positions, sdf, clearance / 2)
    return PlacedGarment(mesh, positions, {n: w.hull.name for n, w in wraps.items()},
                         {n: layers.get(n, 0) for n in gf.panels}, around)


def _wrap(gf: GarmentFile, mesh: GarmentMesh, body: Body, hulls: dict[str, SegmentHull],
          offset: dict[str, float], rings: Rings,
          on: dict[str, str] | None = None) -> tuple[dict[str, _Wrap], np.ndarray]:
    """Every pattern's wrap on ``rings`` (anchored ones first, then by seams; a pattern that ``on``
    names a hull for is fitted on that hull only), and the mesh's world positions (n, 3)."""
    wraps: dict[str, _Wrap] = {}
    for name, panel in gf.panels.items():
        if panel.anchor is not None:
            wraps[name] = _anchored(gf, panel, body, hulls, offset[name], rings)
    if not wraps:
        raise InputError(f"{gf.path}: no pattern has an anchor, so the garment cannot be pre-positioned")
    positions = np.zeros((len(mesh.vertices2d), 3))
    for name in wraps:
        positions[_ids(mesh, name)] = wraps[name].points(rings, mesh.panels[name].vertices2d)
    while len(wraps) < len(gf.panels):
        name, pairs = _next_pattern(mesh, wraps, gf)
        own = pairs[:, 0] - mesh.offsets[name]
        partner_hulls = {wraps[p].hull.name for p in mesh.panel_of_vertex[pairs[:, 1]]}
        candidates = {on[name]: hulls[on[name]]} if on else hulls
        wraps[name] = _fit(gf.panels[name], mesh.panels[name].vertices2d[own], positions[pairs[:, 1]],
                           candidates, partner_hulls, offset[name], rings)
        positions[_ids(mesh, name)] = wraps[name].points(rings, mesh.panels[name].vertices2d)
    return wraps, positions


def _girth_per_hull(gf: GarmentFile, wraps: dict[str, _Wrap], hulls: dict[str, SegmentHull]) -> dict[str, np.ndarray]:
    """Per hull, the garment's girth round it (``physics.rings.girth``) from its wrapped patterns' outlines
    as (heights along the axis, positions across), metres."""
    outlines: dict[str, list] = {}
    for name, w in wraps.items():
        rel = gf.panels[name].outline() - w.origin
        outlines.setdefault(w.hull.name, []).append((w.t + rel @ w.up, rel @ w.across()))
    return {h: girth(o, hulls[h]) for h, o in outlines.items()}


def place_outfit(garments: dict[str, GarmentFile], body: Body, hulls: dict[str, SegmentHull],
                 layers: dict[tuple[str, str], int] | None = None, clearance: float = 0.02,
                 layer_gap: float = 0.01, edge_length: float = 0.01,
                 sdf: SDF | None = None) -> dict[str, PlacedGarment]:
    """Pre-position several garments (``place_garment`` each) with ``layers`` keyed by
    (garment, panel), then keep every layer outside the layers below it: a vertex of layer L within
    ``clearance + 2 * layer_gap`` metres of vertices of lower layers is pushed out along the body's
    SDF gradient until it is ``layer_gap`` farther from the body than each of the nearest of them."""
    layers = layers or {}
    sdf = sdf or SDF.from_mesh(body.mesh, 0.01)
    placed = {name: place_garment(gf, body, hulls, {p: layers.get((name, p), 0) for p in gf.panels},
                                  clearance, layer_gap, edge_length, sdf)
              for name, gf in garments.items()}
    points = np.concatenate([pg.positions for pg in placed.values()])
    layer = np.concatenate([[pg.layer[p] for p in pg.mesh.panel_of_vertex] for pg in placed.values()])
    for level in np.unique(layer)[1:]:
        below, upper = np.nonzero(layer < level)[0], np.nonzero(layer == level)[0]
        points[upper] = push_over(points[upper], points[below], sdf, layer_gap, clearance + 2 * layer_gap)
    start = 0
    for pg in placed.values():
        pg.positions = points[start:start + len(pg.positions)]
        start += len(pg.positions)
    return placed


def push_over(points: np.ndarray, lower: np.ndarray, sdf: SDF, gap: float, reach: float) -> np.ndarray:
    """Points (N, 3) moved out along the SDF gradient until each is ``gap`` (m) farther from the
    body than the ``NEIGHBOURS`` nearest ``lower`` points within ``reach`` (m)."""
    points, tree, floor = points.copy(), cKDTree(lower), sdf.distance(lower)
    for _ in range(PUSH_ITERATIONS):
        dist, idx = tree.query(points, k=NEIGHBOURS, distance_upper_bound=reach)
        near = np.isfinite(dist)
        need = np.where(near, floor[np.minimum(idx, len(lower) - 1)], -np.inf).max(axis=1) + gap
        d = sdf.distance(points)
        short = np.nonzero(d < need - 1e-4)[0]
        if short.size == 0:
            break
        points[short] += (need[short] - d[short])[:, None] * sdf.gradient(points[short])
    return points


def push_out(points: np.ndarray, sdf: SDF, margin: float) -> None:
    """Move points (N, 3, in place) with signed distance below ``margin`` (m) out along the gradient."""
    for _ in range(PUSH_ITERATIONS):
        d = sdf.distance(points)
        close = np.nonzero(d < margin)[0]
        if close.size == 0:
            return
        points[close] += (margin - d[close] + 1e-4)[:, None] * sdf.gradient(points[close])


def outer_sense(panel: Panel, hull: SegmentHull) -> float:
    """+1 if the +z side of ``panel`` faces away from the axis of ``hull`` in its GarmentCode
    placement, else -1 (the pattern is seen from inside, as GarmentCode places back patterns)."""
    rel = panel.to_world(panel.vertices.mean(axis=0)[None])[0] - hull.origin
    return 1.0 if euler_xyz(panel.rotation)[:, 2] @ (rel - (rel @ hull.axis) * hull.axis) >= 0 else -1.0


def _ids(mesh: GarmentMesh, panel: str) -> slice:
    start = mesh.offsets[panel]
    return slice(start, start + len(mesh.panels[panel].vertices2d))


def _anchored(gf: GarmentFile, panel: Panel, body: Body, hulls: dict[str, SegmentHull], offset: float,
              rings: Rings) -> _Wrap:
    a = panel.anchor
    where = f"{gf.path}: pattern {panel.name!r}: anchor"
    if a.segment not in hulls:
        raise InputError(f"{where} names unknown hull {a.segment!r}")
    if a.feature_point not in FEATURE_POINTS_ON_SEGMENT[a.segment]:
        raise InputError(f"{where}: feature point {a.feature_point!r} is not on hull {a.segment!r}")
    up = np.asarray(a.up, dtype=np.float64)
    if not np.linalg.norm(up) > 0:
        raise InputError(f"{where} has a zero up-vector")
    hull = hulls[a.segment]
    t, angle, _ = hull.to_cylindrical(body.feature_points[a.feature_point][None])  # not clamped to the hull
    phase = rings.arc(hull, offset, t, angle) / rings.length(hull, offset, t)
    return _Wrap(hull, offset, np.asarray(a.position, dtype=np.float64), up / np.linalg.norm(up), 1.0,
                 float(t[0]), float(phase[0]))


def _next_pattern(mesh: GarmentMesh, wraps: dict[str, _Wrap], gf: GarmentFile) -> tuple[str, np.ndarray]:
    """The unplaced pattern with the most seam vertices sewn to placed ones, and those pairs
    (k, 2): its own vertex id, the placed partner's vertex id."""
    placed = np.isin(mesh.panel_of_vertex, list(wraps))
    best, best_pairs = None, np.zeros((0, 2), np.int64)
    for name in gf.panels:
        if name in wraps:
            continue
        own = mesh.panel_of_vertex == name
        pairs = np.concatenate([mesh.seam_pairs[own[mesh.seam_pairs[:, 0]] & placed[mesh.seam_pairs[:, 1]]],
                                mesh.seam_pairs[own[mesh.seam_pairs[:, 1]] & placed[mesh.seam_pairs[:, 0]]][:, ::-1]])
        if len(pairs) > len(best_pairs):
            best, best_pairs = name, pairs
    if best is None:
        rest = sorted(set(gf.panels) - set(wraps))
        raise InputError(f"{gf.path}: pattern {rest[0]!r} has no anchor and no seam to an anchored pattern")
    return best, best_pairs


def _fit(panel: Panel, uv: np.ndarray, partners: np.ndarray, hulls: dict[str, SegmentHull],
         partner_hulls: set[str], offset: float, rings: Rings) -> _Wrap:
    """The wrap of ``panel`` that brings its seam points ``uv`` (k, 2) closest to ``partners``
    (k, 3), preferring ``partner_hulls`` (see ``place_garment``)."""
    rotation = euler_xyz(panel.rotation)
    outline = panel.outline()
    fits = []
    for hull in hulls.values():
        up = (rotation.T @ hull.axis)[:2]
        up = up / np.linalg.norm(up) if np.linalg.norm(up) > 1e-6 else np.array([0.0, 1.0])
        sense = outer_sense(panel, hull)
        across = np.array([up[1], -up[0]])
        t, angle, _ = hull.to_cylindrical(partners)
        phase = (rings.arc(hull, offset, t, angle) - sense * (uv @ across)) / rings.length(hull, offset, t)
        wrap = _Wrap(hull, offset, np.zeros(2), up, sense, float(np.mean(t - uv @ up)),
                     float(np.angle(np.exp(2j * np.pi * phase).mean()) / (2 * np.pi)))
        along = wrap.t + outline @ up
        overlap = min(along.max(), hull.length) - max(along.min(), 0.0)
        within = overlap >= 0.5 * np.ptp(along)
        beyond = np.maximum(0.0, np.maximum(-along, along - hull.length))
        error = float(np.median(np.sum((wrap.points(rings, uv) - partners) ** 2, axis=1))
                      + np.mean(beyond ** 2))
        fits.append((not (within and hull.name in partner_hulls), not within, error, wrap))
    return min(fits, key=lambda f: f[:3])[3]
