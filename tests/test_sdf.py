"""The grid signed distance field against trimesh's exact signed distance."""

import time

import numpy as np
import pytest
import taichi as ti
import trimesh

from physics.body import body_from_spec
from physics.cloth import init
from physics.cloth.body_field import GRID, ORIGIN, body_distance, lipschitz
from physics.cloth.ndarrays import F1, V3
from physics.sdf import SDF, cache_dir


@pytest.fixture(scope="module")
def mesh():
    return body_from_spec("mannequin:M").mesh


@pytest.fixture(scope="module")
def sdf(mesh, tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SEAMANTIC_CACHE", str(tmp_path_factory.mktemp("cache")))
        start = time.perf_counter()
        field = SDF.from_mesh(mesh, spacing=0.01)
        print(f"SDF 1 cm: {field.values.shape} in {time.perf_counter() - start:.1f} s")
        start = time.perf_counter()
        again = SDF.from_mesh(mesh, spacing=0.01)
        assert time.perf_counter() - start < 1.0 and np.array_equal(again.values, field.values)
        assert len(list(cache_dir().glob("*.npz"))) == 1
    return field


@pytest.fixture(scope="module")
def near(mesh):
    """2000 points within 2 cm of the surface and the surface normal they stand on."""
    points, faces = trimesh.sample.sample_surface(mesh, 2000, seed=1)
    offset = np.random.default_rng(1).uniform(-0.02, 0.02, (2000, 1))
    return points + offset * mesh.face_normals[faces], mesh.face_normals[faces]


def test_distance_matches_the_exact_signed_distance(sdf, mesh, near):
    points, _ = near
    exact = -trimesh.proximity.signed_distance(mesh, points)  # trimesh: positive inside
    error = np.abs(sdf.distance(points) - exact)
    print(f"SDF error at 1 cm: mean {1000 * error.mean():.2f} mm, max {1000 * error.max():.2f} mm")
    assert error.mean() < 0.002 and error.max() < 0.01
    assert sdf.values.dtype == np.float32
    assert np.all(sdf.origin <= mesh.bounds[0] - 0.1 + 1e-9)


def test_sign_far_from_the_surface(sdf):
    inside = sdf.distance(np.array([[0.0, 1.1, 0.0]]))[0]  # the middle of the waist
    outside = sdf.distance(np.array([[0.0, 1.1, 0.25]]))[0]  # 10 cm in front of it
    assert inside < -0.05 and outside > 0.05


def test_gradient_is_the_surface_normal(sdf, near):
    points, normals = near
    g = sdf.gradient(points)
    assert np.allclose(np.linalg.norm(g, axis=1), 1.0, atol=1e-6)
    dots = np.einsum("ij,ij->i", g, normals)
    print(f"gradient . normal: median {np.median(dots):.4f}, 5th percentile {np.percentile(dots, 5):.4f}")
    assert np.median(dots) > 0.99 and np.percentile(dots, 5) > 0.9


def test_the_lipschitz_constant_bounds_every_change_of_distance(sdf, near):
    """The solver skips a vertex's grid look-up while its last one and this constant prove it clear of
    the body, so the constant must bound the trilinear field between any two points."""
    lip = lipschitz(sdf.values, sdf.spacing)
    rng = np.random.default_rng(2)
    a = near[0]
    b = a + rng.normal(size=a.shape) * rng.uniform(0.0005, 0.05, (len(a), 1))
    change = np.abs(sdf.distance(a) - sdf.distance(b))
    ratio = change / np.linalg.norm(a - b, axis=1)
    print(f"Lipschitz constant {lip:.3f}; largest change per metre seen {ratio.max():.3f}")
    assert np.all(change <= lip * np.linalg.norm(a - b, axis=1) + 1e-6)
    # sqrt(3 + 1) for a true distance; the exact band's edge steps by up to two cells' distance
    assert 1.0 < lip < 5.0
    steep = sdf.values.copy()
    steep[tuple(s // 2 for s in steep.shape)] += 0.05  # one wrong sample, 5 cells off
    assert lipschitz(steep, sdf.spacing) > 5.0


@ti.kernel
def _solver_field(grid: GRID, origin: ORIGIN, inv_h: ti.f32, points: V3, out: F1):
    for i in range(points.shape[0]):
        out[i] = body_distance(grid, origin, inv_h, points[i]).w


def test_the_lipschitz_constant_bounds_the_solver_field_beyond_the_grid():
    """Off the grid the solver's field is the nearest grid point's value plus the distance to it. For
    a plane's distance (gradient 1 on the grid) that changes by up to sqrt(2) per metre, on a move
    along the plane's normal and away from the grid at once: the constant is that, not 1 + 1."""
    init()
    spacing, n = 0.01, 11
    axis = np.arange(n) * spacing
    values = np.broadcast_to((axis - 0.05)[:, None, None], (n, n, n)).astype(np.float32)
    lip = lipschitz(values, spacing)
    assert lip == pytest.approx(np.sqrt(2.0), rel=1e-3)
    grid = ti.ndarray(ti.f32, values.shape)
    grid.from_numpy(np.ascontiguousarray(values))
    origin = ti.Vector.ndarray(3, ti.f32, 1)
    origin.from_numpy(np.zeros((1, 3), np.float32))
    rng = np.random.default_rng(3)
    a = rng.uniform(-0.3, axis[-1] + 0.3, (20000, 3))
    b = a + rng.normal(size=a.shape) * rng.uniform(0.001, 0.3, (len(a), 1))
    field = []
    for pts in (a, b):
        points, out = ti.Vector.ndarray(3, ti.f32, len(pts)), ti.ndarray(ti.f32, len(pts))
        points.from_numpy(pts.astype(np.float32))
        _solver_field(grid, origin, 1.0 / spacing, points, out)
        field.append(out.to_numpy().astype(np.float64))
    step = np.linalg.norm(a - b, axis=1)
    ratio = np.abs(field[0] - field[1]) / step
    print(f"Lipschitz constant {lip:.4f}; largest change per metre seen {ratio.max():.4f}")
    assert np.all(np.abs(field[0] - field[1]) <= lip * step + 1e-5)
    assert ratio.max() > 1.3  # well above the gradient's 1: the bound is tight, not loose
