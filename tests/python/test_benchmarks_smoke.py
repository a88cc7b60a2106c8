"""The benchmark scripts run (tiny sizes, no timing assertions)."""
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_settle_spheres_smoke():
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scenarios/benchmarks/settle_spheres.py"),
                          "--nx", "4", "--nz", "3", "--steps", "200"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "settle_spheres N=48 steps=200" in out.stdout and "sphere_steps_per_s=" in out.stdout


def test_paper_two_spheres_script(tmp_path):
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scenarios/paper_two_spheres.py"), "--duration", "0.2",
                          "--out", str(tmp_path / "two")], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "two.h5").exists() and (tmp_path / "two.png").stat().st_size > 10000


def test_two_clumps_smoke():
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scenarios/benchmarks/two_clumps.py"), "--duration",
                          "0.02", "--h", "3"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "sphere_pair_tests_per_step=" in out.stdout


def test_settle_clumps_smoke():
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scenarios/benchmarks/settle_clumps.py"),
                          "--nx", "3", "--nz", "2", "--steps", "200", "--threads", "1"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "settle_clumps N=144 steps=200" in out.stdout and "clumps=18" in out.stdout
    assert "sphere_steps_per_s=" in out.stdout and "clump_steps_per_s=" in out.stdout
    assert "contacts_per_sphere=" in out.stdout and "per_sphere=" in out.stdout


def test_periodic_benchmark_smoke():
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scenarios/benchmarks/periodic.py"), "--nx", "8", "--nz",
                          "3", "--steps", "20000", "--reps", "1"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "8 x 8 x 3 spheres, 20000 steps" in out.stdout and out.stdout.count("sphere_steps_per_s=") == 2
    through = int(out.stdout.split(" through an image")[0].rsplit(" ", 1)[1])
    assert through > 0  # the settled layer touches its images


def _compare(tmp_path, case, peers):
    js = tmp_path / f"{case}.json"
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scenarios/benchmarks/compare.py"), "--case", case,
                          "--nz", "1", "--steps", "20", "--reps", "1", "--peers", peers, "--json", str(js)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout, json.loads(js.read_text())


def test_compare_clumpdem_only(tmp_path):
    stdout, data = _compare(tmp_path, "settle_clumps", "none")
    assert "clumpdem/code" in stdout
    s = data["summary"]["clumpdem"]
    assert s["ok_runs"] == 1 and s["n_spheres"] == 3200 and s["median"] > 0 and s["peak_rss_per_sphere"] > 0


def test_compare_with_installed_peers(tmp_path):
    peers = [p for p, exe in (("liggghts", "liggghts"), ("lammps", "lmp")) if shutil.which(exe)]
    if not peers or not os.path.isdir(os.path.join(ROOT, "..", "shared", "benchmarks")):
        pytest.skip("neither LIGGGHTS nor LAMMPS installed (or no ../shared/benchmarks)")
    stdout, data = _compare(tmp_path, "settle_spheres", ",".join(peers))
    for p in peers:
        s = data["summary"][p]
        assert s["ok_runs"] == 1 and s["n_spheres"] == 1600 and s["median"] > 0 and s["peak_rss_per_sphere"] > 0
        assert s["clumpdem_ratio"] > 0


def test_drum_scenario_smoke(tmp_path):
    # 2640 spheres in the turning STL drum for 100 steps: the figures printed, the files written.
    js = tmp_path / "drum.json"
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scenarios/drum.py"), "--duration", "0.001",
                          "--measure-from", "0", "--stl", str(tmp_path / "drum.stl"), "--out",
                          str(tmp_path / "drum.h5"), "--png", str(tmp_path / "drum.png"), "--json", str(js)],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "3840 triangles" in out.stdout and "2640 spheres" in out.stdout
    assert "dynamic angle of repose" in out.stdout and "sphere_steps_per_s=" in out.stdout
    r = json.loads(js.read_text())
    assert r["spheres"] == 2640 and r["steps"] == 100 and r["angle_centroid_deg"]["n"] == 1
    assert (tmp_path / "drum.png").stat().st_size > 10000 and (tmp_path / "drum.h5").exists()
    # --jitter moves every start off the lattice by at most j per coordinate; too much is refused.
    h5py = pytest.importorskip("h5py")
    with h5py.File(tmp_path / "drum.h5", "r") as f:
        exact = f["/body/position"][0]
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scenarios/drum.py"), "--duration", "0.00001",
                          "--measure-from", "0", "--stl", str(tmp_path / "drum.stl"), "--out",
                          str(tmp_path / "jitter.h5"), "--png", "", "--jitter", "1e-4"],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr
    with h5py.File(tmp_path / "jitter.h5", "r") as f:
        moved = f["/body/position"][0] - exact
    assert 0.9e-4 < np.abs(moved).max() <= 1e-4 and np.abs(moved[:, 1]).min() > 0.0
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scenarios/drum.py"), "--duration", "0.00001",
                          "--stl", str(tmp_path / "drum.stl"), "--out", "", "--png", "", "--jitter", "5e-4"],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode != 0 and "would let neighbours overlap" in out.stderr


def test_hopper_scenario_smoke(tmp_path):
    # 400 grains per orifice, 0.1 s settling and 0.2 s of discharge with removal below the cut:
    # the table printed, the JSON, HDF5 and picture written, grains discharged and removed.
    js = tmp_path / "hopper.json"
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scenarios/hopper.py"), "--quick",
                          "--stl-prefix", str(tmp_path / "hopper"), "--out", str(tmp_path / "hopper.h5"),
                          "--png", str(tmp_path / "hopper.png"), "--json", str(js)],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "| D/d | D (mm) | rho_b" in out.stdout and "C fitted to all sizes" in out.stdout
    data = json.loads(js.read_text())
    assert [c["D_over_d"] for c in data["cases"]] == [5.0, 6.5, 8.0]
    for c in data["cases"]:
        # The core of so small a bed holds some 40 grain centres: a loose check of rho_b.
        assert c["grains"] == 400 and 0.45 < c["packing_fraction"] < 0.75
        assert c["removed"] > 0 and c["discharged_fraction"] > 0.1
    assert (tmp_path / "hopper.png").stat().st_size > 10000 and (tmp_path / "hopper.h5").exists()
