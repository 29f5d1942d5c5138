"""softgrasp.Surface: closed forms on a sphere and an ellipsoid, vectorised queries equal to
one-by-one ones, composite and mesh objects from the examples' descriptions."""

import math

import numpy as np
import pytest

import softgrasp
from conftest import example


def test_sphere_closed_forms():
    r = 0.04
    s = softgrasp.Surface.superquadric([r, r, r])
    assert s.kind == "superquadric"
    assert s.volume_m3 == pytest.approx(4 / 3 * math.pi * r ** 3, rel=1e-9)
    np.testing.assert_allclose(s.inertia_kg_m2(0.2), 0.4 * 0.2 * r * r * np.eye(3), rtol=1e-9, atol=1e-15)
    rng = np.random.default_rng(3)
    d = rng.normal(size=(50, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    g = s.point_at(r * d)
    np.testing.assert_allclose(g["points_m"], r * d, atol=1e-12)
    np.testing.assert_allclose(g["normals"], d, atol=1e-9)
    np.testing.assert_allclose(g["curvatures_per_m"], 1 / r, rtol=1e-7)
    c = s.closest(np.array([[0.1, 0, 0], [0, 0.01, 0]]))
    np.testing.assert_allclose(c["signed_distance_m"], [0.06, -0.03], atol=1e-10)
    np.testing.assert_allclose(c["points_m"], [[r, 0, 0], [0, r, 0]], atol=1e-10)


def test_ellipsoid_curvature_at_the_axis_ends():
    # x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 at (a, 0, 0): principal curvatures a/b^2 and a/c^2
    a, b, c = 0.05, 0.04, 0.03
    s = softgrasp.Surface.superquadric([a, b, c], [1, 1])
    g = s.point_at([a, 0, 0])
    np.testing.assert_allclose(sorted(g["curvatures_per_m"]), sorted([a / b ** 2, a / c ** 2]), rtol=1e-7)
    np.testing.assert_allclose(g["normals"], [1, 0, 0], atol=1e-12)
    assert s.normals(np.array([[0, 0, c]])).shape == (1, 3)
    # at (0, b, 0): b/a^2 and b/c^2, the larger first
    np.testing.assert_allclose(s.curvatures([0, b, 0]), [b / c ** 2, b / a ** 2], rtol=1e-7)


def test_vectorised_equals_one_by_one():
    s = softgrasp.Surface.from_object({"preset": "apple"})
    pts = s.candidates(200)
    assert pts.shape[1] == 3 and 150 <= len(pts) <= 250
    g = s.point_at(pts)
    for i in range(0, len(pts), 37):
        one = s.point_at(pts[i])
        np.testing.assert_array_equal(one["normals"], g["normals"][i])
        np.testing.assert_array_equal(one["curvatures_per_m"], g["curvatures_per_m"][i])
    # candidates lie on the surface, normals are unit
    assert np.abs(s.closest(pts)["signed_distance_m"]).max() < 1e-9
    np.testing.assert_allclose(np.linalg.norm(g["normals"], axis=1), 1, atol=1e-12)


def test_composite_and_mesh():
    comp = softgrasp.Surface.from_object({"composite": [
        {"name": "body", "superquadric": {"semi_axes_m": [0.040, 0.040, 0.045], "exponents": [0.8, 0.6]}},
        {"name": "peduncle", "superquadric": {"semi_axes_m": [0.006, 0.006, 0.015], "exponents": [0.3, 1.0]},
         "position_m": [0, 0, 0.055], "exclude": True}]})
    assert comp.kind == "composite"
    assert comp.extent_m > 0.055
    mesh = softgrasp.Surface.mesh(example("objects/apple_dimpled.ply"), units="mm")
    assert mesh.kind == "mesh"
    v, t = mesh.triangles()
    assert v.shape[1] == 3 and t.shape[1] == 3 and t.max() < len(v)
    # the mesh's vertices are on its surface; a point 1 cm outside a vertex is about 1 cm away
    q = v[:20]
    assert np.abs(mesh.closest(q)["signed_distance_m"]).max() < 1e-9
    n = mesh.point_at(q)["normals"]
    out = mesh.closest(q + 0.01 * n)["signed_distance_m"]
    assert (out > 0.005).all() and (out <= 0.0100001).all()


def test_bad_surfaces_raise():
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.Surface.superquadric([0.04, -0.01, 0.04])
    assert "semi_axes_m" in str(e.value)
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.Surface.from_object({"preset": "banana-split"})
    assert e.value.field.startswith("object")
    s = softgrasp.Surface.superquadric([0.04] * 3)
    with pytest.raises(softgrasp.InputError) as e:
        s.point_at(np.zeros((4, 2)))
    assert e.value.field == "points_m"
