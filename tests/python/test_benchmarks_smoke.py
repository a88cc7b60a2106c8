"""The benchmark scripts run (tiny sizes, no timing assertions)."""
import os
import subprocess
import sys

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
