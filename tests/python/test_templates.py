"""Clump templates from voxel images, meshes, shapes and sphere lists (issue 3), from Python."""
import math
import struct

import h5py
import numpy as np
import pytest

import clumpdem as cd


@pytest.fixture
def rock():
    return cd.Material(young_modulus=1e7, poisson_ratio=0.25, density=2650.0, name="rock")


def ball_image(n=20):
    x = (np.arange(n) + 0.5) / n * 2 - 1
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    return X**2 + Y**2 + Z**2 <= 1.0


def cube_triangles(a=1.0):
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]) * a
    f = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7),
         (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    return v, f


def write_ascii_stl(path, v, f):
    with open(path, "w") as out:
        out.write("solid cube\n")
        for t in f:
            out.write(" facet normal 0 0 0\n  outer loop\n")
            for i in t:
                out.write(f"   vertex {v[i][0]:.17g} {v[i][1]:.17g} {v[i][2]:.17g}\n")
            out.write("  endloop\n endfacet\n")
        out.write("endsolid cube\n")


def write_binary_stl(path, v, f):
    with open(path, "wb") as out:
        out.write(b"\0" * 80 + struct.pack("<I", len(f)))
        for t in f:
            out.write(struct.pack("<3f", 0, 0, 0))
            for i in t:
                out.write(struct.pack("<3f", *v[i]))
            out.write(b"\0\0")


def test_from_voxels_report_and_mass(rock):
    occ = ball_image(20)
    a = 1e-4
    t = cd.Template.from_voxels(occ, voxel_size=a, material=rock, sparsity=30)
    r = t.report()
    assert r["valid"] and r["n_spheres"] == t.n_spheres > 10
    # Mass properties of the solid (default): voxel-exact.
    assert r["mass_source"] == "solid"
    assert t.mass == pytest.approx(rock.density * occ.sum() * a**3, rel=1e-12)
    assert r["source_volume"] == pytest.approx(occ.sum() * a**3, rel=1e-12)
    assert abs(r["volume_error"]) < 0.2 and r["surface_deviation_rms"] < 3 * a
    assert r["surface_deviation_max"] >= r["surface_deviation_rms"] > 0
    assert t.provenance["source"] == "voxels"
    # The same input gives the same template.
    t2 = cd.Template.from_voxels(occ, voxel_size=a, material=rock, sparsity=30)
    assert np.array_equal(t.sphere_centers, t2.sphere_centers) and np.array_equal(t.sphere_radii, t2.sphere_radii)
    # Counts fall as sparsity grows.
    n = [cd.Template.from_voxels(occ, voxel_size=a, material=rock, sparsity=s).n_spheres for s in (20, 50, 85)]
    assert n[0] > n[1] > n[2]
    # Union mass properties on request.
    tu = cd.Template.from_voxels(occ, voxel_size=a, material=rock, sparsity=30, mass_from="union")
    assert tu.report()["mass_source"] == "union"
    assert tu.mass == pytest.approx(rock.density * tu.report()["clump_volume"], rel=1e-12)


@pytest.mark.parametrize("bad, msg", [
    (np.zeros((4, 4, 4), bool), "empty"),
    (np.ones((4, 4), bool), "3-D"),
    (np.ones((4, 4, 4)) * 0.5, "boolean or integer"),
])
def test_from_voxels_bad_images(rock, bad, msg):
    with pytest.raises(ValueError, match=msg):
        cd.Template.from_voxels(bad, voxel_size=1e-3, material=rock)


@pytest.mark.parametrize("kw, msg", [
    (dict(voxel_size=0.0), "voxel"), (dict(voxel_size=-1e-3), "voxel"), (dict(voxel_size=math.nan), "voxel"),
    (dict(voxel_size=1e-3, sparsity=0.0), "sparsity"), (dict(voxel_size=1e-3, sparsity=101.0), "sparsity"),
    (dict(voxel_size=1e-3, sparsity=math.nan), "sparsity"), (dict(voxel_size=1e-3, algorithm="x"), "algorithm"),
    (dict(voxel_size=1e-3, mass_accuracy=0), "accuracy"),
])
def test_from_voxels_bad_parameters(rock, kw, msg):
    with pytest.raises(ValueError, match=msg):
        cd.Template.from_voxels(ball_image(8), material=rock, **kw)


def test_shapes_have_exact_solid_mass(rock):
    rho = rock.density
    e = cd.Template.ellipsoid(semi_axes=(3e-3, 2e-3, 1e-3), material=rock, dim=16, sparsity=30)
    m = rho * 4 / 3 * math.pi * 3e-3 * 2e-3 * 1e-3
    assert e.mass == pytest.approx(m, rel=1e-12)
    assert sorted(e.principal_inertia) == pytest.approx(
        sorted([m / 5 * (4e-6 + 1e-6), m / 5 * (9e-6 + 1e-6), m / 5 * (9e-6 + 4e-6)]), rel=1e-9)
    b = cd.Template.box(edges=(2e-3, 1e-3, 1e-3), material=rock, dim=16)
    assert b.mass == pytest.approx(rho * 2e-9, rel=1e-12)
    c = cd.Template.cylinder(radius=1e-3, length=4e-3, material=rock, dim=16)
    mc = rho * math.pi * 1e-6 * 4e-3
    assert c.mass == pytest.approx(mc, rel=1e-12)
    assert max(c.principal_inertia) == pytest.approx(mc * (3e-6 + 16e-6) / 12, rel=1e-9)
    s = cd.Template.sphere_clump(radius=0.03, material=rock, dim=16, sparsity=30)
    assert s.report()["source_volume"] == pytest.approx(4 / 3 * math.pi * 0.03**3, rel=1e-12)
    for t in (e, b, c, s):
        r = t.report()
        assert r["valid"] and abs(r["volume_error"]) < 0.25 and all(abs(x) < 0.35 for x in r["inertia_error"])
    with pytest.raises(ValueError):
        cd.Template.ellipsoid(semi_axes=(1e-3, -1e-3, 1e-3), material=rock)


def test_from_mesh_stl_and_errors(rock, tmp_path):
    v, f = cube_triangles(1.0)
    write_ascii_stl(tmp_path / "cube.stl", v, f)
    write_binary_stl(tmp_path / "cube_bin.stl", v, f)
    a = cd.Template.from_mesh(str(tmp_path / "cube.stl"), material=rock, dim=8, scale=1e-3, sparsity=50)
    b = cd.Template.from_mesh(str(tmp_path / "cube_bin.stl"), material=rock, dim=8, scale=1e-3, sparsity=50)
    assert a.mass == pytest.approx(rock.density * 1e-9, rel=1e-12)
    assert np.array_equal(a.sphere_centers, b.sphere_centers)
    assert a.principal_inertia == pytest.approx([a.mass * 2e-6 / 12] * 3, rel=1e-9)
    # An open mesh: one triangle removed.
    write_ascii_stl(tmp_path / "open.stl", v, f[:-1])
    with pytest.raises(ValueError, match="not closed"):
        cd.Template.from_mesh(str(tmp_path / "open.stl"), material=rock)
    with pytest.raises(ValueError, match="missing.stl"):
        cd.Template.from_mesh(str(tmp_path / "missing.stl"), material=rock)


def test_union_of_spheres(rock):
    # Two equal spheres at distance d: union volume 2 V - lens, lens = pi (4r + d)(2r - d)^2 / 12.
    r, d = 1e-3, 1e-3
    t = cd.Template.from_spheres([[0, 0, 0], [d, 0, 0]], [r, r], rock, mass_accuracy=7)
    v = 2 * 4 / 3 * math.pi * r**3 - math.pi * (4 * r + d) * (2 * r - d) ** 2 / 12
    rep = t.report()
    assert rep["mass_source"] == "union"
    assert abs(rep["clump_volume"] - v) <= rep["clump_volume_error_bound"]
    assert t.mass == pytest.approx(rock.density * v, rel=2e-3)
    naive = cd.Template.from_spheres([[0, 0, 0], [d, 0, 0]], [r, r], rock, mass_from="naive_sum")
    assert naive.mass == pytest.approx(rock.density * 2 * 4 / 3 * math.pi * r**3, rel=1e-12)
    # Coincident spheres are one sphere.
    one = cd.Template.from_spheres([[0, 0, 0], [0, 0, 0]], [r, r], rock, mass_accuracy=6)
    assert one.mass == pytest.approx(rock.density * 4 / 3 * math.pi * r**3, rel=1e-2)
    with pytest.raises(ValueError, match="all of mass="):
        cd.Template.from_spheres([[0, 0, 0]], [r], rock, mass=1.0)


def test_save_load_and_exports(rock, tmp_path):
    t = cd.Template.ellipsoid(semi_axes=(3e-3, 2e-3, 1e-3), material=rock, dim=12, sparsity=40)
    p = tmp_path / "grain.clump.h5"
    t.save(str(p))
    u = cd.Template.load(str(p))
    assert np.array_equal(u.sphere_centers, t.sphere_centers) and np.array_equal(u.sphere_radii, t.sphere_radii)
    assert u.mass == t.mass and np.array_equal(u.principal_inertia, t.principal_inertia)
    assert np.array_equal(u.input_rotation, t.input_rotation)
    assert u.provenance == t.provenance
    ru, rt = u.report(), t.report()
    assert ru.keys() == rt.keys() and all(np.array_equal(ru[k], rt[k]) for k in rt)
    assert u.material.name == "rock" and u.material.density == rock.density
    with h5py.File(p, "r") as f:
        assert f.attrs["format"] == b"clumpdem-template" and f["sphere_centers"].shape == (t.n_spheres, 3)
    # Corrupt and foreign files: clear errors.
    (tmp_path / "junk.h5").write_bytes(b"not hdf5 at all")
    with pytest.raises(ValueError, match="junk.h5"):
        cd.Template.load(str(tmp_path / "junk.h5"))
    with h5py.File(tmp_path / "other.h5", "w", libver=("v110", "v110")) as f:
        f["x"] = 1
    with pytest.raises(ValueError, match="not a clumpdem template file"):
        cd.Template.load(str(tmp_path / "other.h5"))
    # An HDF5 file of the layout without metadata checksums is refused before libhdf5 decodes it.
    with h5py.File(tmp_path / "old-layout.h5", "w") as f:
        f["x"] = 1
    with pytest.raises(ValueError, match="superblock is version 0.*upgrade_template.py"):
        cd.Template.load(str(tmp_path / "old-layout.h5"))
    with pytest.raises(ValueError, match="no such file"):
        cd.Template.load(str(tmp_path / "none.h5"))
    # Exports parse back to the spheres.
    t.export_yade(str(tmp_path / "y.txt"))
    t.export_liggghts(str(tmp_path / "l.txt"))
    y = np.loadtxt(tmp_path / "y.txt", comments="#")
    lg = np.loadtxt(tmp_path / "l.txt", comments="#")
    assert y.shape == (t.n_spheres, 5) and np.allclose(y[:, :3], t.sphere_centers, rtol=0, atol=1e-15)
    assert np.allclose(lg[:, 3], t.sphere_radii, rtol=1e-15) and np.all(y[:, 4] == 0)


def test_image_readers(tmp_path):
    from PIL import Image

    occ = ball_image(10)
    np.save(tmp_path / "g.npy", occ)
    assert np.array_equal(cd.io.read_npy(tmp_path / "g.npy"), occ)
    (occ.astype(np.uint8) * 255).tofile(tmp_path / "g.raw")
    assert np.array_equal(cd.io.read_raw(tmp_path / "g.raw", shape=occ.shape), occ)
    with pytest.raises(ValueError, match="needs 1001"):
        cd.io.read_raw(tmp_path / "g.raw", shape=(10, 10, 10), offset=1)
    with h5py.File(tmp_path / "g.h5", "w") as f:
        f["scan/grey"] = occ.astype(np.uint16) * 1000
    assert np.array_equal(cd.io.read_hdf5(tmp_path / "g.h5", "scan/grey", threshold=500), occ)
    with pytest.raises(ValueError, match="no dataset"):
        cd.io.read_hdf5(tmp_path / "g.h5", "nope")
    # Slices: one image per z, rows = y, columns = x.
    for k in range(occ.shape[2]):
        Image.fromarray((occ[:, :, k].T * 255).astype(np.uint8)).save(tmp_path / f"s{k:03d}.png")
        Image.fromarray((occ[:, :, k].T * 255).astype(np.uint8)).save(tmp_path / f"t{k:03d}.tif")
    assert np.array_equal(cd.io.read_slices(str(tmp_path / "s*.png")), occ)
    assert np.array_equal(cd.io.read_slices(str(tmp_path / "t*.tif")), occ)
    with pytest.raises(ValueError, match="no slice files"):
        cd.io.read_slices(str(tmp_path / "none*.png"))
    with pytest.raises(ValueError, match="empty"):
        cd.io.to_occupancy(np.zeros((3, 3, 3)))


def test_generated_clump_moves_in_a_world(rock):
    # A clump of many spheres falls on a floor and comes to rest upright-ish: no crash, finite state.
    steel = cd.Material(young_modulus=1e9, poisson_ratio=0.3, density=7800.0)
    t = cd.Template.ellipsoid(semi_axes=(3e-3, 2e-3, 1e-3), material=rock, dim=10, sparsity=50)
    w = cd.World(gravity=(0, 0, -9.81))
    w.set_interaction(rock, rock, restitution=0.5, friction=0.5)
    w.set_interaction(rock, steel, restitution=0.5, friction=0.5)
    w.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=steel)
    w.add_body(t, position=(0, 0, 0.01), angular_velocity=(3, 1, 0))
    w.run(duration=0.15)
    assert np.isfinite(w.body_position).all() and 0 < w.body_position[0, 2] < 4e-3
