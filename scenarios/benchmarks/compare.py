#!/usr/bin/env python3
"""clumpdem side by side with its peers on one benchmark case, in one invocation.

Runs clumpdem (scenarios/benchmarks/<case>.py) and, where installed, LIGGGHTS (``liggghts``),
LAMMPS (``lmp``) and YADE (``yade``) on the case defined by ../shared/benchmarks/<case>/ (the
peers' own input scripts), each as a child process, repetitions interleaved (rep 1 of every
code, then rep 2, ...), and prints per code the median and range of sphere-steps per second,
peak resident bytes per sphere, contacts per sphere and kinetic energy at the end, the ratio
clumpdem / peer of the medians, and ("paired") the median over reps of clumpdem's rep i / the
peer's rep i, which drifting machine load disturbs less.

Usage (from the repository root)::

    .venv/bin/python scenarios/benchmarks/compare.py --case settle_spheres --nz 10 --steps 10000
    .venv/bin/python scenarios/benchmarks/compare.py --case settle_clumps --nz 5 --steps 10000 --reps 3
    .venv/bin/python scenarios/benchmarks/compare.py --case settle_spheres --nz 1 --steps 50 --reps 1 \\
        --peers none --json /tmp/cmp.json

Options: ``--case {settle_spheres,settle_clumps}``, ``--nz`` (layers: 40 x 40 x nz spheres or
20 x 20 x nz clumps of 8), ``--steps`` (timed steps), ``--reps`` (default 3), ``--threads K``
(clumpdem: ``OMP_NUM_THREADS=K`` in its environment and ``--threads K``; peers always
``OMP_NUM_THREADS=1``), ``--peer-ranks R`` (MPI ranks for LIGGGHTS/LAMMPS, default 1: run
without mpirun; R > 1 runs ``mpirun --allow-run-as-root -np R``, YADE gets ``-jR``),
``--peers`` (comma list of liggghts, lammps, yade, or ``none``; default all three, those not
installed are skipped with a note), ``--shared PATH`` (the benchmark inputs; default
ROOT/../shared/benchmarks), ``--json PATH`` (every run and the summary), ``--timeout`` (s per run).

clumpdem runs twice per rep: the Python script (``clumpdem``) and, when built (``make build``
builds it), the C++ driver ``build/benchmarks/clumpdem_settle`` (``clumpdem_cpp``: the same
case through the C++ API, no Python in the process, so its peak RSS is the engine's plus a
bare C++ process; ``--no-cpp`` skips it). The ratio column is the Python script's figure over
each other row's.

Rolling resistance: ``--rolling-model M`` (none, cdt or epsd; default none) is passed with
``--rolling-friction`` (default 0.1 with a model) to both clumpdem runs (the scripts' and the
driver's options of the same names); the peers always run their own inputs, without rolling
resistance (a note says so). A comma list such as ``--rolling-model none,epsd`` runs clumpdem
once per model within each rep, interleaved, the rows named ``clumpdem``, ``clumpdem_cpp`` for
none and ``clumpdem+epsd``, ``clumpdem_cpp+epsd`` for a model; the ratio column is then the
first row's figure over each row's, and "rolling cost" lines give, per clumpdem run, the median
over reps of the first model's rate over each other model's (how many times slower the model
makes the run), also in the JSON's ``rolling_cost``::

    .venv/bin/python scenarios/benchmarks/compare.py --case settle_spheres --nz 10 --steps 10000 \
        --peers none --rolling-model none,epsd

Figures: sphere-steps/s = N x steps / loop seconds with each code's own loop timer, setup
excluded: LIGGGHTS and LAMMPS "Loop time of X on P procs for S steps with N atoms" (the last
such line: LIGGGHTS's clump input inserts in an untimed 1-step run first), YADE's RESULT line,
clumpdem's ``sphere_steps_per_s=``. Peak RSS is the child's ``ru_maxrss`` from ``os.wait4``
(with mpirun: the largest single process, not the sum over ranks). Peers run in a temporary
directory holding a copy of their input (they write log files there). Contacts per sphere
count sphere pairs of different bodies (walls excluded); the peers' is ``compute contact/atom``
averaged. KE at the end: clumpdem's ``world.kinetic_energy()`` (translational + rotational),
LIGGGHTS/LAMMPS ``ke`` of the atoms (translational; for clumps the members' velocities include
the clump spin), LIGGGHTS's clumps ``ke/multisphere``; a check of similar end states only.
Rebuilds: clumpdem's neighbor_rebuilds, the peers' "Neighbor list builds".

LIGGGHTS's settle_clumps starts from random positions (no lattice insertion for multisphere
templates) with union-volume masses, so its end state differs from the others' (see
../shared/benchmarks/settle_clumps/README.md); its template's Monte Carlo mass integration and
the insertion take a few seconds of setup that are not timed.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CASES = ("settle_spheres", "settle_clumps", "drum")
PEERS = ("liggghts", "lammps", "yade")
EXECUTABLES = {"liggghts": "liggghts", "lammps": "lmp", "yade": "yade"}
LOOP_RE = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
KV_RE = re.compile(r"([A-Za-z_]+)=([^\s]+)")
# The same cases through the C++ API (benchmarks/settle.cpp), when built: no Python in the process.
CPP_DRIVER = os.path.join(ROOT, "build", "benchmarks", "clumpdem_settle")
ROLLING_MODELS = ("none", "cdt", "epsd")  # as _common.py's --rolling-model
ROLLING_FRICTION = 0.1


def run_child(cmd: list[str], cwd: str, env: dict, log_path: str, timeout: float) -> dict:
    """Runs cmd with stdout+stderr to log_path; returns exit code, wall time, peak RSS, output."""
    start = time.perf_counter()
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=log, stderr=subprocess.STDOUT)
        deadline = start + timeout
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            if time.perf_counter() > deadline:
                proc.kill()
                pid, status, usage = os.wait4(proc.pid, 0)
                break
            time.sleep(0.02)
    proc.returncode = os.waitstatus_to_exitcode(status)  # reaped here, so Popen must not wait
    wall = time.perf_counter() - start
    with open(log_path, errors="replace") as f:
        text = f.read()
    return {"rc": proc.returncode, "process_wall_s": wall, "peak_rss_bytes": usage.ru_maxrss * 1024,
            "output": text, "timed_out": wall > timeout}


def parse_clumpdem(text: str) -> dict:
    kv = dict(KV_RE.findall(text))
    head = re.search(r"settle_\w+ N=(\d+) steps=(\d+)", text)
    if head is None or "sphere_steps_per_s" not in kv:
        raise ValueError("no clumpdem result lines")
    out = {"n_spheres": int(head.group(1)), "steps": int(head.group(2)), "loop_s": float(kv["loop_s"]),
           "sphere_steps_per_s": float(kv["sphere_steps_per_s"])}
    for key in ("contacts_per_sphere", "ke", "neighbor_rebuilds", "clump_steps_per_s"):
        if key in kv:
            out[key] = float(kv[key])
    return out


def parse_lammps_like(text: str) -> dict:
    """LIGGGHTS / LAMMPS: the last 'Loop time' line and the thermo row just before it."""
    lines = text.splitlines()
    loop_idx = [i for i, line in enumerate(lines) if LOOP_RE.search(line)]
    if not loop_idx:
        raise ValueError("no 'Loop time' line")
    last = loop_idx[-1]
    m = LOOP_RE.search(lines[last])
    loop, procs, steps, atoms = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
    out = {"n_spheres": atoms, "steps": steps, "loop_s": loop, "procs": procs,
           "sphere_steps_per_s": atoms * steps / loop}
    header, row = None, None
    for line in lines[:last]:
        tok = line.split()
        if tok and tok[0] == "Step":
            header, row = tok, None
        elif header and len(tok) == len(header):
            try:
                row = [float(t) for t in tok]
            except ValueError:
                pass
    builds = re.findall(r"Neighbor list builds = (\d+)", "\n".join(lines[last:]))
    if builds:
        out["neighbor_rebuilds"] = float(builds[0])
    if header and row:
        cols = dict(zip(header, row))
        for name in ("KinEng", "c_kea", "kems", "c_kems"):
            if name in cols:
                out["ke"] = cols[name]
        for name in ("cavg", "c_cavg"):
            if name in cols:
                out["contacts_per_sphere"] = cols[name]
    return out


def parse_yade(text: str) -> dict:
    line = next((ln for ln in text.splitlines() if ln.startswith("RESULT")), None)
    if line is None:
        raise ValueError("no RESULT line")
    kv = dict(KV_RE.findall(line))
    return {"n_spheres": int(kv["N"]), "steps": int(kv["steps"]), "loop_s": float(kv["loop_s"]),
            "sphere_steps_per_s": float(kv["pstep_per_s"]),
            "contacts_per_sphere": float(kv["pp_contacts_per_particle"]), "ke": float(kv["ke"])}


def command(code: str, args, case_dir: str, rolling: str = "none") -> tuple[list[str], str | None]:
    """The child's command line and the input file to copy into its directory (None: clumpdem).
    ``rolling``: clumpdem's rolling model ("none": no rolling options on the command line)."""
    nz, steps, ranks = str(args.nz), str(args.steps), args.peer_ranks
    roll = [] if rolling == "none" else ["--rolling-model", rolling, "--rolling-friction", str(args.rolling_friction)]
    if code == "clumpdem":
        return ([args.python, os.path.join(HERE, f"{args.case}.py"), "--nz", nz, "--steps", steps,
                 "--threads", str(args.threads)] + roll, None)
    if code == "clumpdem_cpp":
        return ([CPP_DRIVER, args.case.split("_")[1], "--nz", nz, "--steps", steps, "--threads", str(args.threads)]
                + roll, None)
    if code == "yade":
        return ["yade", "-n", "-x", f"-j{ranks}", "settle.py", nz, steps], os.path.join(case_dir, "yade", "settle.py")
    exe = EXECUTABLES[code]
    cmd = [exe, "-in", "in.settle", "-var", "nz", nz, "-var", "nsteps", steps]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "-np", str(ranks)] + cmd
    return cmd, os.path.join(case_dir, code, "in.settle")


def summarize(runs: list[dict]) -> dict:
    ok = [r for r in runs if "sphere_steps_per_s" in r]
    if not ok:
        return {"ok_runs": 0}
    rates = [r["sphere_steps_per_s"] for r in ok]
    s = {"ok_runs": len(ok), "n_spheres": ok[0]["n_spheres"], "steps": ok[0]["steps"],
         "median": statistics.median(rates), "min": min(rates), "max": max(rates),
         "peak_rss_per_sphere": statistics.median(r["peak_rss_bytes"] / r["n_spheres"] for r in ok),
         "loop_s_median": statistics.median(r["loop_s"] for r in ok)}
    for key in ("contacts_per_sphere", "ke", "neighbor_rebuilds"):
        vals = [r[key] for r in ok if key in r]
        if vals:
            s[key] = statistics.median(vals)
    return s


def drum_case(args) -> int:
    """The drum (../shared/benchmarks/drum/): clumpdem's scenarios/drum.py and LIGGGHTS's in.drum
    side by side, repetitions interleaved; the angles of repose of both measured by the same
    functions (scenarios/drum.py) from their positions every 0.05 s over [--measure-from,
    --duration], the torque on the drum about its axis (LIGGGHTS: fix mesh/surface/stress's
    torque about its reference point, the axis, y component), and the loop time."""
    sys.path.insert(0, os.path.join(ROOT, "scenarios"))
    import numpy as np
    import drum

    case_dir = os.path.abspath(os.path.join(args.shared, "drum"))
    requested = [] if args.peers.strip().lower() in ("", "none") else [p.strip().lower() for p in args.peers.split(",")]
    peers = [p for p in requested if p == "liggghts" and shutil.which("liggghts")]
    for p in requested:
        if p not in peers:
            print(f"note: {p} skipped for the drum (only LIGGGHTS has a drum input, and it must be installed)")
    env = dict(os.environ, OMP_NUM_THREADS=str(args.threads))
    runs = []
    for rep in range(args.reps):
        with tempfile.TemporaryDirectory(prefix="drum_clumpdem_") as tmp:
            out = os.path.join(tmp, "result.json")
            cmd = [args.python, os.path.join(ROOT, "scenarios", "drum.py"), "--duration", str(args.duration),
                   "--measure-from", str(args.measure_from), "--stl", os.path.join(tmp, "drum.stl"), "--out", "",
                   "--png", "", "--json", out, "--threads", str(args.threads), "--jitter", str(args.jitter)]
            r = run_child(cmd, tmp, env, os.path.join(tmp, "log.txt"), args.timeout)
            if r["rc"] == 0:
                with open(out) as f:
                    res = json.load(f)
                res["peak_rss_bytes"] = r["peak_rss_bytes"]
                runs.append(res)
            else:
                print(f"clumpdem failed (rc {r['rc']}):\n{r['output'][-2000:]}")
        for peer in peers:
            tmp = tempfile.mkdtemp(prefix="drum_liggghts_")
            try:
                for name in ("in.drum", "drum.stl"):
                    shutil.copyfile(os.path.join(case_dir, "liggghts", name), os.path.join(tmp, name))
                if args.jitter > 0.0:
                    # The same jitter, LIGGGHTS's way (its seeds must be primes above 10000).
                    path = os.path.join(tmp, "in.drum")
                    with open(path) as f:
                        text = f.read()
                    anchor = "velocity        all set 0. 0. 0."
                    if anchor not in text:
                        raise SystemExit("in.drum has changed: cannot place the jitter before its velocity line")
                    text = text.replace(anchor, f"displace_atoms  all random {args.jitter!r} {args.jitter!r} "
                                                f"{args.jitter!r} 10007 units box\n" + anchor)
                    with open(path, "w") as f:
                        f.write(text)
                os.makedirs(os.path.join(tmp, "post"))
                cmd = ["liggghts", "-in", "in.drum", "-var", "period", "2.0", "-var", "tend", str(args.duration)]
                r = run_child(cmd, tmp, dict(os.environ, OMP_NUM_THREADS="1"), os.path.join(tmp, "log.txt"),
                              args.timeout)
                if r["rc"] != 0:
                    print(f"liggghts failed (rc {r['rc']}):\n{r['output'][-2000:]}")
                    continue
                res = parse_liggghts_drum(r["output"], os.path.join(tmp, "post"), args, drum, np)
                res["peak_rss_bytes"] = r["peak_rss_bytes"]
                runs.append(res)
            finally:
                if not args.keep:
                    shutil.rmtree(tmp, ignore_errors=True)
    print(f"drum, {args.duration:g} s, measured over [{args.measure_from:g}, {args.duration:g}] s, "
          f"{args.reps} rep(s), isa={isa()}")
    print(f"{'code':10s} {'spheres':>7s} {'loop_s':>8s} {'sphere-steps/s':>15s} {'centroid deg':>14s} "
          f"{'surface deg':>13s} {'torque N m':>18s}")
    for r in runs:
        a, b, t = r["angle_centroid_deg"], r["angle_surface_deg"], r["torque_on_drum_Nm"]
        print(f"{r['code']:10s} {r['spheres']:7d} {r['loop_s']:8.1f} {r['sphere_steps_per_s']:15.4g} "
              f"{a['mean']:7.2f}+-{a['std']:4.2f} {b['mean']:6.2f}+-{b['std']:4.2f} "
              f"{t['mean']:10.4g}+-{t['std']:.2g}")
    by_code = {}
    for r in runs:
        by_code.setdefault(r["code"], []).append(r["sphere_steps_per_s"])
    if "clumpdem" in by_code and "liggghts" in by_code:
        pairs = [c / l for c, l in zip(by_code["clumpdem"], by_code["liggghts"])]
        print(f"speed clumpdem / liggghts: median {statistics.median(pairs):.3g} (paired, per rep: "
              + ", ".join(f"{x:.3g}" for x in pairs) + ")")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"case": "drum", "isa": isa(), "jitter": args.jitter, "duration": args.duration, "measure_from": args.measure_from, "runs": runs}, f, indent=1)
    return 0 if runs else 1


def isa() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            flags = next((ln for ln in f if ln.startswith("flags")), "")
    except OSError:
        return "unknown"
    return "avx512f" if " avx512f" in flags else ("avx2" if " avx2" in flags else "sse2")


def parse_liggghts_drum(text: str, post: str, args, drum, np) -> dict:
    """Loop time, the thermo torque (f_cad[5], printed as cad[5]: y component about the axis) and
    the dumps' angles."""
    lines = text.splitlines()
    loops = [LOOP_RE.search(line) for line in lines]
    loops = [m for m in loops if m]
    m = loops[-1]
    loop, steps, atoms = float(m.group(1)), int(m.group(3)), int(m.group(4))
    dt = 1e-5
    header, torques = None, []
    for line in lines:
        tok = line.split()
        if tok and tok[0] == "Step":
            header = tok
        elif header and len(tok) == len(header):
            try:
                row = dict(zip(header, (float(t) for t in tok)))
            except ValueError:
                continue
            key = "cad[5]" if "cad[5]" in row else "f_cad[5]"  # LIGGGHTS 3.8 drops the f_
            if row["Step"] * dt >= args.measure_from - 1e-9 and key in row:
                torques.append(row[key])
    angles_c, angles_s = [], []
    for name in sorted(os.listdir(post)):
        step = int(re.sub(r"\D", "", name) or -1)
        if step * dt < args.measure_from - 1e-9:
            continue
        with open(os.path.join(post, name)) as f:
            rows = f.read().splitlines()
        start = next(i for i, ln in enumerate(rows) if ln.startswith("ITEM: ATOMS")) + 1
        p = np.array([[float(v) for v in ln.split()[1:4]] for ln in rows[start:] if ln.strip()])
        angles_c.append(drum.centroid_angle(p))
        angles_s.append(drum.surface_angle(p))
    return {"code": "liggghts", "spheres": atoms, "steps": steps, "loop_s": loop,
            "sphere_steps_per_s": atoms * steps / loop, "angle_centroid_deg": drum.summary(angles_c),
            "angle_surface_deg": drum.summary(angles_s), "torque_on_drum_Nm": drum.summary(torques)}


def fmt(x, spec=".3g", missing="-"):
    return missing if x is None else format(x, spec)


def main() -> int:
    ap = argparse.ArgumentParser(description="clumpdem vs LIGGGHTS / LAMMPS / YADE on one benchmark case",
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--case", choices=CASES, default="settle_spheres")
    ap.add_argument("--nz", type=int, default=None, help="layers (default 10 spheres / 5 clumps)")
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1, help="clumpdem's OpenMP threads (OMP_NUM_THREADS)")
    ap.add_argument("--peer-ranks", type=int, default=1, help="MPI ranks (YADE: threads) for the peers")
    ap.add_argument("--peers", default="liggghts,lammps,yade", help="comma list, or 'none'")
    ap.add_argument("--shared", default=os.path.join(ROOT, "..", "shared", "benchmarks"),
                    help="folder holding <case>/<code>/ inputs")
    ap.add_argument("--python", default=sys.executable, help="interpreter for clumpdem's script")
    ap.add_argument("--json", default=None, help="write every run and the summary here")
    ap.add_argument("--timeout", type=float, default=1800.0, help="seconds per run")
    ap.add_argument("--keep", action="store_true", help="keep the peers' temporary directories")
    ap.add_argument("--no-cpp", dest="cpp", action="store_false",
                    help="skip the C++ driver build/benchmarks/clumpdem_settle (run by default when built)")
    ap.add_argument("--rolling-model", default="none",
                    help="clumpdem's rolling resistance: none, cdt or epsd, or a comma list (none,epsd) to run "
                         "clumpdem once per model in each rep; the peers run without (default none)")
    ap.add_argument("--rolling-friction", type=float, default=None,
                    help=f"clumpdem's rolling friction mu_r with a rolling model (default {ROLLING_FRICTION})")
    ap.add_argument("--duration", type=float, default=4.0, help="drum: simulated seconds (default 4)")
    ap.add_argument("--measure-from", type=float, default=2.5, help="drum: start of the measurement, s")
    ap.add_argument("--jitter", type=float, default=0.0,
                    help="drum: m, random displacement of the starting lattice in both codes (uniform [-j, j] per "
                         "coordinate; LIGGGHTS: displace_atoms random); 0: the shared case as it is")
    args = ap.parse_args()
    if args.case == "drum":
        return drum_case(args)
    if args.nz is None:
        args.nz = 10 if args.case == "settle_spheres" else 5
    case_dir = os.path.abspath(os.path.join(args.shared, args.case))
    models = [m.strip().lower() for m in args.rolling_model.split(",")]
    for m in models:
        if m not in ROLLING_MODELS:
            ap.error(f"unknown rolling model {m!r} (choose from {', '.join(ROLLING_MODELS)})")
    if len(set(models)) != len(models):
        ap.error(f"--rolling-model lists a model twice: {args.rolling_model}")
    rolling = models != ["none"]
    if not any(m != "none" for m in models):
        if args.rolling_friction is not None:
            ap.error("--rolling-friction needs --rolling-model cdt or epsd")
    elif args.rolling_friction is None:
        args.rolling_friction = ROLLING_FRICTION
    if args.rolling_friction is not None and not args.rolling_friction >= 0.0:
        ap.error("--rolling-friction must be >= 0")

    # label -> (code, rolling model): the clumpdem runs once per model, then the peers.
    kinds = ["clumpdem"]
    if args.cpp and os.access(CPP_DRIVER, os.X_OK):
        kinds.append("clumpdem_cpp")
    variants = {(k if m == "none" else f"{k}+{m}"): (k, m) for m in models for k in kinds}
    codes = list(variants)
    requested = [] if args.peers.strip().lower() in ("", "none") else [p.strip().lower() for p in args.peers.split(",")]
    skipped = {}
    for peer in requested:
        if peer not in PEERS:
            ap.error(f"unknown peer {peer!r} (choose from {', '.join(PEERS)})")
        if shutil.which(EXECUTABLES[peer]) is None:
            skipped[peer] = f"'{EXECUTABLES[peer]}' not installed"
        elif args.peer_ranks > 1 and peer != "yade" and shutil.which("mpirun") is None:
            skipped[peer] = "mpirun not installed"
        else:
            inp = command(peer, args, case_dir)[1]
            if not os.path.isfile(inp):
                skipped[peer] = f"no input {inp}"
            else:
                codes.append(peer)
                variants[peer] = (peer, "none")
    for peer, why in skipped.items():
        print(f"# skipping {peer}: {why}")
    peers_note = ""
    if any(m != "none" for m in models) and requested:
        peers_note = (f"# note: the peers ({', '.join(requested)}) run their own inputs without rolling resistance; "
                      f"--rolling-model {args.rolling_model} (rolling_friction={args.rolling_friction}) applies to "
                      f"clumpdem only")
        print(peers_note)

    head = (f"# compare {args.case} nz={args.nz} steps={args.steps} reps={args.reps} threads={args.threads} "
            f"peer_ranks={args.peer_ranks} codes={','.join(codes)}")
    if rolling:
        head += f" rolling_model={','.join(models)} rolling_friction={args.rolling_friction}"
    print(head, flush=True)
    runs: dict[str, list[dict]] = {c: [] for c in codes}
    w = max([12] + [len(c) for c in codes])  # the code column (12 unless a label is longer)
    tmp_root = tempfile.mkdtemp(prefix=f"compare_{args.case}_")
    for rep in range(1, args.reps + 1):
        for label in codes:
            code, model = variants[label]
            cmd, inp = command(code, args, case_dir, model)
            env = os.environ.copy()
            env["OMP_NUM_THREADS"] = str(args.threads if code.startswith("clumpdem") else 1)
            # NumPy's BLAS threads (the clumpdem scripts import NumPy) never compete for the cores.
            env.setdefault("OPENBLAS_NUM_THREADS", "1")
            workdir = os.path.join(tmp_root, f"{label}_{rep}")
            os.makedirs(workdir)
            if inp is not None:
                shutil.copy(inp, workdir)
            res = run_child(cmd, workdir if inp is not None else ROOT, env, os.path.join(workdir, "stdout.txt"),
                            args.timeout)
            record = {"code": label, "rep": rep, "cmd": cmd, "rc": res["rc"], "process_wall_s": res["process_wall_s"],
                      "peak_rss_bytes": res["peak_rss_bytes"]}
            try:
                if res["rc"] != 0:
                    raise ValueError(f"exit code {res['rc']}" + (" (timed out)" if res["timed_out"] else ""))
                parser = {"clumpdem": parse_clumpdem, "clumpdem_cpp": parse_clumpdem,
                          "yade": parse_yade}.get(code, parse_lammps_like)
                record.update(parser(res["output"]))
                print(f"rep {rep} {label:{w}s} {record['sphere_steps_per_s']:.4g} sphere-steps/s"
                      f"  loop {record['loop_s']:.2f} s  process {res['process_wall_s']:.1f} s"
                      f"  peak RSS {res['peak_rss_bytes'] / 2**20:.1f} MiB"
                      f" ({res['peak_rss_bytes'] / record['n_spheres']:.0f} B/sphere)", flush=True)
            except ValueError as err:
                record["error"] = str(err)
                tail = "\n".join(res["output"].splitlines()[-15:])
                print(f"rep {rep} {label:{w}s} FAILED: {err}\n{tail}", flush=True)
            if model != "none":
                record["rolling_model"], record["rolling_friction"] = model, args.rolling_friction
            runs[label].append(record)
    if not args.keep:
        shutil.rmtree(tmp_root, ignore_errors=True)

    summary = {c: summarize(runs[c]) for c in codes}
    first = codes[0]  # clumpdem's Python script with the first rolling model ("clumpdem" by default)
    base = summary[first].get("median")
    for c in codes[1:]:
        if base and summary[c].get("median"):
            summary[c]["clumpdem_ratio"] = base / summary[c]["median"]
        paired = [a["sphere_steps_per_s"] / b["sphere_steps_per_s"] for a, b in zip(runs[first], runs[c])
                  if "sphere_steps_per_s" in a and "sphere_steps_per_s" in b]
        if paired:  # rep i of clumpdem over rep i of the peer: less sensitive to load drifting between reps
            summary[c]["paired_ratio_median"] = statistics.median(paired)
            summary[c]["paired_ratios"] = paired
    # Per clumpdem run, the first model's rate over each other model's, rep by rep (paired).
    rolling_cost = {}
    for k in kinds:
        ref = k if models[0] == "none" else f"{k}+{models[0]}"
        for m in models[1:]:
            label = k if m == "none" else f"{k}+{m}"
            paired = [a["sphere_steps_per_s"] / b["sphere_steps_per_s"] for a, b in zip(runs[ref], runs[label])
                      if "sphere_steps_per_s" in a and "sphere_steps_per_s" in b]
            if paired:
                rolling_cost[f"{ref}/{label}"] = {"paired_ratio_median": statistics.median(paired),
                                                  "paired_ratios": paired}
    n = next((s["n_spheres"] for s in summary.values() if s.get("n_spheres")), None)
    print(f"\n{args.case}, {n} spheres, {args.steps} steps, median of {args.reps} (range); "
          f"clumpdem threads={args.threads}, peer ranks={args.peer_ranks}"
          + (f"; clumpdem rolling_model={','.join(models)} rolling_friction={args.rolling_friction}" if rolling else ""))
    if peers_note:
        print(peers_note)
    print(f"{'code':{w}s} {'sphere-steps/s':>14s} {'range':>21s} {'loop_s':>8s} {'RSS B/sphere':>12s} "
          f"{'contacts/sph':>12s} {'ke J':>10s} {'rebuilds':>8s} {'clumpdem/code':>13s}")
    for c in codes:
        s = summary[c]
        if not s.get("ok_runs"):
            print(f"{c:{w}s} {'failed':>14s}")
            continue
        ratio = "-" if c == first else fmt(s.get("clumpdem_ratio"), ".2f")
        paired = "-" if c == first else fmt(s.get("paired_ratio_median"), ".2f")
        span = f"({s['min']:.3g} - {s['max']:.3g})"
        print(f"{c:{w}s} {s['median']:14.4g} {span:>21s} {s['loop_s_median']:8.2f} {s['peak_rss_per_sphere']:12.0f} "
              f"{fmt(s.get('contacts_per_sphere'), '.3f'):>12s} {fmt(s.get('ke'), '.4g'):>10s} "
              f"{fmt(s.get('neighbor_rebuilds'), '.0f'):>8s} {ratio:>13s} {paired:>6s}")
    for pair, cost in rolling_cost.items():
        ratios = ", ".join(f"{r:.3f}" for r in cost["paired_ratios"])
        print(f"rolling cost {pair}: {cost['paired_ratio_median']:.3f} (median over reps of rep i's rate ratio: {ratios})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"case": args.case, "nz": args.nz, "steps": args.steps, "reps": args.reps,
                       "threads": args.threads, "peer_ranks": args.peer_ranks, "skipped": skipped,
                       "rolling_models": models, "rolling_friction": args.rolling_friction,
                       "rolling_cost": rolling_cost, "summary": summary, "runs": runs}, f, indent=1)
    failed = any(not summary[c].get("ok_runs") for c in codes)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
