"""The Python API: names, shapes, errors (same messages as C++), and the README examples."""
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import clumpdem as cd

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture
def soft():
    return cd.Material(young_modulus=1e5, poisson_ratio=0.3, density=500.0, name="soft")


@pytest.fixture
def steel():
    return cd.Material(young_modulus=1e11, poisson_ratio=0.3, density=7800.0, name="steel")


def make_world(soft, steel, **kw):
    w = cd.World(gravity=(0, 0, -9.81), **kw)
    w.set_interaction(soft, soft, restitution=0.9, friction=0.5)
    w.set_interaction(soft, steel, restitution=0.9, friction=0.5)
    w.add_box(lower=(-2, -2, 0), upper=(2, 2, 4), material=steel)
    return w


def test_state_arrays_and_contacts(soft, steel):
    w = make_world(soft, steel)
    w.allow_initial_overlap = True  # the first ball starts 1 cm deep in the floor
    ball = cd.Template.sphere(radius=0.03, material=soft)
    a = w.add_body(ball, position=(0, 0, 0.02), velocity=(1, 0, 0))
    b = w.add_body(ball, position=(0.05, 0, 0.5), orientation=(0, 0, 0, 2), angular_velocity=(0, 0, 3))
    assert (a, b) == (0, 1)
    w.dt = 1e-5
    w.step(10)
    assert w.time == pytest.approx(1e-4)
    assert w.body_position.shape == (2, 3) and w.body_orientation.shape == (2, 4)
    assert w.body_velocity.shape == (2, 3) and w.body_angular_velocity.shape == (2, 3)
    # Orientation normalised on input, (w, x, y, z).
    assert np.allclose(w.body_orientation[1], [0, 0, 0, 1], atol=1e-3)
    c = w.contacts()
    assert c["body"].shape == (1, 2) and c["wall"].tolist() == [4]  # body 0 on the floor (wall 4 = z lower)
    assert c["body"][0].tolist() == [0, -1]
    assert c["normal"][0] == pytest.approx([0, 0, 1])
    assert c["force"][0, 2] > 0 and c["overlap"][0] == pytest.approx(0.01, rel=0.05)
    # Arrays are copies: writing to them changes nothing.
    p = w.body_position
    p[:] = 0
    assert w.body_position[1, 2] != 0
    assert w.kinetic_energy() > 0


def test_template_properties(soft):
    t = cd.Template.sphere(radius=0.03, material=soft)
    assert t.n_spheres == 1 and t.sphere_centers.shape == (1, 3)
    m = 500.0 * 4 / 3 * math.pi * 0.03**3
    assert t.mass == pytest.approx(m, rel=1e-14)
    assert t.principal_inertia == pytest.approx([0.4 * m * 0.03**2] * 3, rel=1e-14)
    # A dimer given in a rotated frame: the template moves itself to the principal frame.
    c = np.array([[1.0, 1.0, 0.0], [2.0, 2.0, 0.0]])
    inertia = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, 0.0], [0.0, 0.0, 3.0]])
    d = cd.Template.from_spheres(c, [0.5, 0.5], soft, mass=1.0, center_of_mass=(1.5, 1.5, 0), inertia=inertia)
    assert np.allclose(sorted(d.principal_inertia), [1.0, 3.0, 3.0])
    back = d.sphere_centers @ d.input_rotation.T + d.input_center_of_mass
    assert np.allclose(back, c)


@pytest.mark.parametrize("kw, msg", [
    (dict(young_modulus=-1.0, poisson_ratio=0.3, density=1.0), "Young's modulus must be positive"),
    (dict(young_modulus=math.nan, poisson_ratio=0.3, density=1.0), "Young's modulus must be positive"),
    (dict(young_modulus=1e5, poisson_ratio=0.5, density=1.0), "Poisson's ratio must lie in (-1, 0.5)"),
    (dict(young_modulus=1e5, poisson_ratio=-1.0, density=1.0), "Poisson's ratio must lie in (-1, 0.5)"),
    (dict(young_modulus=1e5, poisson_ratio=0.3, density=-5.0), "density must be positive"),
    (dict(young_modulus=1e5, poisson_ratio=0.3, density=math.nan), "density must be positive"),
])
def test_bad_material(kw, msg):
    with pytest.raises(ValueError, match=re.escape(msg)):
        cd.Material(**kw)


def test_bad_templates(soft):
    for r in (-0.01, 0.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="radius must be positive and finite"):
            cd.Template.sphere(radius=r, material=soft)
    with pytest.raises(ValueError, match="needs all of mass=, center_of_mass= and inertia="):
        cd.Template.from_spheres([[0, 0, 0]], [0.1], soft, inertia=np.eye(3))
    with pytest.raises(ValueError, match="triangle inequality"):
        cd.Template.from_spheres([[0, 0, 0]], [0.1], soft, mass=1.0, center_of_mass=(0, 0, 0),
                                 inertia=np.diag([1.0, 1.0, 5.0]))
    with pytest.raises(ValueError, match="rigid materials are for walls only"):
        cd.Template.sphere(radius=0.1, material=cd.Material.rigid())


def test_bad_scene_and_nothing_lost(soft, steel):
    w = make_world(soft, steel)
    ball = cd.Template.sphere(radius=0.03, material=soft)
    w.add_body(ball, position=(0, 0, 1))
    # Outside the box: a clear error, and the world keeps what it had.
    with pytest.raises(ValueError, match=r"lies outside wall 1"):
        w.add_body(ball, position=(3, 0, 1))
    assert w.n_bodies == 1 and w.n_spheres == 1
    with pytest.raises(ValueError, match="body position must be finite"):
        w.add_body(ball, position=(math.nan, 0, 1))
    # An unknown material pair is named at the first step.
    other = cd.Material(young_modulus=1e6, poisson_ratio=0.25, density=1000.0, name="rubber")
    w.add_body(cd.Template.sphere(radius=0.03, material=other), position=(1, 0, 1))
    with pytest.raises(ValueError, match="no interaction set for materials 'soft' and 'rubber'"):
        w.step()
    with pytest.raises(ValueError, match="exactly one of restitution= or damping_ratio="):
        w.set_interaction(soft, other, friction=0.3)
    with pytest.raises(ValueError, match="restitution must lie in"):
        w.set_interaction(soft, other, restitution=1.5)


def test_time_step_bound(soft, steel):
    w = make_world(soft, steel)
    w.add_body(cd.Template.sphere(radius=0.03, material=soft), position=(0, 0, 1))
    bound = w.stability_bound
    # 0.2 x Rayleigh time of the sphere.
    g = 1e5 / 2.6
    t_r = math.pi * 0.03 * math.sqrt(500.0 / g) / (0.1631 * 0.3 + 0.8766)
    assert bound == pytest.approx(0.2 * t_r, rel=1e-12)
    assert w.dt == pytest.approx(0.5 * bound)  # default
    w.dt = 2 * bound
    with pytest.raises(ValueError, match=r"exceeds the stability bound .* Rayleigh time .*check_time_step"):
        w.step()
    assert w.step_count == 0
    w.check_time_step = False
    w.step(3)
    assert w.step_count == 3
    for bad in (0.0, -1e-5, math.nan):
        with pytest.raises(ValueError, match="time step must be positive"):
            w.dt = bad


def test_rigid_wall_material(soft):
    w = cd.World()
    rigid = cd.Material(young_modulus=math.inf, poisson_ratio=0.3, density=7800.0)
    assert rigid.is_rigid and cd.Material.rigid().is_rigid
    w.set_interaction(soft, rigid, restitution=1.0)
    w.add_plane(point=(0, 0, 0), normal=(0, 0, 2), material=rigid)
    w.add_body(cd.Template.sphere(radius=0.03, material=soft), position=(0, 0, 0.1), velocity=(0, 0, -1))
    w.set_interaction(soft, soft, restitution=1.0)
    w.dt = 1e-5
    w.run(duration=0.1)
    assert w.body_velocity[0, 2] > 0  # bounced


def test_external_load(soft):
    w = cd.World(gravity=(0, 0, 0))
    w.set_interaction(soft, soft, restitution=0.5)
    t = cd.Template.sphere(radius=0.03, material=soft)
    b = w.add_body(t, position=(0, 0, 0))
    w.set_external_load(b, force=(2.0, 0, 0), torque=(0, 0, 1e-6))
    w.dt = 1e-4
    w.run(duration=0.5)
    # Constant force: x = F t^2 / (2 m) exactly for the leapfrog; constant torque: w = T t / I.
    assert w.body_position[0, 0] == pytest.approx(2.0 * 0.25 / (2 * t.mass), rel=1e-12)
    assert w.body_angular_velocity[0, 2] == pytest.approx(1e-6 * 0.5 / t.principal_inertia[0], rel=1e-12)
    with pytest.raises(ValueError, match="no body 7"):
        w.set_external_load(7, force=(0, 0, 0))


def test_broadphases_give_identical_trajectories(soft, steel):
    # Bullet's dbvt, Bullet's SAP and the brute force: same pairs, so the same trajectory bit for bit.
    rng = np.random.default_rng(3)
    runs = []
    for bp in ("bullet", "bullet_sap", "brute_force"):
        w = make_world(soft, steel, broadphase=bp)
        w.allow_initial_overlap = True  # random positions: some balls start overlapping
        assert w.broadphase.startswith(bp.split("_")[0]) or bp == "brute_force"
        ball = cd.Template.sphere(radius=0.03, material=soft)
        pos = np.random.default_rng(3).uniform([-0.3, -0.3, 0.05], [0.3, 0.3, 0.5], (60, 3))
        vel = np.random.default_rng(4).uniform(-1, 1, (60, 3))
        for p, v in zip(pos, vel):
            w.add_body(ball, position=p, velocity=v)
        w.dt = 2e-5
        w.run(duration=0.3)
        runs.append((w.body_position, w.body_velocity, w.neighbor_rebuilds))
    for r in runs[1:]:
        assert np.array_equal(r[0], runs[0][0]) and np.array_equal(r[1], runs[0][1])
    assert runs[0][2] > 1  # the lists were rebuilt, and not every step
    assert runs[0][2] < 0.3 / 2e-5


def test_readme_examples_are_the_tested_files():
    readme = open(os.path.join(ROOT, "README.md")).read()
    blocks = re.findall(r"```(\w+)\n(.*?)```", readme, re.S)
    py = [b for lang, b in blocks if lang == "python"]
    cpp = [b for lang, b in blocks if lang == "cpp"]
    assert open(os.path.join(ROOT, "examples/python/quickstart.py")).read() in py
    assert open(os.path.join(ROOT, "examples/cpp/main.cpp")).read() in cpp


def test_quickstart_runs(tmp_path):
    out = subprocess.run([sys.executable, os.path.join(ROOT, "examples/python/quickstart.py")], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "quickstart.h5").exists()


def test_run_releases_the_gil(soft, steel):
    import threading
    import time as _time

    w = make_world(soft, steel)
    ball = cd.Template.sphere(radius=0.03, material=soft)
    for k in range(20):
        w.add_body(ball, position=(-1 + 0.1 * k, 0, 0.5))
    w.dt = 1e-5
    ticks = []
    th = threading.Thread(target=w.run, kwargs=dict(duration=2.0, progress=False))
    th.start()
    while th.is_alive():
        ticks.append(_time.perf_counter())
        _time.sleep(0.001)
    th.join()
    # The main thread kept running while the world stepped.
    assert w.step_count == 200000 and len(ticks) > 20


@pytest.mark.parametrize("clumps", [False, True])
def test_contact_counts_match_contacts(clumps):
    # The cheap count (no arrays built) against the arrays of contacts(), as the contacts come and go.
    m = cd.Material(young_modulus=1e6, poisson_ratio=0.3, density=2500.0)
    if clumps:
        t = cd.Template.from_spheres([[-0.006, 0, 0], [0.006, 0, 0]], [0.01, 0.01], m, mass_from="naive_sum")
    else:
        t = cd.Template.sphere(radius=0.01, material=m)
    w = cd.World()
    w.set_interaction(m, m, restitution=0.5, friction=0.3)
    w.add_box(lower=(0, 0, 0), upper=(0.1, 0.1, 0.5), material=m)
    rng = np.random.default_rng(3)
    for k in range(40):
        w.add_body(t, position=(0.02 + 0.06 * (k % 2), 0.02 + 0.06 * (k // 2 % 2), 0.012 + 0.021 * (k // 4)),
                   velocity=rng.uniform(-0.1, 0.1, 3))
    assert w.contact_counts() == {"sphere_sphere": 0, "sphere_wall": 0}
    seen = set()
    for _ in range(30):
        w.step(200)
        c = w.contacts()
        wall = c["wall"] >= 0
        between = ~wall & (c["body"][:, 0] != c["body"][:, 1])
        counts = w.contact_counts()
        assert counts == {"sphere_sphere": int(between.sum()), "sphere_wall": int(wall.sum())}
        seen.add((counts["sphere_sphere"] > 0, counts["sphere_wall"] > 0))
    assert (True, True) in seen
