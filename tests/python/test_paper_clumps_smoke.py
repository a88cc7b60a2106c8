"""The paper's clump experiments (scenarios/paper_*.py): smoke runs and two physics checks."""
import os
import subprocess
import sys

import numpy as np
import pytest

import clumpdem as cd
import paper_clumps as pc

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCEN = os.path.join(ROOT, "scenarios")


@pytest.mark.parametrize("script, extra, suffixes", [
    ("paper_two_clumps.py", [], ["_sphere.h5", "_h3.h5", "_h7.h5", ".png"]),
    ("paper_sphere_vs_clump.py", [], ["_sphere.h5", "_default.h5", "_zt0.5.h5", ".png"]),
    ("paper_aspherical.py", [], ["_sphere.h5", "_turned.h5", "_straight.h5", ".png"]),
    ("paper_sweep.py", ["--dims", "8", "--sparsities", "50"],
     ["_sphere.h5", "_d8_r50.h5", ".md", ".png"]),
])
def test_script_runs(tmp_path, script, extra, suffixes):
    out = str(tmp_path / "run")
    proc = subprocess.run([sys.executable, os.path.join(SCEN, script), "--duration", "0.02",
                           "--out", out, *extra], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for s in suffixes:
        assert os.path.getsize(out + s) > 0, s


def _max_abs_y(template, duration=0.6):
    world = pc.build_world(template, template)
    y = 0.0
    for _ in range(round(duration / 0.01)):
        world.step(1000)
        y = max(y, float(np.abs(world.body_position[:, 1]).max()))
    return y


def test_two_clumps_keep_y_zero():
    """Two P2(16, 30) clumps with the union's mass at h = 3, run through the floor bounce: y
    stays 0 only if the clumps themselves are mirror-symmetric in y. The medial placement
    processes the candidates in orbits of the image's symmetry group (docs/templates.md,
    "Symmetry"), so every sphere has its mirror image and the centred octree gives symmetric
    mass properties at every h. (Before that, 112 of the 1976 spheres had no mirror partner and
    max |y| reached 1.0e-3 m at 0.6 s.)"""
    assert _max_abs_y(pc.p2(3)) < 1e-12


def test_mirror_symmetrised_clump_keeps_y_zero():
    """The same run with P2(16, 30) made mirror-symmetric in y (the union of its spheres and
    their mirror images): the engine keeps the motion in the x-z plane to round-off."""
    t = pc.p2(3)
    p = t.sphere_centers @ np.asarray(t.input_rotation).T + np.asarray(t.input_center_of_mass)
    r = t.sphere_radii
    q = p.copy()
    q[:, 1] *= -1.0
    allp, allr = np.r_[p, q], np.r_[r, r]
    _, idx = np.unique(np.round(np.c_[allp, allr] * 1e9).astype(np.int64), axis=0, return_index=True)
    idx = np.sort(idx)
    cp, cr = allp[idx], allr[idx]
    cp[np.abs(cp[:, 1]) < 1e-12, 1] = 0.0
    sym = cd.Template.from_spheres(cp, cr, pc.SOFT, mass_accuracy=3)
    assert np.allclose(sym.input_rotation, np.eye(3), atol=0) and not np.any(sym.input_center_of_mass)
    assert _max_abs_y(sym) < 1e-12


def _rot(q):
    a, b, c, d = q
    return np.array([[a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
                     [2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)],
                     [2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d]])


def _euler_first_flip(inertia, w, mid, t_end, h=1e-5):
    """First time the body-frame component `mid` of w changes sign from + to -, by RK4 of the
    torque-free Euler equations (linear interpolation inside the step)."""
    i1, i2, i3 = inertia

    def f(w):
        return np.array([(i2 - i3) * w[1] * w[2] / i1, (i3 - i1) * w[2] * w[0] / i2,
                         (i1 - i2) * w[0] * w[1] / i3])

    t = 0.0
    while t < t_end:
        k1 = f(w)
        k2 = f(w + 0.5 * h * k1)
        k3 = f(w + 0.5 * h * k2)
        k4 = f(w + h * k3)
        wn = w + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        if w[mid] >= 0.0 > wn[mid]:
            return t + h * w[mid] / (w[mid] - wn[mid])
        w, t = wn, t + h
    return None


def test_free_clump_flips_about_intermediate_axis():
    """Dzhanibekov effect: a free clump spinning about its intermediate principal axis flips
    at the time the torque-free Euler equations predict for its own principal inertia."""
    tpl = cd.Template.ellipsoid(semi_axes=(3e-3, 2e-3, 1e-3), material=pc.SOFT, dim=10, sparsity=50)
    inertia = np.asarray(tpl.principal_inertia)
    mid = int(np.argsort(inertia)[1])
    w0 = np.full(3, 0.05)          # 1e-3 of the spin on the other two axes
    w0[mid] = 50.0                 # rad/s
    world = cd.World(gravity=(0, 0, 0))
    world.add_body(tpl, position=(0, 0, 0), orientation=(1, 0, 0, 0),
                   angular_velocity=tuple(_rot((1, 0, 0, 0)) @ w0))
    world.dt = 1e-5
    predicted = _euler_first_flip(inertia, w0.copy(), mid, 2.0)
    assert predicted is not None and 0.2 < predicted < 1.0
    t_prev, wb_prev, flip = 0.0, w0, None
    while world.time < 2 * predicted:
        world.step(20)
        wb = _rot(world.body_orientation[0]).T @ world.body_angular_velocity[0]
        if wb_prev[mid] >= 0.0 > wb[mid]:
            flip = t_prev + (world.time - t_prev) * wb_prev[mid] / (wb_prev[mid] - wb[mid])
            break
        t_prev, wb_prev = world.time, wb
    assert flip is not None, "no flip within twice the predicted time"
    assert abs(flip - predicted) < 0.03 * predicted, (flip, predicted)
