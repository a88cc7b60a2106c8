"""HDF5 files from Python: record() refuses an existing file, NUL bytes in paths are refused,
a killed recording opens for SWMR reading (and plainly after h5clear), crafted template files
give ValueError, and version-1 templates are refused with the converter
tools/upgrade_template.py, which turns them into loadable version-2 files."""
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

import clumpdem as cd

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
UPGRADE = os.path.join(ROOT, "tools", "upgrade_template.py")


@pytest.fixture
def rock():
    return cd.Material(young_modulus=1e7, poisson_ratio=0.25, density=2650.0, name="rock")


@pytest.fixture
def grain(rock):
    return cd.Template.ellipsoid(semi_axes=(3e-3, 2e-3, 1e-3), material=rock, dim=10, sparsity=40)


def small_world(rock):
    w = cd.World()
    w.add_body(cd.Template.sphere(radius=1e-3, material=rock), position=(0, 0, 0.01))
    return w


def test_record_refuses_an_existing_file(rock, grain, tmp_path):
    tpl = tmp_path / "grain.clump.h5"
    grain.save(str(tpl))
    before = tpl.read_bytes()
    w = small_world(rock)
    with pytest.raises(ValueError, match="already exists.*overwrite=True"):
        w.record(str(tpl), every=1e-3)
    assert tpl.read_bytes() == before  # the template file is untouched
    assert cd.Template.load(str(tpl)).n_spheres == grain.n_spheres
    w.record(str(tpl), every=1e-3, overwrite=True)
    w.step(3)
    w.close()
    with h5py.File(tpl, "r") as f:
        assert f.attrs["format"] == "clumpdem-trajectory" and len(f["time"]) >= 1


def test_nul_bytes_in_paths_are_refused(rock, grain, tmp_path):
    bad = str(tmp_path / "a\0b.h5")
    with pytest.raises(ValueError, match="NUL byte"):
        small_world(rock).record(bad, every=1e-3)
    with pytest.raises(ValueError, match="NUL byte"):
        grain.save(bad)
    with pytest.raises(ValueError, match="NUL byte"):
        cd.Template.load(bad)
    assert not (tmp_path / "a").exists()


# A recording child: 50 spheres, a frame every step, into the file sys.argv[1].
RECORDING = """
import clumpdem as cd
m = cd.Material(young_modulus=1e7, poisson_ratio=0.25, density=2650.0, name="rock")
w = cd.World()
w.set_interaction(m, m, restitution=0.5)
for i in range(50):
    w.add_body(cd.Template.sphere(radius=1e-3, material=m), position=(0.003 * i, 0, 0.01))
w.dt = 1e-5
w.record(sys.argv[1], every=1e-5)
"""

KILLED_RECORDING = "import os, signal, sys\n" + RECORDING + """w.step(99)  # frames 0 .. 99
os.kill(os.getpid(), signal.SIGKILL)
"""


def test_killed_recording_opens_for_swmr_reading(tmp_path):
    """A recording whose process died keeps HDF5's "open for writing" flags: a plain open is
    refused, swmr=True opens it with every frame; `h5clear -s --increment=0` makes it a plain
    file, while `h5clear -s` alone cuts the file to the end recorded when the run began."""
    p = tmp_path / "killed.h5"
    r = subprocess.run([sys.executable, "-c", KILLED_RECORDING, str(p)], capture_output=True, text=True)
    assert r.returncode == -signal.SIGKILL, r.stderr
    with pytest.raises(OSError, match="h5clear"):
        h5py.File(p, "r")

    def frames(f):
        T = f["time"].shape[0]
        assert np.array_equal(f["step"][:T], np.arange(T))
        x = f["body/position"][:T]
        assert np.all(np.diff(x[:, :, 2], axis=0) < 0)  # falling, every frame written
        return T, x

    with h5py.File(p, "r", swmr=True) as f:
        T, x = frames(f)
    assert T == 100
    if shutil.which("h5clear") is None:
        pytest.skip("h5clear (Debian package hdf5-tools) is not installed")
    fixed = tmp_path / "fixed.h5"
    shutil.copy(p, fixed)
    subprocess.run(["h5clear", "-s", "--increment=0", str(fixed)], check=True)
    with h5py.File(fixed, "r") as f:
        T2, x2 = frames(f)
    assert T2 == T and np.array_equal(x2, x)
    cut = tmp_path / "cut.h5"
    shutil.copy(p, cut)
    subprocess.run(["h5clear", "-s", str(cut)], check=True)
    assert cut.stat().st_size < p.stat().st_size / 10


LIVE_RECORDING = "import sys, time\n" + RECORDING + """w.step(1)
print("recording", flush=True)
for k in range(1000):
    w.step(1)
    time.sleep(0.002)
w.close()
"""


def test_a_running_recording_reads_with_swmr(tmp_path):
    """While the run goes on, swmr=True opens the file (a plain open is refused) and refresh()
    shows new complete frames."""
    p = tmp_path / "live.h5"
    proc = subprocess.Popen([sys.executable, "-c", LIVE_RECORDING, str(p)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline() == "recording\n"
        with pytest.raises(OSError, match="already open for write"):
            h5py.File(p, "r")
        seen = []
        with h5py.File(p, "r", swmr=True) as f:
            for _ in range(5):
                f["time"].refresh()
                T = f["time"].shape[0]
                f["step"].refresh()
                f["body/position"].refresh()
                assert np.array_equal(f["step"][:T], np.arange(T))
                z = f["body/position"][:T, :, 2]
                assert np.all(np.diff(z, axis=0) < 0)  # every frame written
                seen.append(T)
                time.sleep(0.1)
        assert seen[-1] > seen[0] >= 2
    finally:
        assert proc.wait(timeout=60) == 0
    with h5py.File(p, "r") as f:
        assert f["time"].shape == (1002,)


def test_closed_recording_opens_plainly(rock, tmp_path):
    p = tmp_path / "run.h5"
    w = small_world(rock)
    w.record(str(p), every=1e-3)
    w.step(3)
    w.close()
    with h5py.File(p, "r") as f:  # no swmr, no locking flag
        assert f.attrs["format"] == "clumpdem-trajectory" and f["time"].shape == (1,)
        assert f.id.get_create_plist().get_version()[0] == 3  # superblock version 3 (1.10 format)


def test_strings_are_fixed_length(grain, tmp_path):
    p = tmp_path / "g.clump.h5"
    grain.save(str(p))
    with h5py.File(p, "r") as f:
        for obj, name in (("/", "format"), ("/", "units"), ("material", "name"), ("report", "mass_source")):
            tid = f[obj].attrs.get_id(name).get_type()
            assert isinstance(tid, h5py.h5t.TypeStringID) and not tid.is_variable_str(), name
        assert f.attrs["format_version"] == 2
        assert len(f["provenance"].attrs) == 0
        keys = [k.decode() for k in f["provenance/key"][()]]
        values = [v.decode() for v in f["provenance/value"][()]]
    assert dict(zip(keys, values)) == grain.provenance


@pytest.mark.parametrize("case", ["valid100", "valid8", "version64", "name2vlen", "hugedims"])
def test_crafted_template_files_are_value_errors(grain, tmp_path, case):
    """The crafted files of issue 12, made with h5py: each crashed or overflowed the old reader."""
    p = tmp_path / f"{case}.clump.h5"
    grain.save(str(p))
    with h5py.File(p, "r+") as f:
        if case == "valid100":
            f["report"].attrs["valid"] = np.ones(100, np.int64)
        elif case == "valid8":
            f["report"].attrs["valid"] = np.ones(8, np.int64)
        elif case == "version64":
            f.attrs["format_version"] = np.full(64, 2, np.int32)
        elif case == "name2vlen":
            f["material"].attrs.create("name", ["rock", "sand"], dtype=h5py.string_dtype())
        else:
            del f["sphere_radii"]
            f.create_dataset("sphere_radii", shape=(1 << 40,), dtype=np.float64)
    with pytest.raises(ValueError, match=f"{case}.clump.h5"):
        cd.Template.load(str(p))


def downgrade(src, dst):
    """Rewrites a version-2 template in the version-1 layout (what clumpdem wrote before)."""
    with h5py.File(src, "r") as a, h5py.File(dst, "w") as b:
        def copy(sa, sb):
            for k, v in sa.attrs.items():
                if isinstance(v, bytes):
                    sb.attrs[k] = v.decode()  # h5py: variable-length UTF-8
                else:
                    sb.attrs.create(k, v, dtype=sa.attrs.get_id(k).dtype)
        copy(a, b)
        b.attrs.create("format_version", 1, dtype=np.int32)
        for name in ("sphere_centers", "sphere_radii"):
            b[name] = a[name][()]
        for g in ("material", "report"):
            copy(a[g], b.create_group(g))
        pg = b.create_group("provenance")
        for k, v in zip(a["provenance/key"][()], a["provenance/value"][()]):
            pg.attrs[k.decode()] = v.decode()


def test_version1_files_are_refused_and_convert(grain, tmp_path):
    v2 = tmp_path / "new.clump.h5"
    grain.save(str(v2))
    v1 = tmp_path / "old.clump.h5"
    downgrade(v2, v1)
    with pytest.raises(ValueError, match="superblock is version 0.*upgrade_template.py"):
        cd.Template.load(str(v1))
    out = tmp_path / "upgraded.clump.h5"
    r = subprocess.run([sys.executable, UPGRADE, str(v1), str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    u = cd.Template.load(str(out))
    assert np.array_equal(u.sphere_centers, grain.sphere_centers)
    assert np.array_equal(u.sphere_radii, grain.sphere_radii)
    assert u.mass == grain.mass and np.array_equal(u.principal_inertia, grain.principal_inertia)
    assert np.array_equal(u.input_rotation, grain.input_rotation)
    assert u.provenance == grain.provenance and u.material.name == "rock"
    ru, rg = u.report(), grain.report()
    assert ru.keys() == rg.keys() and all(np.array_equal(ru[k], rg[k]) for k in rg)
    # The converter refuses an existing output and a file that is not version 1.
    r = subprocess.run([sys.executable, UPGRADE, str(v1), str(out)], capture_output=True, text=True)
    assert r.returncode != 0 and "already exists" in r.stderr
    r = subprocess.run([sys.executable, UPGRADE, str(v2), str(tmp_path / "x.h5")], capture_output=True, text=True)
    assert r.returncode != 0 and "nothing to convert" in r.stderr
