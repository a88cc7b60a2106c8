"""Restitution of bodies touching with several spheres at once (issue 4), with the default
per-sphere damping and with World.body_pair_damping. Measured values are in the comments;
see docs/method.md "Multi-contact damping"."""
import numpy as np
import pytest

import clumpdem as cd

SOFT = cd.Material(young_modulus=1e5, poisson_ratio=0.3, density=500.0, name="soft")
STEEL = cd.Material(young_modulus=1e11, poisson_ratio=0.3, density=7800.0, name="steel")


def run_until_apart(w, body_pair_damping, chunk=10):
    """Steps (dt = 1e-5 s, at most 2 s) in chunks of `chunk` until the bodies have touched and
    parted again; the contact duration (s, to one chunk), or None if they never part."""
    w.body_pair_damping = body_pair_damping
    w.dt = 1e-5
    touching_chunks = 0
    for _ in range(200000 // chunk):
        w.step(chunk)
        if len(w.contacts()["body"]) > 0:
            touching_chunks += 1
        elif touching_chunks:
            return touching_chunks * chunk * w.dt
    return None


def impact(t, e, body_pair_damping, v=1.0, chunk=10):
    """Normal impact on a steel floor without gravity or friction: (rebound speed / impact
    speed, contact duration in s)."""
    w = cd.World(gravity=(0, 0, 0))
    w.set_interaction(SOFT, STEEL, restitution=e, friction=0.0)
    w.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=STEEL)
    lowest = float(np.max(t.sphere_radii - t.sphere_centers[:, 2]))
    w.add_body(t, position=(0, 0, lowest + 1e-4), velocity=(0, 0, -v))
    duration = run_until_apart(w, body_pair_damping, chunk)
    if duration is None:
        raise AssertionError("no rebound")
    return w.body_velocity[0, 2] / v, duration


def bounce(t, e, body_pair_damping, v=1.0):
    """Rebound speed / impact speed of impact()."""
    return impact(t, e, body_pair_damping, v)[0]


def test_single_sphere_is_unchanged():
    t = cd.Template.sphere(radius=0.03, material=SOFT)
    for e in (0.5, 0.9):
        assert bounce(t, e, True) == bounce(t, e, False)
        assert bounce(t, e, False) == pytest.approx(e, abs=1e-3)


def test_flat_dimer():
    # Two spheres side by side touch the floor together. Per-sphere damping (each contact with
    # the whole body mass) overdamps: measured 0.366 for e = 0.5, 0.862 for 0.9. Body-pair
    # damping makes the pair one contact of twice the stiffness: the requested e (0.5001, 0.9000).
    t = cd.Template.from_spheres([[-0.015, 0, 0], [0.015, 0, 0]], [0.015, 0.015], SOFT, mass_accuracy=8)
    for e in (0.5, 0.9):
        assert bounce(t, e, False) < e - 0.03
        assert bounce(t, e, True) == pytest.approx(e, abs=2e-3)


def test_sphere_approximating_clump():
    # P(12, 30) (888 spheres) on the floor, buried contacts filtered (the default): measured
    # per-sphere e = 3.2e-5 (requested 0.5: the clump stops dead) and 0.623 (0.9); with body-pair
    # damping 0.5001 and 0.9000. (Without the filter body-pair gave 0.492 / 0.897: buried member
    # contacts add stiffness that is not the clump surface's. P2(16, 30), 1984 spheres, filter on:
    # no rebound within 2 s / 0.550 per sphere, 0.5001 / 0.9000 body-pair.)
    t = cd.Template.sphere_clump(radius=0.03, material=SOFT, dim=12, sparsity=30, mass_from="union",
                                 mass_accuracy=7)
    for e, tol in ((0.5, 2e-3), (0.9, 2e-3)):
        default, pair = bounce(t, e, False), bounce(t, e, True)
        assert default < e - 0.15
        assert abs(pair - e) < tol, (e, pair)


def head_on(t, e, body_pair_damping, v=1.0):
    """Two clumps head-on, no gravity: separation speed / approach speed (0 if they never part)."""
    w = cd.World(gravity=(0, 0, 0))
    w.set_interaction(SOFT, SOFT, restitution=e, friction=0.0)
    w.add_body(t, position=(-0.031, 0, 0), velocity=(v, 0, 0))
    w.add_body(t, position=(0.031, 0, 0), velocity=(-v, 0, 0))
    if run_until_apart(w, body_pair_damping) is None:
        return 0.0
    return (w.body_velocity[1, 0] - w.body_velocity[0, 0]) / (2 * v)


def test_clump_on_clump():
    # Two P(12, 30) clumps head-on at 2 m/s, buried contacts filtered (the default): measured
    # per-sphere e = 0 (requested 0.5: they never part within 2 s) and 0.569 (0.9); body-pair
    # damping 0.5001 and 0.9000 (without the filter: 0 / 0.342 and 0.471 / 0.892).
    t = cd.Template.sphere_clump(radius=0.03, material=SOFT, dim=12, sparsity=30, mass_from="union",
                                 mass_accuracy=7)
    assert head_on(t, 0.9, False) < 0.7
    assert abs(head_on(t, 0.5, True) - 0.5) < 2e-3
    assert abs(head_on(t, 0.9, True) - 0.9) < 2e-3


def test_restitution_and_contact_time_reported():
    # One sphere and P(12, 30), a clump of 888 small spheres filling the same sphere, on the
    # floor at 1 m/s, e = 0.9: restitution and contact time printed; the sphere's contact time
    # is Hertz's closed form t_c = 2.868 (m^2 / (R E*^2 v))^(1/5) within 3 % (the dashpot
    # lengthens it slightly); the clump, many contacts in parallel, is stiffer: shorter.
    ball = cd.Template.sphere(radius=0.03, material=SOFT)
    clump = cd.Template.sphere_clump(radius=0.03, material=SOFT, dim=12, sparsity=30, mass_from="union",
                                     mass_accuracy=7)
    e_star = 1.0 / ((1 - 0.3 ** 2) / 1e5 + (1 - 0.3 ** 2) / 1e11)
    t_hertz = 2.868 * (ball.mass ** 2 / (0.03 * e_star ** 2 * 1.0)) ** 0.2
    results = {}
    for name, t in (("sphere", ball), ("P(12,30)", clump)):
        for pair in (False, True):
            results[name, pair] = impact(t, 0.9, pair, chunk=1)
            print(f"[measured] {name} body_pair_damping={pair}: e = {results[name, pair][0]:.4f}, "
                  f"contact time = {results[name, pair][1] * 1e3:.2f} ms (Hertz, sphere: {t_hertz * 1e3:.2f} ms)")
    assert results["sphere", False][1] == pytest.approx(t_hertz, rel=0.03)
    assert results["sphere", False] == results["sphere", True]
    assert results["P(12,30)", True][0] == pytest.approx(0.9, abs=2e-3)
    assert 0.2 * t_hertz < results["P(12,30)", True][1] < t_hertz
