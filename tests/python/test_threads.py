"""World(threads=...) and World.vector_kernels give the same trajectory bit for bit (issue 5), and
stage timers add up."""
import numpy as np
import pytest

import clumpdem as cd


def settle(threads, vector_kernels=True):
    mat = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0, name="glass")
    w = cd.World(threads=threads)
    w.vector_kernels = vector_kernels
    w.set_interaction(mat, mat, restitution=0.5, friction=0.5)
    a = 2.2e-3
    w.add_box(lower=(0, 0, 0), upper=(16 * a, 16 * a, 0.1), material=mat)
    ball = cd.Template.sphere(radius=1e-3, material=mat)
    rng = np.random.default_rng(3)
    for k in range(5):
        for j in range(16):
            for i in range(16):
                w.add_body(ball, position=((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a),
                           velocity=rng.uniform(-0.01, 0.01, 3))
    w.dt = 5e-6
    w.step(3000)
    return w


@pytest.mark.skipif(not cd.World.has_openmp, reason="built without OpenMP")
def test_two_threads_bit_identical():
    one, two = settle(1), settle(2)
    assert two.threads == 2
    assert len(one.contacts()["body"]) > 100
    for name in ("body_position", "body_velocity", "body_orientation", "body_angular_velocity"):
        assert np.array_equal(getattr(one, name), getattr(two, name)), name


def test_threads_validated_and_stage_times():
    with pytest.raises(ValueError, match="threads must be >= 1"):
        cd.World(threads=0)
    w = settle(1)
    st = w.stage_times
    assert st["steps"] == 3000
    assert set(st) == {"bodies", "broadphase", "neighbor_lists", "contacts", "output", "guards", "steps"}
    assert all(st[k] >= 0.0 for k in st) and st["bodies"] > 0.0 and st["contacts"] > 0.0
    w.reset_stage_times()
    assert w.stage_times["steps"] == 0


def test_vector_kernels_bit_identical():
    assert cd.World.vector_kernel_isa in ("avx512", "avx2", "")
    if not cd.World.vector_kernel_isa:
        pytest.skip("no AVX-512 or AVX2 here: the scalar path only")
    scalar, vector = settle(1, vector_kernels=False), settle(1)
    assert vector.vector_kernels and not scalar.vector_kernels
    assert len(vector.contacts()["body"]) > 100
    for name in ("body_position", "body_velocity", "body_orientation", "body_angular_velocity"):
        assert np.array_equal(getattr(scalar, name), getattr(vector, name)), name


def test_default_threads_from_the_environment(monkeypatch):
    monkeypatch.delenv("CLUMPDEM_THREADS", raising=False)
    assert cd.World().threads == 1
    monkeypatch.setenv("CLUMPDEM_THREADS", "2")
    assert cd.World().threads == 2
    assert cd.World(threads=1).threads == 1  # an explicit count wins
    monkeypatch.setenv("CLUMPDEM_THREADS", "many")
    with pytest.raises(ValueError, match=r"CLUMPDEM_THREADS = many is not a thread count"):
        cd.World()
