#!/usr/bin/env python3
"""Writes the seed corpus of the fuzz harnesses, tests/fuzz/corpus/<reader>/: small valid
files of every reader (docs/robustness.md). Deterministic; run it again after a format change
and commit the result. The template seeds need the built package (clumpdem, Template.save);
without it they are left as they are.

    .venv/bin/python tools/make_fuzz_corpus.py
"""
from __future__ import annotations

import os
import struct
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")

# A unit cube and a tetrahedron, triangles counter-clockwise seen from outside.
CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_QUADS = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
CUBE_T = [t for q in CUBE_QUADS for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]
TET_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TET_T = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def write(reader: str, name: str, data: bytes) -> None:
    d = os.path.join(CORPUS, reader)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    s = sum(x * x for x in n) ** 0.5
    return tuple(x / s for x in n)


def stl_ascii(name, verts, tris) -> bytes:
    out = [f"solid {name}"]
    for t in tris:
        a, b, c = (verts[i] for i in t)
        out.append("  facet normal %g %g %g" % normal(a, b, c))
        out.append("    outer loop")
        for p in (a, b, c):
            out.append("      vertex %g %g %g" % p)
        out.append("    endloop")
        out.append("  endfacet")
    out.append(f"endsolid {name}")
    return ("\n".join(out) + "\n").encode()


def stl_binary(verts, tris) -> bytes:
    out = [b"binary STL seed".ljust(80, b" "), struct.pack("<I", len(tris))]
    for t in tris:
        a, b, c = (verts[i] for i in t)
        out.append(struct.pack("<12fH", *normal(a, b, c), *a, *b, *c, 0))
    return b"".join(out)


def obj(verts, faces, negative=False) -> bytes:
    out = ["# seed"] + ["v %g %g %g" % v for v in verts]
    n = len(verts)
    for f in faces:
        idx = [i - n if negative else i + 1 for i in f]
        out.append("f " + " ".join(str(i) for i in idx))
    return ("\n".join(out) + "\n").encode()


def voxel_template(nx, ny, nz, flags, occupied, voxel_size=None) -> bytes:
    """The byte layout of tests/fuzz/fuzz_voxel_template.cpp: one byte per voxel."""
    head = bytes([nx, ny, nz, flags])
    if flags & 1:
        head += struct.pack("<d", voxel_size)
    return head + bytes(1 if occupied(i, j, k) else 0 for i in range(nx) for j in range(ny) for k in range(nz))


def voxels(nx, ny, nz, flags, occupied, voxel_size=None, origin=None) -> bytes:
    """The byte layout of tests/fuzz/fuzz_voxels.cpp: one bit per voxel, LSB first."""
    head = bytes([nx, ny, nz, flags])
    if flags & 1:
        head += struct.pack("<d", voxel_size)
    if flags & 2:
        head += struct.pack("<3d", *origin)
    bits = [occupied(i, j, k) for i in range(nx) for j in range(ny) for k in range(nz)]
    return head + bytes(sum(1 << b for b in range(8) if n + b < len(bits) and bits[n + b]) for n in range(0, len(bits), 8))


def main() -> int:
    write("stl", "cube_ascii.stl", stl_ascii("cube", CUBE_V, CUBE_T))
    write("stl", "tetra_ascii.stl", stl_ascii("tetra", TET_V, TET_T))
    write("stl", "cube_binary.stl", stl_binary(CUBE_V, CUBE_T))
    write("stl", "tetra_binary.stl", stl_binary(TET_V, TET_T))
    write("obj", "cube_quads.obj", obj(CUBE_V, CUBE_QUADS))
    write("obj", "cube_triangles.obj", obj(CUBE_V, CUBE_T))
    write("obj", "tetra_negative.obj", obj(TET_V, TET_T, negative=True))
    write("voxel_template", "block_3x3x3", voxel_template(3, 3, 3, 0, lambda i, j, k: True))
    write("voxel_template", "ball_6",
          voxel_template(6, 6, 6, 0, lambda i, j, k: (i - 2.5) ** 2 + (j - 2.5) ** 2 + (k - 2.5) ** 2 <= 7))
    write("voxel_template", "ell_surface", voxel_template(4, 5, 3, 2, lambda i, j, k: i < 2 or j < 2))
    write("voxel_template", "rod_raw_size", voxel_template(8, 2, 2, 1, lambda i, j, k: True, voxel_size=2.5e-4))
    write("voxels", "block_3x3x3", voxels(3, 3, 3, 0, lambda i, j, k: True))
    write("voxels", "ball_14",
          voxels(14, 14, 14, 0, lambda i, j, k: (i - 6.5) ** 2 + (j - 6.5) ** 2 + (k - 6.5) ** 2 <= 40))
    write("voxels", "ell_16", voxels(16, 12, 5, 4, lambda i, j, k: i < 6 or j < 4))
    write("voxels", "rod_raw_size_origin",
          voxels(16, 2, 3, 3, lambda i, j, k: True, voxel_size=2.5e-4, origin=(1.0, -2.0, 1e3)))

    sys.path.insert(0, os.path.join(ROOT, "bindings", "python"))
    try:
        import clumpdem as cd
    except ImportError as e:
        print(f"make_fuzz_corpus: no clumpdem ({e}); template seeds not written")
        return 0
    mat = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0, name="seed")
    templates = {
        "one_sphere.h5": cd.Template.sphere(radius=1e-3, material=mat),
        "two_spheres.h5": cd.Template.from_spheres([[0, 0, 0], [1.5e-3, 0, 0]], [1e-3, 1e-3], mat),
    }
    with tempfile.TemporaryDirectory() as tmp:
        for name, t in templates.items():
            p = os.path.join(tmp, name)
            t.save(p)
            with open(p, "rb") as f:
                write("template", name, f.read())
    return 0


if __name__ == "__main__":
    sys.exit(main())
