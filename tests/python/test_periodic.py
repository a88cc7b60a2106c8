"""Periodic boundaries from Python (World.set_periodic, docs/python-api.md "Periodic boundaries"):
positions reported in the cell, crossings counted, the HDF5 file's positions in the cell, contacts
through a face, bad input."""
import numpy as np
import pytest

import clumpdem as cd


@pytest.fixture
def grain():
    return cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0, name="grain")


def coasting_world(grain):
    w = cd.World(gravity=(0, 0, 0))
    w.set_interaction(grain, grain, restitution=0.5, friction=0.5)
    w.set_periodic(axis="x", lower=-0.05, upper=0.05)
    w.set_periodic(axis=1, lower=0.0, upper=0.1)
    t = cd.Template.sphere(radius=0.005, material=grain)
    w.add_body(t, position=(0.04, 0.09, 0.0), velocity=(1.5, 0.7, 0.0))
    return w


def test_positions_in_the_cell_and_images(grain):
    w = coasting_world(grain)
    assert w.periodic == {"x": (-0.05, 0.05), "y": (0.0, 0.1)}
    for _ in range(10):
        w.run(0.0311)
        x = w.body_position[0]
        assert -0.05 <= x[0] < 0.05 and 0.0 <= x[1] < 0.1
        image = w.body_image
        assert image.dtype == np.int64 and image.shape == (1, 3)
        unwrapped = x + image[0] * np.array([0.1, 0.1, 0.0])
        np.testing.assert_allclose(unwrapped, [0.04 + 1.5 * w.time, 0.09 + 0.7 * w.time, 0.0], atol=1e-12)
    assert w.body_image[0, 0] >= 4 and w.body_image[0, 1] >= 2
    w.clear_periodic("y")
    assert w.periodic == {"x": (-0.05, 0.05)}


def test_hdf5_positions_in_the_cell(grain, tmp_path):
    h5py = pytest.importorskip("h5py")
    w = coasting_world(grain)
    path = tmp_path / "periodic.h5"
    w.record(str(path), every=0.01)
    w.run(0.2, progress=False)
    w.close()
    with h5py.File(path, "r") as f:
        x = f["/body/position"][:]
    assert x.shape[0] == 21
    assert np.all(x[:, 0, 0] >= -0.05) and np.all(x[:, 0, 0] < 0.05)
    assert np.all(x[:, 0, 1] >= 0.0) and np.all(x[:, 0, 1] < 0.1)


def test_contact_through_a_face(grain):
    # Two spheres 9.6 mm apart through the face x = 0.05 / -0.05, radius 5 mm: they touch.
    w = cd.World(gravity=(0, 0, 0))
    w.set_interaction(grain, grain, restitution=0.5, friction=0.5)
    w.set_periodic(axis="x", lower=-0.05, upper=0.05)
    t = cd.Template.sphere(radius=0.005, material=grain)
    w.add_body(t, position=(0.0452, 0.0, 0.0))
    w.add_body(t, position=(-0.0452, 0.0, 0.0))
    with pytest.warns(RuntimeWarning, match="initial overlaps"):  # the guard sees it through the face
        w.step(0)
    c = w.contacts()
    assert len(c["overlap"]) == 1
    np.testing.assert_allclose(c["overlap"][0], 0.0004, rtol=1e-9)
    f = w.body_force
    # Pushed apart through the face: the first to -x, the second to +x.
    assert f[0, 0] < 0 < f[1, 0]
    np.testing.assert_allclose(f[0] + f[1], 0.0, atol=1e-15)


def test_bad_input(grain):
    w = cd.World()
    with pytest.raises(ValueError, match="periodic axis"):
        w.set_periodic(axis="w", lower=0.0, upper=1.0)
    with pytest.raises(ValueError, match="periodic axis"):
        w.set_periodic(axis=3, lower=0.0, upper=1.0)
    with pytest.raises(ValueError, match="lower < upper"):
        w.set_periodic(axis="x", lower=1.0, upper=0.0)
    with pytest.raises(ValueError, match="lower < upper"):
        w.set_periodic(axis="x", lower=float("nan"), upper=1.0)
    w.add_plane(point=(0, 0, 0), normal=(1, 0, 1), material=grain)
    with pytest.raises(ValueError, match="not parallel to the periodic axis x"):
        w.set_periodic(axis="x", lower=0.0, upper=1.0)
    assert w.periodic == {}
