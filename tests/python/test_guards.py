"""The World's run-time guards from Python (issue 12; docs/python-api.md "Run-time guards"):
RuntimeError on non-finite forces, ValueError for refused starts, RuntimeWarning for the
warnings, SIGINT / SIGTERM during run(), the thread cap, step counts, quaternions, names."""
import os
import re
import signal
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

import clumpdem as cd

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture
def glass():
    return cd.Material(young_modulus=6.3e10, poisson_ratio=0.2, density=2500.0, name="glass")


@pytest.fixture
def floor():
    return cd.Material.rigid("floor")


def trapped_ball(glass, floor, broadphase, zeta=1000.0):
    w = cd.World(gravity=(0, 0, 0), broadphase=broadphase)
    w.set_interaction(glass, floor, damping_ratio=zeta, friction=0.0)
    w.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    w.add_plane(point=(0, 0, 0.0199), normal=(0, 0, -1), material=floor)
    w.add_body(cd.Template.sphere(radius=0.01, material=glass), position=(0, 0, 0.00995), velocity=(0, 0, -0.01))
    w.check_time_step = False
    w.dt = 5 * w.stability_bound
    return w


@pytest.mark.parametrize("broadphase", ["grid", "brute_force"])
def test_non_finite_forces_raise_runtime_error(glass, floor, broadphase):
    w = trapped_ball(glass, floor, broadphase)
    with pytest.warns(RuntimeWarning, match="initial overlaps"):
        with pytest.raises(RuntimeError, match=r"non-finite force on body 0 at step \d+ .*stability bound"):
            w.run(1.0, progress=False)
    assert np.isfinite(w.body_position).all() and np.isfinite(w.body_velocity).all()
    assert 1 < w.step_count < 100000
    off = trapped_ball(glass, floor, broadphase)
    off.check_finite = False
    if broadphase == "brute_force":
        with pytest.warns(RuntimeWarning, match="initial overlaps"):
            off.step(5000)  # goes on, as before the guard
        assert not np.isfinite(off.body_position).all()


def test_damping_in_time_step_bound(glass, floor):
    w = cd.World(gravity=(0, 0, -9.81))
    w.set_interaction(glass, floor, restitution=0.5, friction=0.3)
    w.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    w.add_body(cd.Template.sphere(radius=0.01, material=glass), position=(0, 0, 0.05))
    undamped_dt = w.dt
    for zeta in (50.0, 1000.0, 1e10):
        w.set_interaction(glass, floor, damping_ratio=zeta, friction=0.3)
        assert 0 < w.stability_bound < undamped_dt
        w.dt = undamped_dt
        with pytest.raises(ValueError, match=re.escape(f"damping ratio {zeta:g}")):
            w.step(1)


def test_zero_stability_bound_refused():
    odd = cd.Material(young_modulus=1e300, poisson_ratio=0.3, density=1e-300, name="odd")
    w = cd.World()
    w.add_body(cd.Template.sphere(radius=0.01, material=odd), position=(0, 0, 0))
    with pytest.raises(ValueError, match="stability bound is 0 s"):
        w.step(1)
    with pytest.raises(ValueError, match="no usable time step"):
        w.run(1.0, progress=True)


def test_initial_overlaps(glass, floor):
    ball = cd.Template.sphere(radius=0.01, material=glass)
    w = cd.World(gravity=(0, 0, 0))
    w.set_interaction(glass, glass, restitution=0.5, friction=0.3)
    w.add_body(ball, position=(0, 0, 0))
    w.add_body(ball, position=(0.001, 0, 0))
    with pytest.raises(ValueError, match=r"1 overlapping pair, the largest 1.9 x the smaller radius"):
        w.step(1)
    w.allow_initial_overlap = True
    with pytest.warns(RuntimeWarning, match="1.9 x"):
        w.step(1)
    assert "1.9 x" in w.warnings[0]
    big = cd.Template.sphere(radius=0.03, material=glass)
    w2 = cd.World()
    w2.set_interaction(glass, floor, restitution=0.5, friction=0.3)
    w2.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    w2.add_body(big, position=(0, 0, 0.001))
    with pytest.raises(ValueError, match="body 0 and wall 0"):
        w2.step(1)
    w2.max_initial_overlap = 0.99
    with pytest.warns(RuntimeWarning):
        w2.step(1)


def test_domain_box_and_lost_bodies(glass):
    def make(lost):
        w = cd.World(gravity=(0, 0, -9.81))
        w.add_body(cd.Template.sphere(radius=0.01, material=glass), position=(0, 0, 0))
        w.set_domain(lower=(-1, -1, -0.1), upper=(1, 1, 1), lost=lost)
        w.check_time_step = False
        w.dt = 1e-4
        return w

    w = make("error")
    with pytest.raises(RuntimeError, match="body 0 left the domain box"):
        w.run(0.5)
    assert w.lost_bodies == 1
    w = make("warn")
    with pytest.warns(RuntimeWarning, match="left the domain box"):
        w.run(0.5)
    assert list(w.lost_body_ids) == [0]
    w = make("freeze")
    with pytest.warns(RuntimeWarning, match="frozen there"):
        w.run(0.3)
    at = w.body_position.copy()
    w.run(0.1)
    assert np.array_equal(w.body_position, at) and not w.body_velocity.any()
    with pytest.raises(ValueError, match="lost must be"):
        w.set_domain(lower=(0, 0, 0), upper=(1, 1, 1), lost="remove")


def test_scale_warnings(glass):
    w = cd.World(gravity=(0, 0, -9810))
    w.add_body(cd.Template.sphere(radius=1.0, material=glass), position=(0, 0, 0))
    with pytest.warns(RuntimeWarning) as record:
        w.step(1)
    text = " ".join(str(r.message) for r in record)
    assert "1000 x Earth's" in text and "check the length unit" in text
    quiet = cd.World(gravity=(0, 0, -9810))
    quiet.check_scales = False
    quiet.add_body(cd.Template.sphere(radius=1.0, material=glass), position=(0, 0, 0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        quiet.step(1)


def test_thread_cap():
    with pytest.raises(ValueError, match="exceeds the cap"):
        cd.World(threads=100000)
    w = cd.World()
    with pytest.raises(ValueError, match="exceeds the cap"):
        w.threads = 100000
    assert cd.World.max_threads >= (4 if cd.World.has_openmp else 1)
    if cd.World.has_openmp:
        w.threads = 3  # oversubscribed on 2 cores: allowed


def test_step_counts_quaternions_names(glass):
    w = cd.World()
    w.add_body(cd.Template.sphere(radius=0.01, material=glass), position=(0, 0, 0), orientation=(1e200, 1e200, 0, 0))
    assert np.allclose(w.body_orientation[0], [np.sqrt(0.5), np.sqrt(0.5), 0, 0])
    with pytest.raises(ValueError, match="non-zero quaternion"):
        w.add_body(cd.Template.sphere(radius=0.01, material=glass), position=(1, 0, 0), orientation=(0, 0, 0, 0))
    w.dt = 1e-300
    for progress in (False, True):
        with pytest.raises(ValueError, match=r"1e\+300 steps, more than the limit 2\^53"):
            w.run(1.0, progress=progress)
    with pytest.raises(ValueError, match="NUL byte"):
        cd.Material(young_modulus=1e9, poisson_ratio=0.3, density=1000.0, name="gla\0ss")


CHILD = textwrap.dedent(
    """
    import sys, clumpdem as cd
    m = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0, name="m")
    w = cd.World(gravity=(0, 0, -9.81))
    w.add_body(cd.Template.sphere(radius=0.01, material=m), position=(0, 0, 0))
    w.dt = 1e-6
    w.step(1)
    print("running", flush=True)
    try:
        w.run(1e6, progress=False)
    except BaseException as e:
        print(type(e).__name__, w.step_count, e, flush=True)
        sys.exit(0)
    print("finished", flush=True)
    """
)


@pytest.mark.parametrize("sig, expected", [(signal.SIGINT, "KeyboardInterrupt"), (signal.SIGTERM, "RuntimeError")])
def test_signal_stops_run_at_a_step_boundary(sig, expected):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "bindings", "python"))
    p = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    assert p.stdout.readline().strip() == "running"
    import time

    time.sleep(0.5)
    p.send_signal(sig)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    words = out.split()
    assert words[0] == expected, out
    if expected == "RuntimeError":
        assert "interrupted" in out and "SIGTERM" in out and "writers flushed" in out
    assert int(words[1]) > 1


def test_recording_flushed_when_the_guard_stops_the_run(glass, floor, tmp_path):
    h5py = pytest.importorskip("h5py")
    w = trapped_ball(glass, floor, "grid")
    path = str(tmp_path / "run.h5")
    w.record(path, every=w.dt)  # a frame every step
    with pytest.warns(RuntimeWarning), pytest.raises(RuntimeError, match="non-finite force"):
        w.run(1.0, progress=False)
    # The world (and its writer) is still open: the frames so far are in the file.
    with h5py.File(path, "r", swmr=True, locking=False) as f:  # the writer is still open
        t = f["time"][:]
        assert len(t) == w.step_count + 1 and np.isfinite(t).all()
        assert np.isfinite(f["body/position"][: len(t)]).all()
    w.close()
