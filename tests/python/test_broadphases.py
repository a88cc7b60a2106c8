"""Every broadphase back end gives the same simulation, bit for bit.

A small settling scene (settle_spheres' pattern: spheres on a lattice in a box of five planes,
here 4 x 4 x 3, packed slightly overlapping and thrown about so that contacts form, break and
the neighbour lists are rebuilt many times) is run with each broadphase name; body positions
and velocities after a few hundred steps must be identical to the brute force's, not merely
close: the World derives its contact lists from the broadphase's pair set alone.
"""
from __future__ import annotations

import numpy as np
import pytest

import clumpdem as cd
from clumpdem import _core

SPACING = 1.98e-3  # a little less than 2 R: neighbours start in contact
RADIUS = 1e-3
NX, NZ = 4, 3
STEPS = 400


def build(broadphase: str, seed: int = 7) -> cd.World:
    mat = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0, name="glass")
    world = cd.World(gravity=(0, 0, -9.81), broadphase=broadphase)
    world.set_interaction(mat, mat, restitution=0.5, friction=0.5)
    length = NX * SPACING + 0.5e-3
    world.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=mat)
    world.add_plane(point=(0, 0, 0), normal=(1, 0, 0), material=mat)
    world.add_plane(point=(length, 0, 0), normal=(-1, 0, 0), material=mat)
    world.add_plane(point=(0, 0, 0), normal=(0, 1, 0), material=mat)
    world.add_plane(point=(0, length, 0), normal=(0, -1, 0), material=mat)
    ball = cd.Template.sphere(radius=RADIUS, material=mat)
    rng = np.random.default_rng(seed)
    for k in range(NZ):
        for j in range(NX):
            for i in range(NX):
                pos = ((i + 0.5) * SPACING + 0.1e-3, (j + 0.5) * SPACING + 0.1e-3, (k + 0.5) * SPACING)
                world.add_body(ball, position=pos, velocity=rng.uniform(-0.3, 0.3, 3))
    world.dt = 5e-6
    world.skin = 1e-4
    return world


def run(broadphase: str):
    world = build(broadphase)
    world.step(STEPS)
    return world


def test_names_known():
    names = _core.broadphase_names()
    for name in ("bullet", "bullet_sap", "grid", "brute_force"):
        assert name in names
    with pytest.raises(ValueError, match="unknown broadphase"):
        cd.World(broadphase="no_such_thing")


@pytest.fixture(scope="module")
def reference():
    return run("brute_force")


def test_reference_scene_is_busy(reference):
    # The scene must exercise the broadphase: contacts and several neighbour rebuilds.
    assert reference.neighbor_rebuilds >= 5
    assert len(reference.contacts()["wall"]) > 0


@pytest.mark.parametrize("name", [n for n in _core.broadphase_names() if n != "brute_force"])
def test_same_trajectory_bit_for_bit(name, reference):
    world = run(name)
    assert world.neighbor_rebuilds == reference.neighbor_rebuilds
    np.testing.assert_array_equal(world.body_position, reference.body_position)
    np.testing.assert_array_equal(world.body_velocity, reference.body_velocity)


def test_ode_names_when_built():
    names = _core.broadphase_names()
    if "ode" not in names:
        pytest.skip("built without the ODE plugin")
    assert "ode_sap" in names
    assert cd.World(broadphase="ode").broadphase == "ode_hash"
    assert cd.World(broadphase="ode_sap").broadphase == "ode_sap"
    assert cd.World(broadphase="grid").broadphase == "grid"


def test_time_broadphase_helper():
    lower = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    upper = lower + 1.0
    for name in _core.broadphase_names():
        seconds, pairs = _core.time_broadphase(name, lower, upper, 2)
        assert pairs == 1, name
        assert seconds >= 0.0


def test_broadphase_benchmark_runs_tiny():
    # Smoke test of scenarios/benchmarks/broadphase.py at a tiny size (no timing asserted).
    import os
    import subprocess
    import sys

    script = os.path.join(os.path.dirname(__file__), "..", "..", "scenarios", "benchmarks", "broadphase.py")
    out = subprocess.run([sys.executable, script, "--nx", "6", "--nz", "2", "--repeats", "1"],
                         capture_output=True, text=True, check=True).stdout
    assert "fastest:" in out
    for name in _core.broadphase_names():
        assert name in out
