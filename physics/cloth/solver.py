"""XPBD cloth solver (small steps, Jacobi projection with mass splitting) on Taichi.

Per substep: predict under gravity and damping; ``iterations`` Jacobi sweeps over the distance
constraints (edges: stretch and shear; seams: rest length ramped from the initial gap to 0, then held
at 0, in sewing stages by layer within ``seam_ramp`` seconds) and the isometric bending constraints,
each sweep ending with the body projection (out of the SDF to ``thickness``) and a pass over the
cloth–cloth/self contacts found through the spatial hash (its candidate pairs found anew once a vertex has moved past their
slack; the edge–edge contacts in the last sweep only, with the friction); then the cloth edges' strain limited to the material's
``max_stretch``; then the edges' midpoints kept out of the body (an edge across a concave part, its
ends outside); then the seams projected once more on their own, without mass splitting, so that a seam
under load holds; then the ``post_collision_passes`` (the hook for the semantic layering); then Coulomb
friction against the body and the velocity update. Units: metres, seconds, kilograms.

Friction against the body limits a vertex's slide in a substep to ``friction`` times the sum of its
pushes out of the body in that substep (each sweep's, each correction's: the normal impulse its
contacts took), the sum at most the cloth's thickness. A waistband held up by its tension is pulled
into the body a little by each sweep and pushed out again; with the largest push alone it got one
sweep's friction, and a 1 cm drape carried on from a 3 cm one slid off the hips (README, Dressing).
Without the cap, cloth pushed out by millimetres while its seams closed stuck where it was, and two
GarmentCode patterns on the mean body ended with edges through it.

Sewing stages: the seams of the lowest layer close first, those of each layer over it a little later
(``STAGE_LAG``), as a body is dressed garment by garment, so that an outer sleeve closes round an inner
one already sewn, not through its closing seam (``ClothModel.seam_stages``). Each stage's ramp is
``seam_ramp / (1 + (stages - 1) STAGE_LAG)``, so the last one closes at ``seam_ramp``.
"""


import sys
import time
from collections import deque
from dataclasses import dataclass
from typing import Callable

import numpy as np
import taichi as ti
from tqdm import tqdm

from physics.cloth.body_field import GRID, ORIGIN, body_distance, clear_of_body, project_out, settle
from physics.cloth.collision import SpatialHash
from physics.cloth.launch import kernel
from physics.cloth.model import ClothModel
from physics.cloth.ndarrays import F1, F4, I1, I2, I4, V3
from physics.cloth.state import ClothState

STAGE_LAG = 0.25
"""A sewing stage starts closing its seams this fraction of a stage's ramp after the one before it. Fig.
6's four stages each close 1.75 times faster than the whole ramp (2.5 times with 0.5); the faster
trousers' seams are the likely link to its waistband crossings, 3 of 32 runs against none of 28
before the stages (README, Scenario reliability)."""
STATIC_THRESHOLD = 3e-4
"""Metres per step (1/60 s) that a vertex may move and count as still: GarmentCode's ``static_threshold``
(0.03 cm a frame)."""
STATIC_FRACTION = 0.985
"""The share of the vertices that must be still for a drape to be static: GarmentCode's
``non_static_percent`` (1.5 %) may move."""
STATIC_STEPS = 10
"""Steps over which a vertex's motion is taken net, from where it was to where it is: cloth that jitters
in place (resting self contacts do, by a few tenths of a millimetre a step) goes nowhere and counts as
still, cloth that slides does not."""
EDGE_CLEARANCE = 0.25
"""Fraction of the cloth thickness that an edge's midpoint keeps from the body. It stays under the
thickness less an edge's sagitta round a limb (a third of it, see ``seamantic.dress.thickness``), so
that a taut edge on a convex part, a waistband round the hips, is left alone."""


@kernel
def _predict(x: V3, v: V3, x_prev: V3, inv_mass: F1, lam_d: F1, lam_b: V3, push: F1,
             gravity: V3, dt: ti.f32, damping: ti.f32):
    for i in range(x.shape[0]):
        x_prev[i] = x[i]
        push[i] = 0.0
        if inv_mass[i] > 0.0:
            v[i] = v[i] * ti.max(0.0, 1.0 - damping * dt) + gravity[0] * dt
            x[i] += v[i] * dt
    for c in range(lam_d.shape[0]):
        lam_d[c] = 0.0
    for c in range(lam_b.shape[0]):
        lam_b[c] = ti.math.vec3(0.0)


@kernel
def _project(x: V3, inv_mass: F1, push: F1,
             dist_idx: I2, dist_rest: F1, dist_alpha: F1, dist_seam: I1, dist_wsum: F1, n_dist: ti.i32,
             lam_d: F1, imp_d: V3,
             bend_idx: I4, bend_coef: F4, bend_wsum: F1, n_bend: ti.i32, bend_alpha: ti.f32,
             lam_b: V3, imp_b: V3,
             vd_ptr: I1, vd_con: I1, vd_sign: F1, vb_ptr: I1, vb_con: I1, vb_coef: F1,
             grid: GRID, origin: ORIGIN, inv_h: ti.f32, lip: ti.f32, near: F4, thickness: ti.f32,
             seam_time: ti.f32, seam_ramp: ti.f32, seam_lag: ti.f32, inv_dt2: ti.f32, relaxation: ti.f32):
    """One Jacobi sweep."""
    for c in range(n_dist):  # distance constraints: |xa - xb| = rest
        ab = dist_idx[c]
        d = x[ab[0]] - x[ab[1]]
        length = d.norm()
        rest = dist_rest[c] * seam_closure(dist_seam[c], seam_time, seam_ramp, seam_lag)
        at = dist_alpha[c] * inv_dt2
        dl = -relaxation * (length - rest + at * lam_d[c]) / (dist_wsum[c] + at)
        lam_d[c] += dl
        imp_d[c] = dl * d / length if length > 1e-9 else ti.math.vec3(0.0)
    for c in range(n_bend):  # isometric bending: the edge's curvature vector = 0
        ids, k = bend_idx[c], bend_coef[c]
        cv = k[0] * x[ids[0]] + k[1] * x[ids[1]] + k[2] * x[ids[2]] + k[3] * x[ids[3]]
        at = bend_alpha * inv_dt2
        dl = -(cv + at * lam_b[c]) / (bend_wsum[c] + at)
        lam_b[c] += dl
        imp_b[c] = dl
    for i in range(x.shape[0]):  # gather each vertex's corrections, then keep it out of the body
        dp = ti.math.vec3(0.0)
        for e in range(vd_ptr[i], vd_ptr[i + 1]):
            dp += vd_sign[e] * imp_d[vd_con[e]]
        for e in range(vb_ptr[i], vb_ptr[i + 1]):
            dp += vb_coef[e] * imp_b[vb_con[e]]
        out = project_out(grid, origin, inv_h, lip, thickness, near, i, x[i] + inv_mass[i] * dp)
        x[i] = out.xyz
        push[i] = ti.min(push[i] + out.w, thickness)


@kernel
def apply_corrections(x: V3, dp: V3, hits: F1, push: F1, grid: GRID, origin: ORIGIN,
                      inv_h: ti.f32, lip: ti.f32, near: F4, thickness: ti.f32):
    settle(x, dp, hits, push, grid, origin, inv_h, lip, near, thickness)


@ti.func
def seam_closure(seam, time, ramp, lag):
    """A distance constraint's rest length as a fraction of its rest: 1 for a cloth edge (``seam`` 0),
    for a seam of sewing stage ``seam`` - 1 its gap's share still open at ``time`` (s)."""
    scale = 1.0
    if seam > 0:
        scale = 0.0
        if ramp > 0.0:
            scale = ti.min(1.0, ti.max(0.0, 1.0 - (time - lag * (seam - 1)) / ramp))
    return scale


@ti.func
def clear(dp: ti.template(), hits: ti.template()):
    for i in range(dp.shape[0]):
        dp[i] = ti.math.vec3(0.0)
        hits[i] = 0.0


@ti.func
def edge_contacts(x: ti.template(), inv_mass: ti.template(), dist_idx: ti.template(), n_edges, grid: ti.template(),
                  origin: ti.template(), inv_h, lip, near: ti.template(), clearance, dp: ti.template(),
                  hits: ti.template()):
    """Cloth edges (the first ``n_edges`` distance constraints) whose midpoint is within ``clearance``
    (m) of the body, as where an edge spans a concave part with its ends outside: the midpoint is
    pushed out to ``clearance`` along the SDF gradient, the ends sharing the push by inverse mass.
    The grid is read only where the ends' last look-ups (``near``) leave the midpoint in doubt."""
    clear(dp, hits)
    for e in range(n_edges):
        ab = dist_idx[e]
        mid = 0.5 * (x[ab[0]] + x[ab[1]])
        wa, wb = inv_mass[ab[0]], inv_mass[ab[1]]
        if wa + wb == 0.0 or clear_of_body(near[ab[0]], lip, mid, clearance) or \
                clear_of_body(near[ab[1]], lip, mid, clearance):
            continue
        s = body_distance(grid, origin, inv_h, mid)
        gn = s.xyz.norm()
        if s.w < clearance and gn > 1e-9:
            push = (clearance - s.w) / (gn * (wa + wb)) * 2.0 * s.xyz
            ti.atomic_add(dp[ab[0]], wa * push)
            ti.atomic_add(dp[ab[1]], wb * push)
            ti.atomic_add(hits[ab[0]], 1.0)
            ti.atomic_add(hits[ab[1]], 1.0)


@ti.func
def fit_lengths(x: ti.template(), inv_mass: ti.template(), dist_idx: ti.template(), dist_rest: ti.template(),
                dist_seam: ti.template(), first, last, scale, seam_time, seam_ramp, seam_lag,
                longer_only: ti.template(), dp: ti.template(), hits: ti.template()):
    """The distance constraints ``first``..``last`` projected each on its own (no mass splitting) to
    ``scale`` times their rest length (a seam's as far as its stage has closed it at ``seam_time``,
    ``seam_closure``), the ends sharing the correction by inverse mass; with
    ``longer_only`` only those longer than that are shortened. Two uses:

    - the seams at their (ramped) rest length, once more after the sweeps, so that a seam under load holds;
    - strain limiting (Provot 1995): the cloth edges at most ``max_stretch`` times their rest length.
      The compliant XPBD sweeps alone let a seam that closes across the body drag its panel's edges
      several times their length through a limb, where the SDF pins their ends on either side (a
      shoulder seam wrapped under the arm)."""
    clear(dp, hits)
    for c in range(first, last):
        ab = dist_idx[c]
        d = x[ab[0]] - x[ab[1]]
        length = d.norm()
        target = scale * seam_closure(dist_seam[c], seam_time, seam_ramp, seam_lag) * dist_rest[c]
        wa, wb = inv_mass[ab[0]], inv_mass[ab[1]]
        if length > (target if ti.static(longer_only) else 1e-9) and wa + wb > 0.0:
            corr = (length - target) / (length * (wa + wb)) * d
            ti.atomic_add(dp[ab[0]], -wa * corr)
            ti.atomic_add(dp[ab[1]], wb * corr)
            ti.atomic_add(hits[ab[0]], 1.0)
            ti.atomic_add(hits[ab[1]], 1.0)


@kernel
def _limits(x: V3, inv_mass: F1, push: F1, dist_idx: I2, dist_rest: F1, dist_seam: I1, n_edges: ti.i32, n_dist: ti.i32,
            max_stretch: ti.f32, seam_time: ti.f32, seam_ramp: ti.f32, seam_lag: ti.f32, grid: GRID, origin: ORIGIN,
            inv_h: ti.f32, lip: ti.f32, near: F4, thickness: ti.f32, clearance: ti.f32, dp: V3, hits: F1):
    """After the sweeps, each followed by its correction (``settle``): the cloth edges' strain limited
    to ``max_stretch``, their midpoints kept ``clearance`` (m) out of the body, and the seams (the
    distance constraints from ``n_edges`` on) fitted to their rest length as far as their sewing stage
    has closed it at ``seam_time`` (``seam_closure``)."""
    fit_lengths(x, inv_mass, dist_idx, dist_rest, dist_seam, 0, n_edges, max_stretch, seam_time, seam_ramp, seam_lag,
                True, dp, hits)
    settle(x, dp, hits, push, grid, origin, inv_h, lip, near, thickness)
    edge_contacts(x, inv_mass, dist_idx, n_edges, grid, origin, inv_h, lip, near, clearance, dp, hits)
    settle(x, dp, hits, push, grid, origin, inv_h, lip, near, thickness)
    fit_lengths(x, inv_mass, dist_idx, dist_rest, dist_seam, n_edges, n_dist, 1.0, seam_time, seam_ramp, seam_lag,
                False, dp, hits)
    settle(x, dp, hits, push, grid, origin, inv_h, lip, near, thickness)


@kernel
def _finish(x: V3, v: V3, x_prev: V3, push: F1, grid: GRID, origin: ORIGIN, inv_h: ti.f32,
            friction: ti.f32, dt: ti.f32):
    for i in range(x.shape[0]):
        if push[i] > 0.0:  # Coulomb friction: tangential motion limited by friction * the substep's normal pushes
            g = body_distance(grid, origin, inv_h, x[i]).xyz
            if g.norm() > 1e-9:
                n = g.normalized()
                dx = x[i] - x_prev[i]
                tang = dx - dx.dot(n) * n
                tl = tang.norm()
                if tl > 1e-12:
                    x[i] -= tang * ti.min(1.0, friction * push[i] / tl)
        v[i] = (x[i] - x_prev[i]) / dt


@dataclass
class DrapeResult:
    """How a run ended: ``steps`` taken, ``stopped_by`` ("static" or "step_limit"), ``seconds`` of
    simulated time and ``wall_s`` of wall time."""

    steps: int
    stopped_by: str
    seconds: float
    wall_s: float


PostCollisionPass = Callable[["ClothSolver", ClothState], None]


class ClothSolver:
    """Steps a :class:`ClothModel`'s :class:`ClothState`.

    Args:
        dt: step (frame) length, s. ``substeps`` XPBD substeps per step, ``iterations`` Jacobi
            sweeps per substep.
        gravity: m/s². ``seam_ramp``: seconds within which seam gaps close, stage by stage (module
            docstring). ``damping``: 1/s, the velocities' decay rate (None: the material's); both
            settable between steps.
        self_collision: cloth–cloth and self contacts through the spatial hash. ``edge_edge``: which
            edges its edge–edge contacts check (``physics.cloth.collision.EDGE_MODES``).
        relaxation: over-relaxation of the Jacobi distance-constraint sweeps (1 = none).
        post_collision_passes: callables ``pass(solver, state)`` run every substep after the
            contacts and before friction (e.g. a semantic layering pass reading ``model.layer``).
    """

    def __init__(self, model: ClothModel, dt: float = 1 / 60, substeps: int = 10, iterations: int = 10,
                 gravity: tuple[float, float, float] = (0.0, -9.81, 0.0), seam_ramp: float = 0.5,
                 self_collision: bool = True, post_collision_passes: list[PostCollisionPass] | None = None,
                 relaxation: float = 1.5, edge_edge: str | None = "garments", damping: float | None = None):
        self.relaxation = float(relaxation)
        self._damping = damping
        self.model, self.dt, self.substeps, self.iterations = model, float(dt), int(substeps), int(iterations)
        self._gravity = ti.Vector.ndarray(3, ti.f32, 1)
        self.gravity = gravity
        self.seam_ramp = float(seam_ramp)
        self.hash = SpatialHash(model, edge_edge) if self_collision else None
        self.post_collision_passes: list[PostCollisionPass] = list(post_collision_passes or [])
        self.time = 0.0
        self.steps = 0
        n_dist, n_bend = max(model.n_dist, 1), max(model.n_bend, 1)
        self.lam_d, self.imp_d = ti.ndarray(ti.f32, n_dist), ti.Vector.ndarray(3, ti.f32, n_dist)
        self.lam_b, self.imp_b = ti.Vector.ndarray(3, ti.f32, n_bend), ti.Vector.ndarray(3, ti.f32, n_bend)
        self.push = ti.ndarray(ti.f32, model.n)
        self.near = ti.Vector.ndarray(4, ti.f32, model.n)
        """Each vertex's last body look-up, ``vec4(point, distance)`` (see ``body_field``); none yet."""
        self.near.fill(ti.math.vec4(0.0, 0.0, 0.0, -1e30))
        self.n_seam = len(model.seam_pairs)
        self.dp, self.hits = ti.Vector.ndarray(3, ti.f32, model.n), ti.ndarray(ti.f32, model.n)

    @property
    def damping(self) -> float:
        """1/s, the velocities' decay rate: the material's unless set; settable, None sets the material's back."""
        return self.model.material.damping if self._damping is None else self._damping

    @damping.setter
    def damping(self, value: float | None) -> None:
        self._damping = None if value is None else float(value)

    @property
    def gravity(self) -> tuple[float, float, float]:
        """m/s², settable (the pipeline switches it on once the seams are sewn)."""
        return tuple(float(g) for g in self._gravity.to_numpy()[0])

    @gravity.setter
    def gravity(self, value: tuple[float, float, float]) -> None:
        self._gravity.from_numpy(np.asarray(value, dtype=np.float32).reshape(1, 3))

    def stage_ramp(self) -> tuple[float, float]:
        """Seconds over which one sewing stage's seams close, and between the starts of two stages: the
        last stage closes at ``seam_ramp``, each starting ``STAGE_LAG`` of a ramp after the one before."""
        ramp = max(self.seam_ramp, 0.0) / (1.0 + (self.model.seam_stages - 1) * STAGE_LAG)
        return ramp, STAGE_LAG * ramp

    def seam_scale(self) -> float:
        """The last sewing stage's seam rest length as a fraction of the initial gap (1 → 0 over its ramp)."""
        ramp, lag = self.stage_ramp()
        return min(1.0, max(0.0, 1.0 - (self.time - lag * (self.model.seam_stages - 1)) / ramp)) if ramp > 0 else 0.0

    def correct(self, state: ClothState, dp, hits) -> None:
        """Move each vertex by the mean of its summed corrections ``dp`` over ``hits`` (where
        ``hits`` > 0), then out of the body."""
        m = self.model
        apply_corrections(state.x, dp, hits, self.push, m.sdf_values, m.sdf_origin, 1.0 / m.sdf_spacing,
                          m.sdf_lipschitz, self.near, m.thickness)

    def step(self, state: ClothState) -> None:
        """Advance one step of ``dt``."""
        m, h = self.model, self.dt / self.substeps
        inv_h, lip = 1.0 / m.sdf_spacing, m.sdf_lipschitz
        for _ in range(self.substeps):
            _predict(state.x, state.v, state.x_prev, m.inv_mass, self.lam_d, self.lam_b, self.push,
                     self._gravity, h, self.damping)
            ramp, lag = self.stage_ramp()
            for it in range(self.iterations):
                _project(state.x, m.inv_mass, self.push,
                         m.dist_idx, m.dist_rest, m.dist_alpha, m.dist_seam, m.dist_wsum, m.n_dist,
                         self.lam_d, self.imp_d,
                         m.bend_idx, m.bend_coef, m.bend_wsum, m.n_bend, m.bend_alpha, self.lam_b, self.imp_b,
                         m.vd_ptr, m.vd_con, m.vd_sign, m.vb_ptr, m.vb_con, m.vb_coef,
                         m.sdf_values, m.sdf_origin, inv_h, lip, self.near, m.thickness, self.time, ramp, lag, 1.0 / (h * h),
                         self.relaxation)
                if self.hash is not None:  # the contacts follow each sweep
                    last = it == self.iterations - 1
                    self.hash.contacts(state.x, state.x_prev, m.material.friction if last else 0.0, edges=last)
                    self.correct(state, self.hash.dp, self.hash.hits)
            _limits(state.x, m.inv_mass, self.push, m.dist_idx, m.dist_rest, m.dist_seam, m.n_dist - self.n_seam, m.n_dist,
                    m.material.max_stretch, self.time, ramp, lag, m.sdf_values, m.sdf_origin, inv_h, lip, self.near, m.thickness,
                    EDGE_CLEARANCE * m.thickness, self.dp, self.hits)
            for post in self.post_collision_passes:
                post(self, state)
            _finish(state.x, state.v, state.x_prev, self.push, m.sdf_values, m.sdf_origin, inv_h, m.material.friction, h)
            self.time += h
        if self.hash is not None:
            self.hash.check()
        self.steps += 1

    def run(self, state: ClothState, max_steps: int = 600, motion_threshold: float = STATIC_THRESHOLD,
            static_fraction: float = STATIC_FRACTION, static_steps: int = STATIC_STEPS,
            on_step: Callable[[int, ClothState], None] | None = None) -> DrapeResult:
        """Step until static — once the seams are closed, at least ``static_fraction`` of the vertices
        have moved less than ``motion_threshold`` m per step over the last ``static_steps`` steps of
        this run, net (their displacement over those steps under ``static_steps * motion_threshold``)
        — or until ``max_steps``. ``on_step(step, state)`` is called after every step."""
        start = time.perf_counter()
        stopped_by = "step_limit"
        window: deque[np.ndarray] = deque(maxlen=static_steps + 1)
        window.append(state.x.to_numpy())
        bar = tqdm(total=max_steps, desc="drape", unit="step", disable=not sys.stderr.isatty())
        for k in range(max_steps):
            self.step(state)
            bar.update()
            if on_step is not None:
                on_step(k, state)
            window.append(state.x.to_numpy())
            if len(window) > static_steps and self.seam_scale() == 0.0:
                moved = ~(np.linalg.norm(window[-1] - window[0], axis=1) <= static_steps * motion_threshold)  # NaN moved
                if np.count_nonzero(moved) <= (1.0 - static_fraction) * self.model.n:
                    stopped_by = "static"
                    break
        bar.close()
        return DrapeResult(self.steps, stopped_by, self.time, time.perf_counter() - start)
