"""Cost of the run-time guards (docs/method.md "Run-time guards"): interleaved pairs of
`clumpdem_settle <case> --guards 1` and `--guards 0`, the order alternating, for P pairs;
prints per pair the loop time (the benchmark's loop_s) and the process's CPU time (user +
system, less disturbed by other processes), then the medians of the pair ratios
guards / no guards. Compare ratios from one run only (machines here are shared and noisy).
Usage: .venv/bin/python tools/bench_guards.py [--pairs 15] [--case spheres] [--nz 10] [--steps 3000]
       [--bin build/benchmarks/clumpdem_settle]"""
import argparse
import os
import platform
import re
import resource
import statistics
import subprocess
import sys


def isa() -> str:
    try:
        flags = open("/proc/cpuinfo").read()
    except OSError:
        return platform.machine()
    return "AVX-512F" if " avx512f" in flags else "AVX2" if " avx2" in flags else "no AVX2"


def once(cmd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    loop = float(re.search(r"loop_s=([0-9.e+-]+)", out).group(1))
    return loop, cpu


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pairs", type=int, default=15)
    ap.add_argument("--case", default="spheres", choices=("spheres", "clumps"))
    ap.add_argument("--nz", type=int, default=10)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--bin", default=os.path.join("build", "benchmarks", "clumpdem_settle"))
    a = ap.parse_args()
    base = [a.bin, a.case, "--nz", str(a.nz), "--steps", str(a.steps), "--threads", "1"]
    print(f"# {' '.join(base)} --guards 1|0, {a.pairs} interleaved pairs; {isa()}, {os.cpu_count()} cpus, "
          f"load average {os.getloadavg()[0]:.2f} at the start")
    loop_r, cpu_r = [], []
    for p in range(a.pairs):
        order = (1, 0) if p % 2 == 0 else (0, 1)
        res = {g: once(base + ["--guards", str(g)]) for g in order}
        loop_r.append(res[1][0] / res[0][0])
        cpu_r.append(res[1][1] / res[0][1])
        print(f"pair {p + 1:2d}: loop_s {res[1][0]:.4f} / {res[0][0]:.4f} = {loop_r[-1]:.4f}   "
              f"cpu_s {res[1][1]:.3f} / {res[0][1]:.3f} = {cpu_r[-1]:.4f}", flush=True)
    q = statistics.quantiles
    print(f"median ratio guards/none: loop_s {statistics.median(loop_r):.4f} (quartiles {q(loop_r, n=4)[0]:.4f} "
          f"{q(loop_r, n=4)[2]:.4f}), cpu_s {statistics.median(cpu_r):.4f} (quartiles {q(cpu_r, n=4)[0]:.4f} "
          f"{q(cpu_r, n=4)[2]:.4f}); load average {os.getloadavg()[0]:.2f} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
