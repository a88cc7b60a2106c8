"""The paper's two-sphere experiment (method.md section 6) against physics computed here."""
import math

import h5py
import numpy as np
import pytest

import paper_two_spheres as paper

G = 9.81
R = paper.RADIUS
E_SOFT, NU, RHO = 1e5, 0.3, 500.0
MASS = RHO * 4.0 / 3.0 * math.pi * R**3


def zeta_of(e):
    b = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi**2)
    return -math.sqrt(5.0 / 6.0) * b


def hertz_accel(d, ddot, e_star, r_star, m_star, zeta):
    """Acceleration that opens overlap d (> 0) at overlap rate ddot, of the reduced 1-D problem."""
    if d <= 0.0:
        return 0.0
    stiff = 2.0 * e_star * math.sqrt(r_star * d)
    f = 4.0 / 3.0 * e_star * math.sqrt(r_star) * d**1.5 + 2.0 * zeta * math.sqrt(m_star * stiff) * ddot
    return f / m_star


def contact_1d(v_in, e_star, r_star, m_star, zeta, gravity=0.0, h=1e-7):
    """Independent RK4 of one normal impact from first touch (d = 0, approach speed v_in) to
    separation, with a constant extra acceleration `gravity` pushing the overlap closed.
    Returns (duration, outgoing speed)."""

    def rhs(d, u):  # u = d' (overlap rate)
        return u, gravity - hertz_accel(d, u, e_star, r_star, m_star, zeta)

    d, u, t = 0.0, v_in, 0.0
    while True:
        k1 = rhs(d, u)
        k2 = rhs(d + 0.5 * h * k1[0], u + 0.5 * h * k1[1])
        k3 = rhs(d + 0.5 * h * k2[0], u + 0.5 * h * k2[1])
        k4 = rhs(d + h * k3[0], u + h * k3[1])
        dn = d + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        un = u + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        if dn <= 0.0 and t > 0:
            frac = d / (d - dn)  # linear interpolation of the crossing
            return t + frac * h, -(u + frac * (un - u))
        d, u, t = dn, un, t + h


def crossings(t, s, level):
    """Times where s(t) crosses `level`, linearly interpolated."""
    below = s < level
    idx = np.nonzero(below[1:] != below[:-1])[0]
    return [t[i] + (level - s[i]) / (s[i + 1] - s[i]) * (t[i + 1] - t[i]) for i in idx]


def reference_events(e=0.9):
    """Floor touch/leave, sphere touch/leave, wall touch of sphere 2, with mu = 0."""
    zeta = zeta_of(e)
    e_wall = 1.0 / ((1 - NU**2) / E_SOFT + (1 - NU**2) / 1e11)
    e_pair = 1.0 / (2 * (1 - NU**2) / E_SOFT)
    # Floor: free fall from 0.5 m to touch at z = R, then the damped Hertz contact with gravity.
    t_floor = math.sqrt(2 * (0.5 - R) / G)
    dur_floor, v_up = contact_1d(G * t_floor, e_wall, R, MASS, zeta, gravity=G)
    # Collision: x2 - x1 = 2 - 4 t reaches 2R (both at one height, so the normal is along x).
    t_coll = (2 - 2 * R) / 4.0
    dur_coll, v_rel_out = contact_1d(4.0, e_pair, R / 2, MASS / 2, zeta)
    # Sphere 2 leaves the collision at x2 = R and speed v_rel_out / 2, reaches the wall at 2 - R.
    t_wall = t_coll + dur_coll + (2 - R - R) / (v_rel_out / 2)
    return dict(floor_touch=t_floor, floor_leave=t_floor + dur_floor, coll_touch=t_coll,
                coll_leave=t_coll + dur_coll, wall_touch=t_wall, v_up=v_up, v_out=v_rel_out / 2)


@pytest.fixture(scope="module")
def frictionless_run():
    """Positions at every step for 1.7 s, mu = 0 (the horizontal motion is then analytic)."""
    world = paper.build_world(friction=0.0)
    n = round(1.7 / world.dt)
    t = np.empty(n + 1)
    p = np.empty((n + 1, 2, 3))
    t[0], p[0] = world.time, world.body_position
    for i in range(1, n + 1):
        world.step(1)
        t[i], p[i] = world.time, world.body_position
    return t, p


def test_event_times_match_independent_physics(frictionless_run):
    t, p = frictionless_run
    ref = reference_events()
    floor = crossings(t, p[:, 1, 2], R)
    coll = crossings(t, p[:, 1, 0] - p[:, 0, 0], 2 * R)
    wall = crossings(t, p[:, 1, 0], 2 - R)
    measured = dict(floor_touch=floor[0], floor_leave=floor[1], coll_touch=coll[0], coll_leave=coll[1],
                    wall_touch=wall[0])
    # Tolerances (dt = 1e-5 s, events interpolated within a step). Measured: touches 1e-11 s,
    # leaves 5e-7 s (the half-step velocity in the dashpot errs by O(dt / t_c)), wall touch
    # 9e-6 s (the same relative 1e-5 error of the rebound speed, over 1.08 s of flight).
    tol = dict(floor_touch=1e-8, floor_leave=2e-6, coll_touch=1e-8, coll_leave=2e-6, wall_touch=3e-5)
    for k, v in measured.items():
        assert abs(v - ref[k]) < tol[k], (k, v, ref[k])
    assert ref["floor_leave"] - ref["floor_touch"] == pytest.approx(0.0144, abs=5e-4)  # method.md: about 14 ms


def test_y_stays_zero_and_motion_is_mirror_symmetric():
    # The paper's case 1 with friction: y exactly 0, x1 = -x2 exactly, z1 = z2 exactly.
    world = paper.build_world(friction=0.5)
    world.dt = 1e-5
    for _ in range(50):
        world.run(duration=0.1)
        p = world.body_position
        assert p[0, 1] == 0.0 and p[1, 1] == 0.0
        assert p[0, 0] == -p[1, 0]
        assert p[0, 2] == p[1, 2]
    assert world.time == pytest.approx(5.0, abs=1e-9)


def test_demo_writes_identical_hdf5_twice(tmp_path):
    # Determinism: the same input gives the same datasets, bit for bit.
    files = []
    for k in range(2):
        world = paper.build_world(friction=0.5)
        path = tmp_path / f"run{k}.h5"
        world.record(str(path), every=1e-3)
        world.run(duration=0.6)
        world.close()
        files.append(path)
    with h5py.File(files[0], "r") as a, h5py.File(files[1], "r") as b:
        assert a["time"].shape[0] == 601
        for name in ("time", "body/position", "body/orientation", "body/velocity", "body/angular_velocity"):
            assert np.array_equal(a[name][:], b[name][:]), name
