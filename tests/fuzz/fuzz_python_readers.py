#!/usr/bin/env python3
"""Fuzzing the Python voxel readers of clumpdem.io (read_npy, read_raw, read_slices with PNG
and TIFF, read_hdf5) by deterministic mutation of small valid files (docs/robustness.md).

A reader may reject an input only with ValueError (the documented error); any other
exception, a hang (more than --timeout seconds) or a MemoryError (memory is bounded by
RLIMIT_AS, --memory-mb) is a finding, saved to tests/fuzz/regressions/py_<reader>/.

    fuzz_python_readers.py --seconds 60 [--seed 1] [--readers npy,raw,...]   # fuzz
    fuzz_python_readers.py --executions 1000000 [--seed 1]   # fuzz each reader this many times
    fuzz_python_readers.py --replay DIR_OR_FILE... [--skip known_failures.txt]   # replay

io.py is loaded from bindings/python/clumpdem/io.py by path, so the compiled modules (and a
sanitized build of them) are not needed. Exit status 1 when anything was found or failed.
"""
from __future__ import annotations

import argparse
import hashlib
import importlib.util
import io
import os
import random
import resource
import signal
import struct
import sys
import tempfile
import time
import traceback
import warnings

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
REGRESSIONS = os.path.join(HERE, "regressions")


def load_io():
    spec = importlib.util.spec_from_file_location("clumpdem_io", os.path.join(ROOT, "bindings", "python", "clumpdem", "io.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


cio = load_io()
import numpy as np  # noqa: E402  (after io.py, which needs it too)


# --- The readers, each taking the bytes of one file (written to `path`) -----------------------
# The readers' own memory bound (max_bytes=), a quarter of RLIMIT_AS (set in main): a reader
# that allocates more than a few times what it accounts for is a finding (MemoryError), one
# that refuses an input over the bound is not.
MAX_BYTES = None


def run_npy(data: bytes, path: str):
    with open(path, "wb") as f:
        f.write(data)
    return cio.read_npy(path, max_bytes=MAX_BYTES)


def run_raw(data: bytes, path: str):
    # The first 5 bytes choose the call: shape (1..6 each), dtype, header offset; the rest is the file.
    if len(data) < 5:
        data = data + bytes(5 - len(data))
    dtypes = ["uint8", "<u2", ">i2", "<f4", "float64", "bool", "<i4"]
    shape = (data[0] % 6 + 1, data[1] % 6 + 1, data[2] % 6 + 1)
    dtype = dtypes[data[3] % len(dtypes)]
    offset = data[4] % 8
    with open(path, "wb") as f:
        f.write(data[5:])
    return cio.read_raw(path, shape, dtype=dtype, offset=offset, order="F" if data[4] & 8 else "C",
                        max_bytes=MAX_BYTES)


def run_slices(data: bytes, path: str):
    with open(path, "wb") as f:
        f.write(data)
    return cio.read_slices([path, path], max_bytes=MAX_BYTES)


def run_hdf5(data: bytes, path: str):
    with open(path, "wb") as f:
        f.write(data)
    return cio.read_hdf5(path, "image", max_bytes=MAX_BYTES)


READERS = {"npy": (run_npy, ".npy"), "raw": (run_raw, ".raw"), "png": (run_slices, ".png"),
           "tiff": (run_slices, ".tif"), "hdf5": (run_hdf5, ".h5")}


# --- Seeds: small valid files, made here (deterministic) --------------------------------------
def ball(n=6):
    i, j, k = np.indices((n, n, n))
    c = (n - 1) / 2
    return ((i - c) ** 2 + (j - c) ** 2 + (k - c) ** 2 <= (n / 2.5) ** 2).astype(np.uint8)


def seeds(reader: str) -> list[bytes]:
    out = []
    if reader == "npy":
        for a in (ball(), ball(4).astype(bool), ball(5).astype("<f4"), ball(3).astype(">i2")):
            b = io.BytesIO()
            np.save(b, a)
            out.append(b.getvalue())
    elif reader == "raw":
        a = ball(4)
        out.append(bytes([3, 3, 3, 0, 0]) + a.tobytes())  # shape (4, 4, 4) uint8, offset 0
        out.append(bytes([3, 3, 3, 3, 2]) + b"HD" + a.astype("<f4").tobytes())
    elif reader in ("png", "tiff"):
        from PIL import Image
        plane = ball(6)[:, :, 3]
        images = [Image.fromarray((plane * 200).astype(np.uint8)), Image.fromarray((plane * 200).astype(np.uint8)).convert("1"),
                  Image.fromarray(plane.astype(np.uint16) * 300)]
        if reader == "tiff":
            images.append(Image.fromarray(plane.astype(np.float32)))
        for im in images:
            b = io.BytesIO()
            im.save(b, format="PNG" if reader == "png" else "TIFF")
            out.append(b.getvalue())
    elif reader == "hdf5":
        import h5py
        with tempfile.TemporaryDirectory() as tmp:
            for i, a in enumerate((ball(), ball(4).astype("<f8"))):
                p = os.path.join(tmp, f"{i}.h5")
                with h5py.File(p, "w") as f:
                    f.create_dataset("image", data=a)
                with open(p, "rb") as f:
                    out.append(f.read())
    return out


# --- Mutation ---------------------------------------------------------------------------------
INTERESTING = [b"\x00", b"\xff", b"\x7f", b"\x80", b"\xff\xff\xff\xff", b"\x00\x00\x00\x80", b"\xff\xff\xff\x7f",
               b"'", b"(", b")", b",", b"{", b"}", b"\n", b"\xc3", b"\xe9", b"-1", b"999999999", b"1e308", b"nan"]


def mutate(rng: random.Random, data: bytes, pool: list[bytes]) -> bytes:
    b = bytearray(data)
    for _ in range(rng.choice((1, 1, 2, 3, 5, 8))):
        op = rng.randrange(7)
        if op == 0 and b:  # flip a bit
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
        elif op == 1 and b:  # random byte
            b[rng.randrange(len(b))] = rng.randrange(256)
        elif op == 2:  # interesting bytes, overwritten or inserted
            s = rng.choice(INTERESTING)
            i = rng.randrange(len(b) + 1)
            b[i:i + (len(s) if rng.random() < 0.5 else 0)] = s
        elif op == 3 and b:  # truncate
            del b[rng.randrange(len(b)):]
        elif op == 4 and b:  # delete a chunk
            i = rng.randrange(len(b))
            del b[i:i + rng.randrange(1, 64)]
        elif op == 5 and b:  # duplicate a chunk
            i = rng.randrange(len(b))
            b[i:i] = b[i:i + rng.randrange(1, 64)]
        elif op == 6:  # splice with another input
            other = rng.choice(pool)
            if other:
                i, j = rng.randrange(len(b) + 1), rng.randrange(len(other))
                b[i:] = other[j:]
    return bytes(b)


# --- Running one input ------------------------------------------------------------------------
class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang()


def check(reader: str, data: bytes, path: str, timeout: float):
    """None when the reader returned an occupancy array or raised ValueError; else the finding."""
    fn = READERS[reader][0]
    signal.setitimer(signal.ITIMER_REAL, timeout)
    try:
        r = fn(data, path)
        if not (isinstance(r, np.ndarray) and r.ndim == 3 and r.dtype == bool and r.any()):
            return f"returned {type(r).__name__} {getattr(r, 'shape', '')} {getattr(r, 'dtype', '')}, not a 3-D occupancy"
        return None
    except ValueError:
        return None
    except Hang:
        return f"hang (more than {timeout} s)"
    except BaseException as e:  # noqa: BLE001  (anything else is a finding; KeyboardInterrupt passes)
        if isinstance(e, KeyboardInterrupt):
            raise
        tb = traceback.extract_tb(e.__traceback__)
        top = f"{os.path.basename(tb[-1].filename)}:{tb[-1].lineno}" if tb else "?"
        return f"{type(e).__name__}: {str(e)[:200]} (at {top})"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)


def save(reader: str, data: bytes) -> str:
    d = os.path.join(REGRESSIONS, f"py_{reader}")
    os.makedirs(d, exist_ok=True)
    p = os.path.join(d, hashlib.sha1(data).hexdigest()[:12])
    with open(p, "wb") as f:
        f.write(data)
    return p


def fuzz(readers, seconds: float, seed: int, timeout: float, executions: int = 0) -> int:
    """Each reader for seconds / len(readers), or for `executions` inputs when that is > 0."""
    findings = 0
    per = seconds / len(readers)
    shm = "/dev/shm" if os.path.isdir("/dev/shm") else None  # the inputs in memory, not on disk
    with tempfile.TemporaryDirectory(dir=shm) as tmp:
        for reader in readers:
            rng = random.Random(f"{seed}-{reader}")
            pool = seeds(reader)
            path = os.path.join(tmp, "input" + READERS[reader][1])
            for s in pool:
                f = check(reader, s, path, timeout)
                if f:
                    print(f"py_{reader}: the seed fails: {f}")
                    return 1
            seen = set()
            n, t0 = 0, time.monotonic()
            while (n < executions) if executions > 0 else (time.monotonic() - t0 < per):
                data = mutate(rng, rng.choice(pool), pool)
                n += 1
                f = check(reader, data, path, timeout)
                if f:
                    kind = f.split(":")[0].split(" (")[0]
                    if kind not in seen:  # one file per kind of finding and reader
                        seen.add(kind)
                        findings += 1
                        print(f"py_{reader}: {f}\n  saved {os.path.relpath(save(reader, data), ROOT)}")
                elif len(pool) < 256 and rng.random() < 0.02:
                    pool.append(data)  # a valid or cleanly rejected mutant, kept for more mutation
            dt = time.monotonic() - t0
            print(f"py_{reader}: {n} executions in {dt:.0f} s ({n / dt:.0f}/s), {len(seen)} finding(s)")
    return 1 if findings else 0


def replay(paths, skip_file, timeout: float) -> int:
    skip = set()
    if skip_file:
        with open(skip_file) as f:
            skip = {line.split()[0] for line in f if line.strip() and not line.startswith("#")}
    files = []
    for p in paths:
        files += sorted(os.path.join(p, n) for n in os.listdir(p) if not n.startswith(".")) if os.path.isdir(p) else [p]
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for p in files:
            reader = os.path.basename(os.path.dirname(os.path.abspath(p))).removeprefix("py_")
            key = f"py_{reader}/{os.path.basename(p)}"
            if key in skip:
                print(f"skipped (listed as a known failure): {key}")
                continue
            with open(p, "rb") as f:
                data = f.read()
            finding = check(reader, data, os.path.join(tmp, "input" + READERS[reader][1]), timeout)
            print(f"replay {key}: {finding or 'ok'}")
            bad += finding is not None
    print(f"replayed {len(files)} inputs, {bad} failing")
    return 1 if bad else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=60.0, help="fuzzing time for all readers together")
    ap.add_argument("--executions", type=int, default=0,
                    help="inputs per reader (instead of --seconds; the 10^6 of docs/robustness.md)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--readers", default=",".join(READERS))
    ap.add_argument("--timeout", type=float, default=10.0, help="seconds per input before it counts as a hang")
    ap.add_argument("--memory-mb", type=int, default=2048, help="RLIMIT_AS of the process")
    ap.add_argument("--replay", nargs="+", metavar="PATH")
    ap.add_argument("--skip", help="known_failures.txt: entries py_<reader>/<name> not replayed")
    a = ap.parse_args()
    resource.setrlimit(resource.RLIMIT_AS, (a.memory_mb << 20, resource.getrlimit(resource.RLIMIT_AS)[1]))
    global MAX_BYTES
    MAX_BYTES = (a.memory_mb << 20) // 4
    signal.signal(signal.SIGALRM, _alarm)
    warnings.simplefilter("ignore")  # NumPy's and Pillow's warnings about odd files are not findings
    if a.replay:
        return replay(a.replay, a.skip, a.timeout)
    readers = a.readers.split(",")
    for r in readers:
        if r not in READERS:
            ap.error(f"unknown reader '{r}' (choose from {', '.join(READERS)})")
    return fuzz(readers, a.seconds, a.seed, a.timeout, a.executions)


if __name__ == "__main__":
    sys.exit(main())
