"""Mesh walls from Python (World.add_mesh, docs/python-api.md "Walls"): from arrays and from an
STL file, wall ids shared with planes and boxes, wall forces, one-sided meshes, bad input."""
import numpy as np
import pytest

import clumpdem as cd


@pytest.fixture
def grain():
    return cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0, name="grain")


@pytest.fixture
def steel():
    return cd.Material(young_modulus=2e11, poisson_ratio=0.3, density=7800.0, name="steel")


def floor(n=4, half=0.5):
    xs = np.linspace(-half, half, n + 1)
    v = np.array([(x, y, 0.0) for y in xs for x in xs])
    t = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            t += [(a, a + 1, a + n + 2), (a, a + n + 2, a + n + 1)]
    return v, np.array(t)


def write_ascii_stl(path, v, t):
    with open(path, "w") as f:
        f.write("solid floor\n")
        for tri in t:
            f.write(" facet normal 0 0 1\n  outer loop\n")
            for k in tri:
                f.write("   vertex %.17g %.17g %.17g\n" % tuple(v[k]))
            f.write("  endloop\n endfacet\n")
        f.write("endsolid floor\n")


def resting_world(grain, steel, add_floor):
    w = cd.World()
    w.set_interaction(grain, steel, restitution=0.5, friction=0.5)
    wall = add_floor(w)
    ball = cd.Template.sphere(radius=0.01, material=grain)
    w.add_body(ball, position=(0.125, 0.0, 0.00997))  # on a shared edge
    w.dt = 1e-5
    w.run(0.3, progress=False)
    return w, wall, ball


def test_floor_from_arrays_and_from_stl_carry_the_weight(grain, steel, tmp_path):
    v, t = floor()
    path = tmp_path / "floor.stl"
    write_ascii_stl(path, 0.5 * v, t)  # half size on file, scale 2 on loading
    a, wa, ball = resting_world(grain, steel, lambda w: w.add_mesh(vertices=v, triangles=t, material=steel))
    b, wb, _ = resting_world(grain, steel, lambda w: w.add_mesh(str(path), material=steel, scale=2.0))
    p, wp, _ = resting_world(grain, steel, lambda w: w.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=steel))
    weight = ball.mass * 9.81
    for w, wall in ((a, wa), (b, wb), (p, wp)):
        assert wall == 0 and w.n_walls == 1
        assert w.wall_force(wall)[2] == pytest.approx(-weight, rel=1e-9)
        c = w.contacts()
        assert c["wall"].tolist() == [0]
    np.testing.assert_array_equal(a.body_position, p.body_position)
    np.testing.assert_array_equal(b.body_position, p.body_position)


def test_wall_ids_torque_and_one_sided(grain, steel):
    v, t = floor()
    w = cd.World(gravity=(0, 0, 0))
    w.set_interaction(grain, steel, restitution=0.5, friction=0.5)
    w.set_interaction(grain, grain, restitution=0.5, friction=0.5)
    assert w.add_plane(point=(-1, 0, 0), normal=(1, 0, 0), material=steel) == 0
    assert w.add_mesh(vertices=v, triangles=t, material=steel, one_sided=True) == 1
    assert w.add_box(lower=(-2, -2, -2), upper=(2, 2, 2), material=steel) == 2
    assert w.n_walls == 8
    ball = cd.Template.sphere(radius=0.01, material=grain)
    w.add_body(ball, position=(0.2, 0.1, 0.0099))    # above: pushed up
    w.add_body(ball, position=(-0.2, 0.1, -0.0099))  # below a one-sided floor: nothing
    w.allow_initial_overlap = True
    w.step(0)
    f = w.body_force
    assert f[0][2] > 0 and f[1][2] == 0
    np.testing.assert_allclose(w.wall_force(1), -f[0], rtol=0, atol=1e-15)
    about = np.array([0.5, 0.5, 0.0])
    c = w.contacts()
    expected = -np.cross(c["point"][0] - about, c["force"][0])
    np.testing.assert_allclose(w.wall_torque(1, about=about), expected, rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="no wall 8"):
        w.wall_force(8)


def test_bad_meshes_are_refused(grain, steel, tmp_path):
    v, t = floor()
    w = cd.World()
    with pytest.raises(ValueError, match="a path, or both"):
        w.add_mesh(vertices=v, material=steel)
    with pytest.raises(ValueError, match="not both"):
        w.add_mesh(str(tmp_path / "x.stl"), vertices=v, triangles=t, material=steel)
    with pytest.raises(ValueError, match=r"\(n, 3\) integer array"):
        w.add_mesh(vertices=v, triangles=t[:, :2], material=steel)
    with pytest.raises(ValueError, match="out of range"):
        w.add_mesh(vertices=v, triangles=t + 100, material=steel)
    with pytest.raises(ValueError, match=r"mesh vertices must be an \(n, 3\) array"):
        w.add_mesh(vertices=v[:, :2], triangles=t, material=steel)
    with pytest.raises(ValueError, match="no area"):
        w.add_mesh(vertices=np.zeros((3, 3)), triangles=[[0, 1, 2]], material=steel)
    with pytest.raises(ValueError, match="scale"):
        w.add_mesh(vertices=v, triangles=t, material=steel, scale=-1.0)
    with pytest.raises(ValueError):
        w.add_mesh(str(tmp_path / "missing.stl"), material=steel)
    assert w.n_walls == 0


def test_bullet_and_brute_force_midphases_give_the_same_run(grain, steel):
    v, t = floor(8, 0.5)
    v = v.copy()
    v[:, 2] = 0.2 * np.abs(v[:, 0])  # a groove

    def run(midphase):
        w = cd.World()
        w.set_interaction(grain, steel, restitution=0.5, friction=0.5)
        w.set_interaction(grain, grain, restitution=0.5, friction=0.5)
        w.add_mesh(vertices=v, triangles=t, material=steel, midphase=midphase)
        ball = cd.Template.sphere(radius=0.01, material=grain)
        for k in range(12):
            w.add_body(ball, position=(-0.1 + 0.021 * (k % 6), 0.05 * (k // 6), 0.08 + 0.002 * k))
        w.dt = 1e-5
        w.run(0.6, progress=False)
        return w.state_hash(), w.contact_counts()["sphere_wall"]

    a, b = run("bullet"), run("brute_force")
    assert a == b and a[1] > 0
    with pytest.raises(ValueError, match="unknown mesh midphase 'octree'"):
        cd.World().add_mesh(vertices=v, triangles=t, material=steel, midphase="octree")


def test_moving_walls(grain, steel):
    # A conveyor floor (mesh) drags a resting sphere to its rolling speed V / (1 + m a^2 / I).
    v, t = floor(2, 5.0)
    w = cd.World()
    w.set_interaction(grain, steel, restitution=0.5, friction=0.3)
    belt = w.add_mesh(vertices=v, triangles=t, material=steel)
    ball = cd.Template.sphere(radius=0.01, material=grain)
    w.add_body(ball, position=(0.1, 0.1, 0.01 - 1.7e-5))
    w.dt = 1e-5
    w.run(0.05, progress=False)
    w.set_wall_motion(belt, velocity=(1.0, 0, 0))
    w.run(0.4, progress=False)
    a = 0.01 - 0.5 * w.contacts()["overlap"][0]
    expected = 1.0 / (1.0 + ball.mass * a * a / ball.principal_inertia[0])
    assert w.body_velocity[0][0] == pytest.approx(expected, rel=1e-9)
    assert w.wall_pose(belt)["position"][0] == pytest.approx(0.4, abs=1e-12)
    assert w.wall_kinematics(belt)["velocity"].tolist() == [1.0, 0.0, 0.0]
    # A box's six walls turned together about its centre; a vibration; a path; stopping.
    box = w.add_box(lower=(-1, -1, -1), upper=(1, 1, 1), material=steel)
    w.set_wall_motion(range(box, box + 6), angular_velocity=(0, 0, 0.5), center=(0, 0, 0))
    w.step(1000)
    n = w.wall_pose(box)["normal"]
    assert n == pytest.approx([np.cos(0.005), np.sin(0.005), 0.0], abs=1e-12)
    w.set_wall_vibration(box + 4, amplitude=(0, 0, 0.001), frequency=20.0)
    w.set_wall_path(box + 5, times=[0.0, 0.1], displacements=[(0, 0, 0), (0, 0, -0.05)])
    w.step(500)
    assert w.wall_kinematics(box + 5)["velocity"] == pytest.approx([0, 0, -0.5])
    w.set_wall_motion(belt)  # zeros: stop
    assert w.wall_kinematics(belt)["velocity"].tolist() == [0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="no wall 99"):
        w.set_wall_motion(99, velocity=(1, 0, 0))
    with pytest.raises(ValueError, match="increasing"):
        w.set_wall_path(belt, times=[0.0, 0.0], displacements=[(0, 0, 0), (0, 0, 0)])
    with pytest.raises(ValueError, match="frequency"):
        w.set_wall_vibration(belt, amplitude=(0, 0, 1), frequency=-2.0)


def test_walls_recorded_to_hdf5(grain, steel, tmp_path):
    h5py = pytest.importorskip("h5py")
    v, t = floor(2, 1.0)
    w = cd.World()
    w.set_interaction(grain, steel, restitution=0.5, friction=0.3)
    plane = w.add_plane(point=(0, 0, -1), normal=(0, 0, 1), material=steel)
    mesh = w.add_mesh(vertices=v, triangles=t, material=steel, one_sided=True)
    w.add_body(cd.Template.sphere(radius=0.01, material=grain), position=(0.1, 0.0, 0.00998))
    w.set_wall_motion(mesh, angular_velocity=(0, 0, 1.0), center=(0, 0, 0))
    path = tmp_path / "walls.h5"
    w.record(str(path), every=0.01)
    w.dt = 1e-5
    w.run(0.1, progress=False)
    force, torque, pose = w.wall_force(mesh), w.wall_torque(mesh, about=(0, 0, 0)), w.wall_pose(mesh)
    w.close()
    with h5py.File(path, "r") as f:
        assert f.attrs["format_version"] == 2
        T = f["time"].shape[0]
        assert T == 11
        g = f["wall/1"]
        assert g.attrs["kind"] == "mesh" and g.attrs["one_sided"] == 1
        np.testing.assert_array_equal(g["vertices"][:], v)
        np.testing.assert_array_equal(g["triangles"][:], t)
        for name, width in (("position", 3), ("orientation", 4), ("force", 3), ("torque", 3)):
            assert g[name].shape == (T, width)
        np.testing.assert_array_equal(g["force"][-1], force)
        np.testing.assert_allclose(g["torque"][-1], torque, rtol=0, atol=1e-18)
        np.testing.assert_array_equal(g["orientation"][-1], pose["orientation"])
        assert g["orientation"][-1][3] == pytest.approx(np.sin(0.05), abs=1e-12)
        assert f["wall/0"].attrs["kind"] == "plane"
        np.testing.assert_array_equal(f["wall/0/point"][-1], [0, 0, -1])
        np.testing.assert_array_equal(f["wall/0/force"][:], np.zeros((T, 3)))
