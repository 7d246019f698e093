"""The paper's scenarios end to end: each library outfit of Figs. 4-8 dressed, checked and pictured.

``run_scenarios`` dresses every scenario (``seamantic.dress``) into ``out/<name>/``; ``layer_order``
measures whether one garment (or pattern) lies outside another where they overlap, by the body's
signed distance; ``contact_sheet_png`` tiles the drape pictures like the paper's figures.
Lengths are in metres unless a name says otherwise.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from kb.errors import InputError
from physics.meshing import GarmentMesh, mesh_garment
from physics.render import contact_sheet
from seamantic.dress import DressResult, body_scene, dressed_garments, load_outfit
from seamantic.dress import dress as dress_outfit
from seamantic.pipeline import DRESS_BODY

SCENARIOS: dict[str, str] = {
    "fig4": "Fig. 4: the shirt dressed after the trousers, over them",
    "fig5": "Fig. 5: only the order reversed, the shirt tucked into the trousers",
    "fig6": "Fig. 6: shirt, trousers, pullover; the shirt's collar over the pullover",
    "fig7": "Fig. 7: the simple dress back to front (front anchor on the right hip)",
    "sleeves": "jacket with its sleeve anchors swapped left and right",
    "fig8": "Fig. 8: as Fig. 4, the order reversed during the drape",
}
"""Library outfit name -> one-line caption (the paper's figure)."""

EDGE_LENGTH = 0.03
"""Triangle side (m) of the demo's and the tests' coarse meshes."""
PICTURE_EDGE_LENGTH = 0.015
"""Triangle side (m) for pictures."""
MAX_STEPS = 90
"""Drape steps (1/60 s each) per scenario; a scenario whose order switches gets them after the switch."""


def run_scenarios(out: Path, semantic: bool = True, edge_length: float = EDGE_LENGTH, max_steps: int = MAX_STEPS,
                  names: Iterable[str] = SCENARIOS, self_collision: bool = True, edge_contacts: str = "garments",
                  metrics_every: int = 1, progress: Callable[[str, int, dict], None] | None = None,
                  workers: int = 1, reproducible: bool = False) -> dict[str, DressResult]:
    """Dress each of ``names`` (keys of ``SCENARIOS``) into ``out/<name>/`` and return its result.

    ``semantic`` switches the semantic layering pass; ``self_collision`` the solver's cloth contacts
    and ``edge_contacts`` which edges they check edge to edge (``seamantic.dress.dress``). A scenario whose order
    switches (Fig. 8) switches at its outfit's step or after ``max_steps``, whichever comes first, and
    then drapes ``max_steps`` more.
    ``progress(name, step, frame)`` sees every recorded frame. ``workers`` > 1 dresses that many
    scenarios at a time, each in a process of its own (a coarse drape's kernels are too short to keep
    two cores busy); ``progress`` then sees a scenario's frames once it is done, and the scenarios
    that switch order, which drape twice as long, start first. ``reproducible`` drapes on one CPU
    thread with IEEE arithmetic, the same bit for bit on every run (``physics.cloth.init``).
    """
    names = list(names)
    for name in names:
        if name not in SCENARIOS:
            raise InputError(f"unknown scenario {name!r} (one of {', '.join(SCENARIOS)})")
    settings = dict(semantic=semantic, edge_length=edge_length, max_steps=max_steps, self_collision=self_collision,
                    edge_contacts=edge_contacts, metrics_every=metrics_every, reproducible=reproducible)
    if workers <= 1:
        return {name: _dress_scenario(name, Path(out) / name, settings, progress) for name in names}
    longest_first = sorted(names, key=lambda n: load_outfit(n).switch is None)
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {n: pool.submit(_dress_scenario, n, Path(out) / n, settings) for n in longest_first}
        try:
            results = {name: futures[name].result() for name in names}
        except BaseException:
            pool.shutdown(cancel_futures=True)
            raise
    for name, result in results.items():
        for frame in result.frames if progress is not None else ():
            progress(name, frame["step"], frame)
    return results


def _dress_scenario(name: str, out: Path, settings: dict,
                    progress: Callable[[str, int, dict], None] | None = None) -> DressResult:
    """One scenario dressed as ``run_scenarios`` does it (``settings``: its keyword arguments)."""
    switch = load_outfit(name).switch
    steps = settings["max_steps"]
    at = None if switch is None else min(switch.at_step, steps)
    report = None if progress is None else (lambda step, frame: progress(name, step, frame))
    return dress_outfit(name, out=out, **{**settings, "max_steps": steps + (at or 0)}, switch_at=at, progress=report)


def garment_mesh(scenario: str, garment: str, edge_length: float) -> GarmentMesh:
    """A scenario garment's cloth mesh as ``dress`` meshes it: its faces and each vertex's panel
    follow the order of ``DressResult.positions[garment]`` (graded to the scenario's body)."""
    outfit = load_outfit(scenario)
    return mesh_garment(dressed_garments(outfit, outfit.body or DRESS_BODY)[0][garment], edge_length)


@dataclass
class Overlap:
    """Where an outer selection overlaps an inner one: the number of outer vertices with inner
    cloth within the radius, the share (%) of them farther from the body than the closest inner
    point, and the mean of (outer − inner) body distance over them, mm."""

    vertices: int
    in_order_pct: float
    mean_gap_mm: float


def layer_order(result: DressResult, scenario: str, outer: Iterable[str], inner: Iterable[str],
                edge_length: float, radius: float) -> Overlap:
    """How ``outer`` lies over ``inner`` in a draped scenario. Selections name garments
    (``"shirt"``) or patterns (``"shirt/collar"``); a garment selection holds all of its patterns
    but those named elsewhere in the same call. An outer vertex overlaps when the inner surface is
    within ``radius`` m; its gap is the body's signed distance at it minus that at the closest
    inner surface point."""
    outer, inner = list(outer), list(inner)
    named = {s for s in outer + inner if "/" in s}
    points = np.concatenate([x for x, _ in _select(result, scenario, outer, named, edge_length)])
    corners = np.concatenate([x[f] for x, f in _select(result, scenario, inner, named, edge_length)])
    centres = cKDTree(corners.mean(axis=1))
    reach = float(np.linalg.norm(corners - corners.mean(axis=1, keepdims=True), axis=2).max())
    near = centres.query_ball_point(points, radius + reach)
    rows = np.repeat(np.arange(len(points)), [len(n) for n in near])
    if len(rows) == 0:
        return Overlap(0, 0.0, 0.0)
    cand = np.concatenate(near).astype(np.int64)
    closest = trimesh.triangles.closest_point(corners[cand], points[rows])
    dist = np.linalg.norm(closest - points[rows], axis=1)
    order = np.lexsort((dist, rows))
    first = order[np.r_[True, rows[order][1:] != rows[order][:-1]]]
    first = first[dist[first] <= radius]
    if len(first) == 0:
        return Overlap(0, 0.0, 0.0)
    sdf = body_scene(result.body)[2]
    gap = sdf.distance(points[rows[first]]) - sdf.distance(closest[first])
    return Overlap(len(first), float(100.0 * np.mean(gap > 0)), float(1000.0 * gap.mean()))


def _select(result: DressResult, scenario: str, selection: list[str], named: set[str],
            edge_length: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """(positions, faces) of each selected garment or pattern; faces index the positions and lie
    wholly within the selection."""
    parts = []
    for item in selection:
        garment, _, panel = item.partition("/")
        mesh = garment_mesh(scenario, garment, edge_length)
        x = result.positions[garment]
        if panel:
            keep = mesh.panel_of_vertex == panel
        else:
            keep = ~np.isin([f"{garment}/{p}" for p in mesh.panel_of_vertex], list(named))
        index = np.full(len(x), -1)
        index[keep] = np.arange(np.count_nonzero(keep))
        faces = mesh.faces[keep[mesh.faces].all(axis=1)]
        parts.append((x[keep], index[faces]))
    return parts


def caption(name: str, result: DressResult) -> str:
    """A tile's caption: the scenario, its figure, and its key numbers."""
    return (f"{name} - {SCENARIOS[name]} | layer violation {result.extra['layer_violation_pct']:.2f} %, "
            f"{result.extra['cloth_intersections']} cloth intersections, "
            f"{result.penetrating_vertices_pct:.2f} % in the body, {result.steps} steps")


def contact_sheet_png(results: dict[str, DressResult], path: Path, columns: int = 2) -> Path:
    """One PNG of all scenarios like the paper's figures: each tile is a scenario's ``drape.png``
    (written by ``run_scenarios``), captioned by ``caption``."""
    tiles = []
    for name, result in results.items():
        picture = next((p for p in result.files if p.name == "drape.png"), None)
        if picture is None:
            raise InputError(f"{name}: no drape.png; dress the scenarios with an output folder")
        tiles.append((caption(name, result), picture))
    return contact_sheet(tiles, path, columns)
