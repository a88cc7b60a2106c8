"""The plugin modules (_bullet, _ode, _hdf5) load on first use only, and work when they do."""
import os
import subprocess
import sys
import textwrap

import pytest

import clumpdem as cd
from clumpdem import _core

# Run in a fresh interpreter: this process has long since loaded every plugin.
CHILD = textwrap.dedent(r"""
    import os, sys

    def mapped(*names):
        with open("/proc/self/maps") as f:
            paths = {line.split()[-1] for line in f if "/" in line}
        libs = [os.path.basename(p) for p in paths]
        return sorted({n for n in names for lib in libs if lib.startswith(n)})

    HEAVY = ("libhdf5", "libcurl", "libode", "libBullet")
    import clumpdem as cd
    print("import", mapped(*HEAVY))
    m = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0)
    w = cd.World(broadphase="grid")
    ball = cd.Template.sphere(radius=0.01, material=m)
    w.set_interaction(m, m, restitution=0.5)
    w.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=m)
    w.add_body(ball, position=(0, 0, 0.02))
    w.step(10)
    print("grid", mapped(*HEAVY))
    for plugin, broadphase in (("bullet", "bullet"), ("ode", "ode_sap")):
        if plugin in sys.argv:
            w = cd.World(broadphase=broadphase)
            w.set_interaction(m, m, restitution=0.5)
            w.add_body(ball, position=(0, 0, 0.02))
            w.add_body(ball, position=(0, 0, 0.0405))
            w.step(10)
            print(plugin, w.broadphase, mapped(*HEAVY))
    if "hdf5" in sys.argv:
        out = sys.argv[-1]
        w.record(os.path.join(out, "run.h5"), every=1e-4)
        w.step(10)
        w.close()
        ball.save(os.path.join(out, "ball.h5"))
        t = cd.Template.load(os.path.join(out, "ball.h5"))
        print("hdf5", t.n_spheres, t.mass == ball.mass, mapped(*HEAVY))
""")


def child(tmp_path, *uses):
    out = subprocess.run([sys.executable, "-c", CHILD, *uses, str(tmp_path)], capture_output=True, text=True,
                         timeout=120, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    return dict(line.split(" ", 1) for line in out.stdout.splitlines())


def test_import_maps_no_plugin_library(tmp_path):
    got = child(tmp_path)
    assert got["import"] == "[]", got
    assert got["grid"] == "[]", got


def test_plugins_load_on_first_use(tmp_path):
    uses = ["bullet", "hdf5"] + (["ode"] if "ode" in _core.broadphase_names() else [])
    got = child(tmp_path, *uses)
    assert got["import"] == "[]" and got["grid"] == "[]", got
    assert got["bullet"] == "bullet_dbvt ['libBullet']", got
    if "ode" in uses:
        assert got["ode"] == "ode_sap ['libBullet', 'libode']", got
    assert got["hdf5"].startswith("1 True [") and "'libhdf5" in got["hdf5"], got
    assert (tmp_path / "run.h5").stat().st_size > 0


def test_ids_stay_unique_across_modules(tmp_path):
    # Template.load runs in _hdf5 but makes its material and template in the one shared core:
    # ids never collide with those made in _core.
    m = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0)
    t = cd.Template.sphere(radius=0.01, material=m)
    t.save(str(tmp_path / "t.h5"))
    u = cd.Template.load(str(tmp_path / "t.h5"))
    n = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0)
    assert len({m.id, u.material.id, n.id}) == 3
    assert m.id < u.material.id < n.id
    assert u.material != m and u.material != n


def test_plugin_errors_unchanged(tmp_path):
    with pytest.raises(ValueError, match="unknown broadphase 'nope'"):
        cd.World(broadphase="nope")
    with pytest.raises(ValueError, match="no_such_dir"):
        cd.World().record(str(tmp_path / "no_such_dir" / "x.h5"), every=1e-3)
    with pytest.raises(ValueError, match="none.h5"):
        cd.Template.load(str(tmp_path / "none.h5"))
