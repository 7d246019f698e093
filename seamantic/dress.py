"""Dressing (the paper's end positioning): pre-position an outfit with the reasoner's layers, drape
it with the cloth solver, and write meshes, metrics and a picture.

The layers come from ``reasoning`` (the dressing-order rules over an in-memory store holding the
outfit), the geometry from ``physics``. One cloth model holds every garment: a vertex carries its
garment id and its pattern's layer, its rest shape is the flat 2D pattern. Lengths are in metres.
"""

from __future__ import annotations

import dataclasses
import json
import math
import shutil
import tempfile
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from kb.errors import InputError
from kb.outfit import Outfit
from kb.pattern import GarmentFile
from physics.body import Body, body_from_spec
from physics.cloth import ClothModel, ClothSolver, ClothState, init
from physics.cloth import material as cloth_material
from physics.ease import Tight, tight_layers
from physics.export import PALETTE, export_garments
from physics.grading import grade_factors, grade_garment
from physics.hull import SegmentHull, segment_hulls
from physics.intersections import cloth_intersections, layer_violation_pct
from physics.layering import SemanticLayering
from physics.metrics import edges_through_body, has_nan, kinetic_energy, penetration_percent, seam_gap_p95
from physics.placement import PlacedGarment, place_outfit
from physics.refine import pattern_map, refine, thinned
from physics.render import BODY_COLOUR, render_views
from physics.sdf import SDF
from physics.untangle import Untangling
from seamantic.pipeline import DEFAULT_BODY, DRESS_BODY, Layers, load_outfit, lying_on, outfit_layers, with_anchors

GRAVITY = (0.0, -9.81, 0.0)
"""m/s², switched on once the seams are sewn."""
SETTLE_DAMPING = 24.0
"""1/s: the velocities' decay rate once the fall is over, of the meshes a coarse start hands over to and
of drapes finer than ``COARSE_EDGE_LENGTH`` without one (from ``COARSE_SETTLE`` steps after the sewing,
where a coarse start hands over): a drape seeks the rest state, not the way there, and at the fabrics'
own 4/s the hanging parts of Fig. 4 at 1 cm (trouser legs, the shirt's hem) took some 60 steps more to
be still (README, Dressing). Coarser drapes keep the fabric's: from the sewing on, it left Fig. 8's
garments crossed at the waist after their order reversed in 4 of 16 runs, none of 24 before."""
SDF_SPACING = 0.01
"""Grid spacing of the body's signed distance field, metres."""

LIMB_RADIUS = 0.03
"""The smallest body radius that a coarse cloth mesh must wrap without cutting into it, metres."""
LAYERING_EVERY = 2
"""Substeps between runs of the semantic layering pass (twice that while it finds the layering clean): on
every 2nd, Fig. 6 at 3 cm ended with no crossing in 25 of 28 runs and never crossed at the waistband,
against 4 of 6 on every 4th (README, Semantic layering and Scenario reliability), for some 20 % more time
per drape."""

UNTANGLE_EVERY = 10
"""Substeps between the looks for crossings between layers that the contacts then pull back through
(``physics.untangle``): each look costs about as much as the layering pass's feature search."""

COARSE_EDGE_LENGTH = 0.03
"""Metres: a drape at a shorter edge length starts at this one, and carries on from it on the finer
meshes (``physics.refine``)."""
COARSE_SETTLE = 15
"""Steps that a coarse start drapes under gravity once the seams are sewn, before the fine meshes take
over: the fall is over by then (Fig. 4 at 3 cm: 0.7 mJ of kinetic energy after 10, 0.3 after 20)."""

Metric = Callable[[ClothModel, np.ndarray], dict[str, float]]
"""A drape metric: named values of the model at positions (n, 3, metres)."""


@dataclass
class DressResult:
    """A drape: how the run ended (``steps``, ``stopped_by``, simulated ``seconds``, ``wall_s``),
    the final quality (penetrating vertices %, seam gap p95 in mm, NaN, cloth edges through the
    body, and the values of the extra metrics in ``extra``), the ``frames`` (one dict per recorded
    step), the final ``positions`` (n, 3, metres) and ``layers`` per garment, the ``grade`` factors
    the patterns were scaled by (``length``, and ``girth`` per ``garment/pattern``; None when not
    graded), the step the outfit's order ``switched_at`` (None: it did not), the places where a
    garment had too little girth over the one under it for the cloth's thickness (``tight``, see
    ``physics.ease``; found at the pre-positioning), the ``stages`` (one dict per mesh resolution the
    drape ran at: ``edge_length`` m, ``vertices``, its ``first_step`` and ``last_step``, and the
    ``damping`` (1/s) at its end), and the files written."""

    outfit: str
    body: str
    steps: int
    stopped_by: str
    seconds: float
    wall_s: float
    penetrating_vertices_pct: float
    seam_gap_p95_mm: float
    nan: bool
    edges_through_body: int
    extra: dict[str, float]
    frames: list[dict]
    positions: dict[str, np.ndarray]
    layers: dict[str, np.ndarray]
    grade: dict | None = None
    switched_at: int | None = None
    tight: list[Tight] = field(default_factory=list)
    stages: list[dict] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)

    def summary(self) -> dict:
        """The final numbers, as ``seamantic dress --json`` prints them."""
        keys = ("outfit", "body", "steps", "stopped_by", "seconds", "wall_s", "penetrating_vertices_pct",
                "seam_gap_p95_mm", "nan", "edges_through_body", "grade", "switched_at", "stages")
        return {**{k: getattr(self, k) for k in keys}, **self.extra,
                "tight_layers": [str(t) for t in self.tight], "files": [str(p) for p in self.files]}


def layering_metrics(model: ClothModel, positions: np.ndarray) -> dict[str, float]:
    """Wrongly layered vertices (%, ``physics.intersections.layer_violation_pct`` within the
    layering pass's radius) and intersecting triangle pairs between garments."""
    radius = 2.5 * model.thickness
    return {"layer_violation_pct": layer_violation_pct(positions, model.triangles, model.layers(), model.sdf,
                                                       radius, model.thickness, model.seam_partner),
            "cloth_intersections": cloth_intersections(positions, model.triangles, model.garment_id)}


def thickness(edge_length: float) -> float:
    """Cloth thickness (m) kept from the body and between layers: 3 mm, or more on coarse meshes,
    so that an edge of ``edge_length`` m round a limb of radius ``LIMB_RADIUS`` keeps out of it:
    1.5 times the edge's sagitta ``edge_length² / (8 r)``."""
    return max(0.003, 1.5 * edge_length**2 / (8 * LIMB_RADIUS))


@lru_cache(maxsize=4)
def body_scene(spec: str) -> tuple[Body, dict[str, SegmentHull], SDF]:
    """A body (``mannequin:<preset>`` or an .obj file), its segment hulls and its SDF (1 cm)."""
    body = body_from_spec(spec)
    return body, segment_hulls(body), SDF.from_mesh(body.mesh, SDF_SPACING)


@dataclass
class _Cloth:
    """All placed garments as one cloth: ``vertices`` (n, 3), ``rest`` (n, 2, the flat patterns),
    ``triangles``, ``seam_pairs``, ``garment_id`` per vertex (index into ``names``), and the
    (garment, panel) of each vertex."""

    names: list[str]
    vertices: np.ndarray
    rest: np.ndarray
    triangles: np.ndarray
    seam_pairs: np.ndarray
    garment_id: np.ndarray
    patterns: list[tuple[str, str]]

    @classmethod
    def of(cls, placed: dict[str, PlacedGarment]) -> "_Cloth":
        parts, start = [], 0
        for gid, (name, pg) in enumerate(placed.items()):
            m = pg.mesh
            parts.append((pg.positions, m.vertices2d, m.faces + start, m.seam_pairs + start,
                          np.full(len(m.vertices2d), gid), [(name, p) for p in m.panel_of_vertex]))
            start += len(m.vertices2d)
        x, rest, tri, seams, gid, patterns = zip(*parts)
        return cls(list(placed), np.concatenate(x), np.concatenate(rest), np.concatenate(tri),
                   np.concatenate(seams), np.concatenate(gid), [p for ps in patterns for p in ps])

    def layer(self, layers: Layers) -> np.ndarray:
        """Per-vertex layer numbers from pattern layers."""
        return np.array([layers.get(p, 0) for p in self.patterns], dtype=np.int32)


def dressed_garments(outfit: Outfit, spec: str, grade: bool = True) -> tuple[dict[str, GarmentFile], dict | None]:
    """The outfit's garments as ``dress`` meshes them on the body ``spec``: with anchors (see
    ``with_anchors``) and, with ``grade``, graded from GarmentCode's mean body (``DEFAULT_BODY``) to
    it, each pattern for the hull it lies on there (``physics.grading``); and the grade factors
    (``length``, ``girth`` per ``garment/pattern``; None without ``grade``)."""
    garments = {name: with_anchors(gf) for name, gf in outfit.garments.items()}
    if not grade:
        return garments, None
    person, hulls, _ = body_scene(spec)
    factors = grade_factors(person, body_from_spec(DEFAULT_BODY))
    graded: dict = {"length": factors.length, "girth": {}}
    for name, gf in garments.items():
        garments[name], girth = grade_garment(gf, factors, lying_on(gf), hulls)
        graded["girth"].update({f"{name}/{panel}": f for panel, f in girth.items()})
    return garments, graded


def _switch_layers(model: ClothModel, solver: ClothSolver, layer: np.ndarray, semantic: bool) -> None:
    """The dressing order changed: new layers; with ``semantic`` the contacts between layers also take
    their side from them (the sides the cloth had are the old order's), and the layering pass moves
    the cloth at most half a thickness per run, for the contacts to follow."""
    model.set_layer(layer)
    if semantic and solver.hash is not None:
        solver.hash.layered = "all"
        for check in solver.post_collision_passes:
            if isinstance(check, SemanticLayering):
                check.max_move = 0.5 * model.thickness


@dataclass
class _Stage:
    """One resolution of a drape: the placed garments meshed at ``edge_length`` m, as one cloth, with
    its model, solver and state."""

    edge_length: float
    placed: dict[str, PlacedGarment]
    cloth: _Cloth
    model: ClothModel
    solver: ClothSolver
    state: ClothState

    def refined(self, placed: dict[str, PlacedGarment]) -> tuple[np.ndarray, np.ndarray]:
        """This stage's positions and velocities (n, 3) carried onto the vertices of ``placed``, the
        same garments meshed anew (``physics.refine``)."""
        x, v, parts, start = self.state.positions(), self.state.velocities(), [], 0
        for name, pg in self.placed.items():
            ids, weights = pattern_map(pg.mesh, placed[name].mesh)
            parts.append((refine(x[start:], ids, weights), refine(v[start:], ids, weights)))
            start += len(pg.positions)
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    def summary(self, first_step: int) -> dict:
        """The stage's edge length (m), vertices, steps and damping at its end (1/s), as
        ``DressResult.stages`` lists them."""
        return {"edge_length": self.edge_length, "vertices": self.model.n, "first_step": first_step,
                "last_step": self.solver.steps, "damping": self.solver.damping}


def dress(outfit_or_garment: str, body: str | None = None, out: Path | None = None,
          edge_length: float = 0.01, material: str = "cotton", max_steps: int = 400,
          semantic: bool = True, arch: str = "cpu", reproducible: bool = False,
          progress: Callable[[int, dict], None] | None = None, substeps: int = 40, iterations: int = 2,
          self_collision: bool = True, layering_every: int = LAYERING_EVERY,
          edge_contacts: str = "garments", metrics: Sequence[Metric] = (layering_metrics,),
          metrics_every: int = 1, grade: bool = True, switch_at: int | None = None,
          coarse_edge_length: float | None = COARSE_EDGE_LENGTH) -> DressResult:
    """Dress a body with an outfit (see ``load_outfit``) and drape it until static or ``max_steps``.

    The body is ``body`` (``mannequin:S|M|XL|mean|mean_apart`` or an .obj file), else the outfit's,
    else ``mannequin:M``. With ``grade`` the patterns, drafted for GarmentCode's mean body, are first
    graded to the body (``dressed_garments``). Garments are meshed at ``edge_length`` metres,
    pre-positioned with the reasoner's pattern layers and simulated with ``substeps`` × ``iterations``
    per step of 1/60 s, on Taichi's ``arch`` (``reproducible``: one CPU thread, IEEE arithmetic, the
    same result bit for bit on every run; see ``physics.cloth.init``).
    Where ``coarse_edge_length`` (m; None: never) is longer than ``edge_length``, the drape starts on
    meshes of that edge length: the seams close and the cloth falls there, on a ninth of the vertices
    of 1 cm meshes at 3 cm, and ``COARSE_SETTLE`` steps after the seams are sewn the drape carries on,
    step count and clock going on, on the ``edge_length`` meshes (``physics.refine``), which then
    settle their detail, at ``SETTLE_DAMPING`` (so do meshes finer than ``COARSE_EDGE_LENGTH`` without
    a coarse start, from ``COARSE_SETTLE`` steps after the sewing), until an order switch. ``stages``
    in the result says which steps ran at which edge length, and the damping at each one's end.
    ``semantic`` adds the semantic layering pass (every ``layering_every``-th substep, half as often
    while it finds the layering clean), and the cloth contacts between layers that do not interleave
    there (``ClothModel.layer_span``) take their sides from the layers (``SpatialHash.layered``), and
    every ``UNTANGLE_EVERY`` substeps the crossings between layers are marked for the contacts to pull
    back through (``physics.untangle``).
    ``edge_contacts``: which edges the cloth contacts check edge to edge (``SpatialHash``'s ``edge_edge``:
    ``"garments"``, the outlines and the crossings of different garments' panel insides; ``"outline"`` leaves the
    crossings out, some 10 % faster where garments overlap little). An outfit's ``switch``
    recomputes the layers for its new garment order at its step, or at step ``switch_at``. Every
    ``metrics_every`` steps (and at the end) a frame is recorded: kinetic energy (J), penetrating
    vertices (%), seam gap p95 (mm), NaN and each of ``metrics``; ``progress(step, frame)`` sees
    each one. With ``out`` the draped garments (``<garment>.obj|.ply|.glb``), ``metrics.json`` and
    ``drape.png`` are written there at the end, all at once (an existing folder is replaced).
    """
    if not edge_length > 0:
        raise InputError(f"edge length must be positive, got {edge_length} m")
    if max_steps < 1:
        raise InputError(f"the step limit must be at least 1, got {max_steps}")
    if coarse_edge_length is not None and not coarse_edge_length > 0:
        raise InputError(f"the coarse edge length must be positive, got {coarse_edge_length} m")
    fabric = cloth_material(material)
    outfit = load_outfit(outfit_or_garment)
    if switch_at is not None and (outfit.switch is None or switch_at < 1):
        raise InputError(f"{outfit.path}: no order switch to move to step {switch_at}" if outfit.switch is None
                         else f"the switch step must be at least 1, got {switch_at}")
    spec = body or outfit.body or DRESS_BODY
    init(arch, reproducible)
    person, hulls, sdf = body_scene(spec)
    garments, graded = dressed_garments(outfit, spec, grade)
    layers = outfit_layers(outfit)
    after = None if outfit.switch is None else outfit_layers(  # checked before the run
        dataclasses.replace(outfit, dressed_after=outfit.switch.dressed_after, switch=None))
    switched_at = None
    layered = semantic and len({layers.get((g, p), 0) for g, gf in garments.items() for p in gf.panels}) > 1

    def stage(length: float, before: _Stage | None) -> _Stage:
        """The outfit meshed at ``length`` m: pre-positioned, or carried on from ``before``."""
        placed = place_outfit(garments, person, hulls, layers, edge_length=length, sdf=sdf)
        cloth = _Cloth.of(placed)
        x, v = (cloth.vertices, None) if before is None else before.refined(placed)
        if before is not None:  # the layers, stacked at the coarse thickness, in to the fine one
            reach = (1 + len(set(layers.values()))) * before.model.thickness
            x = thinned(x, sdf, before.model.thickness, thickness(length), reach)
        model = ClothModel(x, cloth.triangles, cloth.seam_pairs, cloth.garment_id, cloth.layer(layers), sdf,
                           material=fabric, rest=cloth.rest, thickness=thickness(length), name=outfit.path)
        passes = [SemanticLayering(model, every=layering_every, clean_every=2 * layering_every),
                  Untangling(model, every=UNTANGLE_EVERY)] if layered else []
        solver = ClothSolver(model, substeps=substeps, iterations=iterations, gravity=(0.0, 0.0, 0.0),
                             self_collision=self_collision, post_collision_passes=passes, edge_edge=edge_contacts)
        if layered and solver.hash is not None:  # the semantic contacts: layers order the garments kept apart
            solver.hash.layered = "apart"
        if before is not None:  # the same run goes on: its clock, step count, gravity and order
            solver.time, solver.steps, solver.gravity = before.solver.time, before.solver.steps, before.solver.gravity
            solver.damping = None if switched_at is not None else SETTLE_DAMPING
            if switched_at is not None:
                _switch_layers(model, solver, cloth.layer(after), layered)
        return _Stage(length, placed, cloth, model, solver, ClothState(model, x, v))

    def switch(st: _Stage) -> None:
        nonlocal switched_at
        _switch_layers(st.model, st.solver, st.cloth.layer(after), layered)
        st.solver.damping = None  # into the new order at the fabric's own
        switched_at = st.solver.steps

    def settle(st: _Stage) -> None:
        if switched_at is None:
            st.solver.damping = SETTLE_DAMPING

    coarse = coarse_edge_length is not None and coarse_edge_length > edge_length and max_steps > 1
    current = stage(coarse_edge_length if coarse else edge_length, None)
    # sew without gravity until the seams are closed, then drape; the switch changes the layers
    sewn = math.ceil(current.solver.seam_ramp / current.solver.dt)
    events = [(sewn, lambda st: setattr(st.solver, "gravity", GRAVITY))]
    if not coarse and edge_length < COARSE_EDGE_LENGTH:
        events.append((sewn + COARSE_SETTLE, settle))
    if outfit.switch is not None:
        events.append((outfit.switch.at_step if switch_at is None else switch_at, switch))
    events = sorted((e for e in events if e[0] < max_steps), key=lambda e: e[0])
    ends = [(coarse_edge_length, min(sewn + COARSE_SETTLE, max_steps - 1))] if coarse else []
    frames: list[dict] = []
    stages: list[dict] = []
    wall = 0.0

    def record(_: int, state: ClothState) -> None:
        step = current.solver.steps
        if step % metrics_every == 0:
            frames.append(_frame(current.model, state, step, metrics))
            if progress is not None:
                progress(step, frames[-1])

    for i, (length, end) in enumerate([*ends, (edge_length, max_steps)]):
        first = current.solver.steps
        if i:
            current = stage(length, current)
        solver, state = current.solver, current.state
        while events and events[0][0] < end:
            at, event = events.pop(0)
            if at > solver.steps:  # no static stop before an event: static_steps beyond the segment
                wall += solver.run(state, at - solver.steps, static_steps=at - solver.steps + 1, on_step=record).wall_s
            event(current)
        run = solver.run(state, end - solver.steps, on_step=record)
        wall += run.wall_s
        stages.append(current.summary(first))
    run.wall_s = wall
    model, cloth = current.model, current.cloth
    if not frames or frames[-1]["step"] != run.steps:
        frames.append(_frame(model, current.state, run.steps, metrics))
    x = current.state.positions()
    final = frames[-1]
    bad = has_nan(x)
    layer = model.layers()
    result = DressResult(
        outfit.name, spec, run.steps, run.stopped_by, run.seconds, run.wall_s,
        final["penetrating_vertices_pct"], final["seam_gap_p95_mm"], bad,
        -1 if bad else edges_through_body(x, model.edges, sdf, person.mesh),
        {k: v for k, v in final.items() if k not in _BASE}, frames,
        {name: x[cloth.garment_id == gid] for gid, name in enumerate(cloth.names)},
        {name: layer[cloth.garment_id == gid] for gid, name in enumerate(cloth.names)},
        graded, switched_at, tight_layers(current.placed, hulls, model.thickness), stages)
    if out is not None:
        result.files = _write(Path(out), result, model, x, cloth.names, person)
    return result


_BASE = ("step", "kinetic_energy_j", "penetrating_vertices_pct", "seam_gap_p95_mm", "nan")


def _frame(model: ClothModel, state: ClothState, step: int, metrics: Sequence[Metric]) -> dict:
    """One recorded step's metrics (see ``dress``); NaN positions give NaN values."""
    x = state.positions()
    if has_nan(x):
        return {"step": step, "kinetic_energy_j": float("nan"), "penetrating_vertices_pct": float("nan"),
                "seam_gap_p95_mm": float("nan"), "nan": True}
    frame = {"step": step, "kinetic_energy_j": kinetic_energy(state.velocities(), model.mass),
             "penetrating_vertices_pct": penetration_percent(x, model.sdf),
             "seam_gap_p95_mm": seam_gap_p95(x, model.seam_pairs), "nan": False}
    for metric in metrics:
        frame.update(metric(model, x))
    return frame


def _write(out: Path, result: DressResult, model: ClothModel, x: np.ndarray, names: list[str],
           person: Body) -> list[Path]:
    """Write meshes, ``metrics.json`` and ``drape.png`` into a temporary folder beside ``out``,
    then move it into place. Returns the final paths."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        layer = model.layers()
        written = export_garments(tmp, x, model.triangles, model.garment_id, layer, names=names)
        picture = [(person.vertices, person.faces, np.array(BODY_COLOUR)),
                   (x, model.triangles, PALETTE[layer % len(PALETTE)])]
        written.append(render_views(picture, tmp / "drape.png", title=f"{result.outfit} on {result.body}"))
        metrics = tmp / "metrics.json"
        final = {k: v for k, v in result.summary().items() if k != "files"}
        metrics.write_text(json.dumps({"final": final, "frames": result.frames}, indent=1))
        written.append(metrics)
        if out.exists():
            shutil.rmtree(out)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return [out / p.name for p in written]
