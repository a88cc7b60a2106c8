"""Shared parts of the settle_* benchmark scripts (../shared/benchmarks/, clumpdem's versions).

The material, the box of walls, the command line, the timed loop and the printed lines are the
same for settle_spheres.py and settle_clumps.py; only the lattice differs. compare.py parses the
printed lines (``sphere_steps_per_s=``), so keep their format.

Rolling resistance: ``--rolling-model cdt|epsd`` (``--rolling-friction``, default 0.1 with a
model) passes ``rolling_model=`` and ``rolling_friction=`` to ``set_interaction`` for the one
material pair (spheres and walls alike); the head line then ends with ``rolling_model=...
rolling_friction=...``. The default ``none`` passes neither keyword, so the calls and the
printed lines are those of the scripts before the option existed.

Threads: ``--threads K`` sets ``OMP_NUM_THREADS=K`` in the environment. The OpenMP runtime reads
it when the compiled module loads, so call :func:`threads_from_argv` *before* ``import clumpdem``
(the scripts do); compare.py also passes ``OMP_NUM_THREADS`` to the child's environment.
"""
from __future__ import annotations

import argparse
import os
import random
import resource
import sys
import time

RADIUS = 1e-3
SKIN = 2e-4   # as the peers' "neighbor 0.0002 bin"
DT = 5e-6
ROLLING_MODELS = ("none", "cdt", "epsd")
ROLLING_FRICTION = 0.1  # mu_r when --rolling-model is given without --rolling-friction


def threads_from_argv(argv: list[str] | None = None) -> int | None:
    """Sets OMP_NUM_THREADS from ``--threads K`` / ``--threads=K`` in argv (before clumpdem loads)."""
    argv = sys.argv[1:] if argv is None else argv
    value = None
    for i, a in enumerate(argv):
        if a == "--threads" and i + 1 < len(argv):
            value = argv[i + 1]
        elif a.startswith("--threads="):
            value = a.split("=", 1)[1]
    if value is None:
        return None
    os.environ["OMP_NUM_THREADS"] = str(int(value))
    return int(value)


def peak_rss_bytes() -> int:
    """Peak resident set size of this process so far (ru_maxrss is in KiB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def parse_args(description: str, nx: int, nz: int, steps: int = 10000) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--nx", type=int, default=nx, help=f"lattice sites along x and y (default {nx})")
    ap.add_argument("--nz", type=int, default=nz, help=f"lattice layers (default {nz})")
    ap.add_argument("--steps", type=int, default=steps, help=f"timed steps (default {steps})")
    ap.add_argument("--broadphase", default="grid")
    ap.add_argument("--threads", type=int, default=None,
                    help="OpenMP threads (sets OMP_NUM_THREADS; default: the environment's)")
    ap.add_argument("--rolling-model", choices=ROLLING_MODELS, default="none",
                    help="rolling resistance of the material pair (default none: the law without it)")
    ap.add_argument("--rolling-friction", type=float, default=None,
                    help=f"rolling friction mu_r with --rolling-model cdt|epsd (default {ROLLING_FRICTION})")
    args = ap.parse_args()
    if args.rolling_model == "none":
        if args.rolling_friction is not None:
            ap.error("--rolling-friction needs --rolling-model cdt or epsd")
    elif args.rolling_friction is None:
        args.rolling_friction = ROLLING_FRICTION
    return args


def rolling_keywords(args) -> dict:
    """The set_interaction keywords of --rolling-model / --rolling-friction (none: no keywords)."""
    if getattr(args, "rolling_model", "none") == "none":
        return {}
    return {"rolling_model": args.rolling_model, "rolling_friction": args.rolling_friction}


def rolling_head(args) -> str:
    """What the head line gains with a rolling model ("" for none)."""
    kw = rolling_keywords(args)
    return "".join(f" {k}={v}" for k, v in kw.items())


def glass(cd):
    """rho = 2500 kg/m^3, E = 1e7 Pa, nu = 0.3 (e = 0.5, mu = 0.5 set by :func:`new_world`)."""
    return cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0, name="glass")


def new_world(cd, mat, length: float, broadphase: str = "grid", interaction: dict | None = None):
    """World with gravity -9.81 z, floor z = 0 and four side walls at x, y = 0 and length; open top.
    ``interaction``: further set_interaction keywords (:func:`rolling_keywords`)."""
    world = cd.World(gravity=(0, 0, -9.81), broadphase=broadphase)
    world.set_interaction(mat, mat, restitution=0.5, friction=0.5, **(interaction or {}))
    world.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=mat)
    world.add_plane(point=(0, 0, 0), normal=(1, 0, 0), material=mat)
    world.add_plane(point=(length, 0, 0), normal=(-1, 0, 0), material=mat)
    world.add_plane(point=(0, 0, 0), normal=(0, 1, 0), material=mat)
    world.add_plane(point=(0, length, 0), normal=(0, -1, 0), material=mat)
    return world


def fill_lattice(world, template, nx: int, nz: int, spacing: float, seed: int) -> None:
    """nx x nx x nz bodies of `template` at ((i, j, k) + 1/2) spacing, identity orientation,
    velocity components uniform in [-0.01, 0.01] m/s, drawn body by body (i fastest, then j,
    then k), x, y, z for each body, from Python's standard ``random.Random(seed)`` (Mersenne
    Twister, ``uniform``). The case lets each code use its own generator; the standard one
    keeps ``numpy.random`` (and the libcrypto it loads, about 3.5 MiB resident) out of the
    process."""
    rng = random.Random(seed)
    for k in range(nz):
        for j in range(nx):
            for i in range(nx):
                pos = ((i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing)
                vel = (rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01))
                world.add_body(template, position=pos, velocity=vel)


def finish_setup(world) -> None:
    world.dt = DT
    world.skin = SKIN
    # The engine runs one thread unless told: --threads K (OMP_NUM_THREADS) sets world.threads.
    threads = os.environ.get("OMP_NUM_THREADS")
    if threads is not None and hasattr(world, "threads"):
        world.threads = int(threads)


def timed_loop(world, steps: int) -> float:
    """One untimed step (first neighbour build and forces), then the timed loop; returns seconds."""
    world.step(1)
    if hasattr(world, "reset_stage_times"):
        world.reset_stage_times()
    start = time.perf_counter()
    world.step(steps)
    return time.perf_counter() - start


def report(case: str, world, steps: int, loop: float, rss0: int, clumps: bool = False, head_extra: str = "") -> None:
    """The benchmark's lines. Contacts per sphere count sphere pairs of different bodies (no walls),
    from ``World.contact_counts()`` (no arrays of the contacts are built). ``head_extra`` ends the
    head line (:func:`rolling_head`)."""
    n = world.n_spheres
    sphere_contacts = world.contact_counts()["sphere_sphere"]
    rss = peak_rss_bytes()
    threads = os.environ.get("OMP_NUM_THREADS")
    head = f"{case} N={n} steps={steps} broadphase={world.broadphase}"
    if clumps:
        head += f" clumps={world.n_bodies}"
    if threads is not None:
        head += f" threads={threads}"
    print(head + head_extra)
    rate = f"loop_s={loop:.3f} sphere_steps_per_s={n * steps / loop:.4g}"
    if clumps:
        rate += f" clump_steps_per_s={world.n_bodies * steps / loop:.4g}"
    print(rate)
    print(f"peak_rss_bytes={rss} per_sphere={rss / n:.0f} world_per_sphere={(rss - rss0) / n:.0f}")
    print(f"contacts_per_sphere={2 * sphere_contacts / n:.3f} neighbor_rebuilds={world.neighbor_rebuilds} "
          f"ke={world.kinetic_energy():.4g} J")
    # Where the loop's time went (World.stage_times, docs/python-api.md), s.
    stages = getattr(world, "stage_times", None)
    if stages is not None:
        print(" ".join(f"stage_{k}_s={v:.3f}" for k, v in stages.items() if k != "steps"))
