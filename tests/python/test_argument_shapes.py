"""Wrong shapes and types of vector arguments give a message naming the expected shape, not
pybind's generic "incompatible function arguments"."""
import numpy as np
import pytest

import clumpdem as cd


@pytest.fixture
def world_and_template():
    m = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=1000)
    return cd.World(), cd.Template.sphere(radius=0.01, material=m)


@pytest.mark.parametrize(
    "kwargs, error, text",
    [
        (dict(position=(1, 2)), ValueError, "expected 3 numbers (x, y, z), got an array of shape (2,)"),
        (dict(position=[[0, 0, 0]]), ValueError, "got an array of shape (1, 3)"),
        (dict(position="abc"), TypeError, "expected 3 numbers (x, y, z), got a string"),
        (dict(position=(1, "a", 2)), TypeError, "whose items are not all numbers"),
        (dict(position=object()), TypeError, "got an object of type object"),
        (dict(position=(0, 0, 0), orientation=(1, 0, 0)), ValueError, "expected 4 numbers (a quaternion w, x, y, z)"),
        (dict(position=(0, 0, 0), velocity=np.zeros(4)), ValueError, "got an array of shape (4,)"),
    ],
)
def test_body_vectors(world_and_template, kwargs, error, text):
    w, t = world_and_template
    with pytest.raises(error) as e:
        w.add_body(t, **kwargs)
    assert text in str(e.value)
    assert "incompatible" not in str(e.value)
    assert w.n_bodies == 0


def test_gravity_shape():
    with pytest.raises(ValueError, match=r"expected 3 numbers .* shape \(4,\)"):
        cd.World(gravity=[1, 2, 3, 4])


def test_array_likes_accepted(world_and_template):
    w, t = world_and_template
    i = w.add_body(t, position=np.array([0, 0, 1], dtype=np.int32), orientation=[1, 0, 0, 0],
                   velocity=np.float32([1, 0, 0]))
    assert np.array_equal(w.body_position[i], [0.0, 0.0, 1.0])
    g = w.gravity
    assert isinstance(g, np.ndarray) and g.shape == (3,) and g.dtype == np.float64
