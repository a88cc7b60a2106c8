"""Readers and resource limits of the template factory (issue 12): mesh files with odd names
and bytes, voxel image readers that turn every fault into a ValueError naming the file, memory
estimates refused up front, progress and interruption of long generations."""
import os
import signal
import struct
import threading
import time

import h5py
import numpy as np
import pytest

import clumpdem as cd

CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_F = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7),
          (2, 7, 6), (3, 0, 4), (3, 4, 7)]


@pytest.fixture
def rock():
    return cd.Material(young_modulus=1e7, poisson_ratio=0.25, density=2650.0, name="rock")


def facets():
    out = ""
    for t in CUBE_F:
        out += " facet normal 0 0 0\n  outer loop\n"
        for i in t:
            out += "   vertex {} {} {}\n".format(*CUBE_V[i])
        out += "  endloop\n endfacet\n"
    return out


# --- mesh files ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["solid", "solid x", "SOLID x", "endsolid", ""])
def test_ascii_stl_named_like_a_keyword(rock, tmp_path, name):
    p = tmp_path / "named.stl"
    p.write_text(f"solid {name}\n{facets()}endsolid {name}\n")
    t = cd.Template.from_mesh(str(p), material=rock, dim=8, progress=False)
    assert t.n_spheres > 0


def test_mesh_with_non_utf8_bytes_gives_the_readers_error(rock, tmp_path):
    p = tmp_path / "bad.stl"
    p.write_bytes(b"solid x\n facet normal 0 0 \xff\xfe 1\n")
    with pytest.raises(ValueError, match=r"malformed number '\\xff\\xfe'") as e:
        cd.Template.from_mesh(str(p), material=rock)
    assert str(p) in str(e.value)
    q = tmp_path / "bad.obj"
    q.write_bytes(b"v 0 0 0\nv 1 \xc3( 0\n")
    with pytest.raises(ValueError, match=r"OBJ line 2: malformed number '\\xc3\('"):
        cd.Template.from_mesh(str(q), material=rock)


def test_mesh_path_with_nul_byte(rock, tmp_path):
    with pytest.raises(ValueError, match="NUL byte"):
        cd.Template.from_mesh(str(tmp_path / "a\0b.stl"), material=rock)


def test_binary_stl_header_counts_and_nonfinite(rock, tmp_path):
    p = tmp_path / "huge.stl"
    p.write_bytes(b"\0" * 80 + struct.pack("<I", 0xFFFFFFFF) + b"\0" * 50)
    with pytest.raises(ValueError, match="truncated binary STL: the header announces 4294967295 triangles"):
        cd.Template.from_mesh(str(p), material=rock)
    rec = struct.pack("<3f", 0, 0, 0) + struct.pack("<3f", float("nan"), 0, 0) + struct.pack("<6f", 1, 0, 0, 0, 1, 0)
    p.write_bytes(b"\0" * 80 + struct.pack("<I", 1) + rec + b"\0\0")
    with pytest.raises(ValueError, match="non-finite coordinate"):
        cd.Template.from_mesh(str(p), material=rock)


def test_obj_indices_and_long_lines(rock, tmp_path):
    p = tmp_path / "m.obj"
    for text, msg in [("v 0 0 0\nv 1 0 0\nf -1 -2 -3\n", "face index -3 out of range"),
                      ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", "face index 7 out of range"),
                      ("v 0 0 nan\n", "malformed number 'nan'"),
                      ("# " + "x" * (1 << 20) + "\n", "OBJ line 1 is 1048578 bytes long")]:
        p.write_text(text)
        with pytest.raises(ValueError, match=msg):
            cd.Template.from_mesh(str(p), material=rock)


def test_spike_obj_bounded_or_refused_with_estimate(rock, tmp_path):
    # The 172-byte OBJ of issue 12: a unit cube with one vertex at z = 9e5 (17 GB before). Its
    # work is bounded by its size (the quality report samples the clump at most 256 times as
    # often as the source; at the default dim 16, 360 MB and 5 s here): it is built, the report
    # shows the clump's absurd volume, and a smaller max_memory refuses it up front with the
    # estimate.
    p = tmp_path / "spike.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 900000\nv 0 1 1\n"
                 "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n")
    t0 = time.monotonic()
    t = cd.Template.from_mesh(str(p), material=rock, dim=8, progress=False)  # 0.8 s (dim 16: 4.6 s)
    assert time.monotonic() - t0 < 60  # minutes before the bound, and under ASan about 10 s
    assert t.report()["volume_error"] > 1e6
    with pytest.raises(ValueError, match=r"needs about .* GiB .* more than max_memory = 0.0931323 GiB"):
        cd.Template.from_mesh(str(p), material=rock, progress=False, max_memory=1e8)


# --- resource limits, progress, interruption -----------------------------------------------

def test_large_sphere_clump_refused_up_front(rock):
    # Refused before anything is allocated: the message carries the estimate (not a MemoryError).
    for dim in (400, 1024):
        with pytest.raises(ValueError, match=rf"{dim} x {dim} x {dim} voxel grid .* needs about [0-9.]+ GiB"):
            cd.Template.sphere_clump(radius=0.01, material=rock, dim=dim, sparsity=0.01)
    with pytest.raises(ValueError, match="max_memory = 0.000931323 GiB"):
        cd.Template.sphere_clump(radius=0.01, material=rock, dim=40, max_memory=1e6)
    with pytest.raises(ValueError, match="max_memory must be a positive"):
        cd.Template.box(edges=(1, 1, 1), material=rock, max_memory=-1)
    # A huge broadcast view is refused before it is copied.
    with pytest.raises(ValueError, match="voxel grid"):
        cd.Template.from_voxels(np.broadcast_to(True, (100000, 100000, 100000)), voxel_size=1e-3, material=rock)


def test_progress_callback_fractions(rock):
    seen = []
    t = cd.Template.sphere_clump(radius=0.01, material=rock, dim=24, progress=seen.append)
    assert t.n_spheres > 0
    assert seen[0] == 0.0 and seen[-1] == 1.0
    assert seen == sorted(seen)
    # The same template as without progress.
    u = cd.Template.sphere_clump(radius=0.01, material=rock, dim=24, progress=False)
    assert np.array_equal(t.sphere_radii, u.sphere_radii)
    with pytest.raises(ValueError, match="progress must be"):
        cd.Template.sphere_clump(radius=0.01, material=rock, dim=8, progress=3)


def test_progress_bar_on_request(rock, capsys):
    cd.Template.box(edges=(1, 2, 3), material=rock, dim=12, progress=True)
    err = capsys.readouterr().err
    assert "template [" in err and "100.0 %" in err and err.endswith("\n")


def test_callback_cancels_or_raises(rock):
    calls = []

    def stop(f):
        calls.append(f)
        return f < 0.3

    with pytest.raises(RuntimeError, match="template generation cancelled"):
        cd.Template.sphere_clump(radius=0.01, material=rock, dim=60, progress=stop)
    assert calls[-1] >= 0.3 and all(f < 0.3 for f in calls[:-1])

    def boom(f):
        if f > 0.5:
            raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        cd.Template.sphere_clump(radius=0.01, material=rock, dim=60, progress=boom)
    # Nothing is left behind: a normal generation still works.
    assert cd.Template.sphere_clump(radius=0.01, material=rock, dim=16, progress=False).n_spheres > 0


def test_sigint_interrupts_a_long_generation(rock):
    armed = threading.Event()

    def handler(signum, frame):
        if armed.is_set():
            raise KeyboardInterrupt

    old = signal.signal(signal.SIGINT, handler)
    try:
        armed.set()
        timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
        t0 = time.monotonic()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            cd.Template.sphere_clump(radius=0.01, material=rock, dim=120, sparsity=1, progress=False)
        elapsed = time.monotonic() - t0
        armed.clear()
        timer.join()
        assert elapsed < 3.0, elapsed
    finally:
        armed.clear()
        signal.signal(signal.SIGINT, old)


# --- voxel image readers ------------------------------------------------------------------

def test_read_npy_faults(tmp_path):
    good = np.zeros((4, 5, 6), bool)
    good[1:3, 1:4, 1:5] = True
    p = tmp_path / "g.npy"
    np.save(p, good)
    assert np.array_equal(cd.io.read_npy(p), good)
    np.save(tmp_path / "f.npy", np.asfortranarray(good.astype(np.uint8)))
    assert np.array_equal(cd.io.read_npy(tmp_path / "f.npy"), good)
    raw = p.read_bytes()
    bad = tmp_path / "bad.npy"
    cases = {
        "truncated header": raw[:20],
        "truncated magic": raw[:5],
        "not npy": b"hello world" * 20,
        "truncated data": raw[:-10],
        "bad header": raw[:10] + b"{'descr': '<u1', 'fortran_order': False, 'shape': (4, 5," + b" " * 60 + b"\n",
    }
    for what, data in cases.items():
        bad.write_bytes(data)
        with pytest.raises(ValueError, match=str(bad).replace("\\", "\\\\")):
            cd.io.read_npy(bad)
    # A huge shape in a small file: refused before anything is allocated.
    hdr = "{'descr': '|b1', 'fortran_order': False, 'shape': (100000, 100000, 100000), }"
    hdr += " " * (118 - len(hdr)) + "\n"
    bad.write_bytes(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(hdr)) + hdr.encode() + b"\0" * 100)
    with pytest.raises(ValueError, match=r"declares shape \(100000, 100000, 100000\) .* holds only 100 bytes"):
        cd.io.read_npy(bad)
    # A header length beyond the file (a 2 GB read before) or beyond NumPy's limit.
    bad.write_bytes(b"\x93NUMPY\x02\x00" + struct.pack("<I", 0x7BE90076) + b"{'descr': '|b1', 'for")
    with pytest.raises(ValueError, match=r"header declares 2078867574 bytes but the file holds only 21 after"):
        cd.io.read_npy(bad)
    bad.write_bytes(b"\x93NUMPY\x02\x00" + struct.pack("<I", 20000) + b" " * 20000)
    with pytest.raises(ValueError, match=r"header declares 20000 bytes \(at most 10000"):
        cd.io.read_npy(bad)
    np.save(bad, np.array([None, 1, 2], dtype=object).reshape(3, 1, 1), allow_pickle=True)
    with pytest.raises(ValueError, match="dtype"):
        cd.io.read_npy(bad)
    np.save(bad, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="3-D"):
        cd.io.read_npy(bad)
    np.save(bad, np.ones((2, 2, 2), np.complex64))
    with pytest.raises(ValueError, match="dtype"):
        cd.io.read_npy(bad)
    with pytest.raises(ValueError, match="max_bytes"):
        cd.io.read_npy(p, max_bytes=10)
    with pytest.raises(ValueError, match="NUL"):
        cd.io.read_npy(str(p) + "\0x")
    with pytest.raises(ValueError, match="no such file"):
        cd.io.read_npy(tmp_path / "missing.npy")


def test_read_raw_faults(tmp_path):
    p = tmp_path / "g.raw"
    np.arange(24, dtype=np.uint8).tofile(p)
    assert cd.io.read_raw(p, shape=(2, 3, 4)).sum() == 23
    for kw, msg in [(dict(shape=(2, 3)), "three positive"), (dict(shape=(2, 3, "x")), "three positive"),
                    (dict(shape=(2, 3, 4), dtype="nonsense"), "not a NumPy dtype"),
                    (dict(shape=(2, 3, 4), dtype=object), "dtype"),
                    (dict(shape=(2, 3, 4), order="X"), "order"),
                    (dict(shape=(2, 3, 4), offset=-1), "offset"),
                    (dict(shape=(10**6, 10**6, 10**6)), "has 24 bytes"),
                    (dict(shape=(2, 3, 4), max_bytes=8), "max_bytes")]:
        with pytest.raises(ValueError, match=msg):
            cd.io.read_raw(p, **kw)


def test_read_hdf5_faults(tmp_path):
    p = tmp_path / "g.h5"
    with h5py.File(p, "w") as f:
        f["img"] = np.ones((2, 2, 2), np.uint8)
        f["flat"] = np.ones((2, 2), np.uint8)
        f["text"] = np.array([b"a", b"b"])
        f.create_group("grp")
        f.create_dataset("bomb", shape=(4096, 4096, 4096), dtype=np.uint8, chunks=(64, 64, 64),
                         compression="gzip", fillvalue=1)
    assert cd.io.read_hdf5(p, "img").all()
    for name, msg in [("flat", "3-D"), ("text", "dtype"), ("grp", "not a dataset"), ("nope", "no dataset"),
                      ("bomb", "more than the limit")]:
        with pytest.raises(ValueError, match=msg):
            cd.io.read_hdf5(p, name)
    with pytest.raises(ValueError, match="must be a str"):
        cd.io.read_hdf5(p, 3)
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\xff" * 200)
    with pytest.raises(ValueError, match="cannot read .*junk.h5"):
        cd.io.read_hdf5(junk, "img")


def test_read_slices_faults(tmp_path):
    from PIL import Image

    for k in range(3):
        Image.fromarray(np.full((4, 5), 255, np.uint8)).save(tmp_path / f"s{k}.png")
    assert cd.io.read_slices(str(tmp_path / "s*.png")).shape == (5, 4, 3)
    (tmp_path / "t0.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 40)
    with pytest.raises(ValueError, match="cannot read slice .*t0.png"):
        cd.io.read_slices([tmp_path / "t0.png"])
    noise = (np.random.default_rng(1).random((64, 64)) * 255).astype(np.uint8)
    Image.fromarray(noise).save(tmp_path / "n.png")
    (tmp_path / "t1.png").write_bytes((tmp_path / "n.png").read_bytes()[:2000])
    with pytest.raises(ValueError, match="cannot read slice .*t1.png"):
        cd.io.read_slices([tmp_path / "t1.png"])
    with pytest.raises(ValueError, match="max_bytes"):
        cd.io.read_slices(str(tmp_path / "s*.png"), max_bytes=100)
    with pytest.raises(ValueError, match="no slice files given"):
        cd.io.read_slices([])
    with pytest.raises(ValueError, match="NUL"):
        cd.io.read_slices(str(tmp_path / "s\0*.png"))


def test_mesh_paths_of_every_kind(rock, tmp_path):
    p = tmp_path / "cube.stl"
    p.write_text(f"solid cube\n{facets()}endsolid cube\n")
    assert cd.Template.from_mesh(p, material=rock, dim=8, progress=False).n_spheres > 0  # os.PathLike
    # A name that is not UTF-8 (bytes, or str with surrogate escapes): read, named escaped.
    raw = os.fsencode(tmp_path) + b"/caf\xe9.stl"
    with open(raw, "wb") as f:
        f.write(p.read_bytes())
    t = cd.Template.from_mesh(raw, material=rock, dim=8, progress=False)
    assert t.provenance["mesh"].endswith("caf\\xe9.stl")
    assert cd.Template.from_mesh(os.fsdecode(raw), material=rock, dim=8, progress=False).n_spheres == t.n_spheres
    with pytest.raises(ValueError, match=r"caf\\xe9\.stl\.stl': no such file"):
        cd.Template.from_mesh(os.fsdecode(raw) + ".stl", material=rock)
    with pytest.raises(ValueError, match="mesh path must be a str, bytes or os.PathLike"):
        cd.Template.from_mesh(3, material=rock)
    with pytest.raises(ValueError, match="NUL byte"):
        t.export_yade(str(tmp_path / "x\0.txt"))
