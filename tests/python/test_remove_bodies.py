"""world.remove_bodies: lists and NumPy arrays, the renumbering, bad input refused with nothing
removed, and a run that goes on as if far bodies removed had never been there."""
import numpy as np
import pytest

import clumpdem as cd

R = 1e-3


def make(far: bool):
    grain = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2000.0, name="grain")
    w = cd.World(gravity=(0, 0, -9.81))
    w.set_interaction(grain, grain, restitution=0.5, friction=0.5)
    w.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=grain)
    ball = cd.Template.sphere(radius=R, material=grain)
    ids = {}
    if far:
        ids["f0"] = w.add_body(ball, position=(0, 0, 3.0))
    ids["a"] = w.add_body(ball, position=(0, 0, 1.0001 * R), velocity=(0.05, 0, 0))
    if far:
        ids["f1"] = w.add_body(ball, position=(0.2, 0, 2.0), velocity=(0, 0, 0.3))
    ids["b"] = w.add_body(ball, position=(2.0001 * R, 0, 1.0001 * R), velocity=(0.05, 0.05, 0))
    w.set_external_load(ids["b"], force=(-1e-4, 0, 0))
    w.dt = 2e-6
    return w, ids


def test_far_bodies_removed_run_on_bit_for_bit():
    w, ids = make(True)
    ref, _ = make(False)
    w.step(2000)
    ref.step(2000)
    c = w.contacts()
    assert set(c["body"].ravel().tolist()) <= {ids["a"], ids["b"], -1}
    new = w.remove_bodies(np.array([ids["f1"], ids["f0"]], dtype=np.int64))
    assert new.tolist() == [-1, 0, -1, 1]
    assert w.n_bodies == 2 and w.n_spheres == 2
    assert np.array_equal(w.contacts()["force"], ref.contacts()["force"])
    w.step(2000)
    ref.step(2000)
    assert np.array_equal(w.body_position, ref.body_position)
    assert np.array_equal(w.body_velocity, ref.body_velocity)
    assert np.array_equal(w.body_angular_velocity, ref.body_angular_velocity)
    assert w.state_hash() == ref.state_hash()
    # The sliding pair still slides (its friction force is not zero).
    c = w.contacts()
    pair = c["wall"] == -1
    f, n = c["force"][pair][0], c["normal"][pair][0]
    assert np.linalg.norm(f - f.dot(n) * n) == pytest.approx(0.5 * f.dot(n), rel=1e-6)  # sliding: mu F_n


@pytest.mark.parametrize("ids, message", [
    ([0, 7], "no body 7"),
    ([-1], "no body -1"),
    ([1, 2, 1], "given more than once"),
    ([0.0], "must be integers"),
    (np.array([1.0, np.nan]), "must be integers"),
    ([True], "must be integers"),
    ([[0, 1]], "1-d"),
    (np.array([2**40]), "no body 1099511627776"),
])
def test_bad_ids_change_nothing(ids, message):
    w, _ = make(True)
    w.step(10)
    h, n = w.state_hash(), w.n_bodies
    with pytest.raises(ValueError, match=message):
        w.remove_bodies(ids)
    assert w.state_hash() == h and w.n_bodies == n


def test_list_empty_all_and_recording(tmp_path):
    w, ids = make(True)
    w.step(10)
    assert w.remove_bodies([]).tolist() == [0, 1, 2, 3]
    w.record(str(tmp_path / "r.h5"), every=1e-3)
    w.step(1)
    with pytest.raises(ValueError, match="writer has begun"):
        w.remove_bodies([0])
    assert w.n_bodies == 4
    w.close()
    below = np.nonzero(w.body_position[:, 2] < 0.5)[0]
    assert below.tolist() == [ids["a"], ids["b"]]
    assert w.remove_bodies(below).tolist() == [0, -1, 1, -1]
    assert w.body_position[:, 2].min() > 1.0
    w.remove_bodies(range(w.n_bodies))
    assert w.n_bodies == 0 and w.body_position.shape == (0, 3)
    assert w.contacts()["body"].shape[0] == 0
