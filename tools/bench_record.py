"""Cost of recording 3,000 bodies with a frame every step: time per step with and without
record(), min of R repeats (default 7) of 200 steps, as wall time and as the process's CPU time
(user + system, less disturbed by other processes on a loaded machine), and the file's writes
per frame (pwrite calls of HDF5's sec2 driver, counted with strace when it is installed).
Usage: .venv/bin/python tools/bench_record.py [label] [R]"""
import os, shutil, subprocess, sys, tempfile, time
import clumpdem as cd

def world():
    m = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0, name="glass")
    w = cd.World(threads=1)
    w.set_interaction(m, m, restitution=0.5)
    ball = cd.Template.sphere(radius=0.004, material=m)
    for i in range(3000):
        w.add_body(ball, position=(0.01 * (i % 15), 0.01 * ((i // 15) % 15), 0.1 + 0.01 * (i // 225)))
    w.dt = 1e-5
    return w

def per_step(record, repeats):
    best_wall = best_cpu = 1e9
    for r in range(repeats):
        w = world()
        d = tempfile.mkdtemp()
        if record:
            w.record(os.path.join(d, "r.h5"), every=1e-5)
        w.step(1)
        t, c = time.perf_counter(), time.process_time()
        w.step(200)
        best_wall = min(best_wall, (time.perf_counter() - t) / 200)
        best_cpu = min(best_cpu, (time.process_time() - c) / 200)
        w.close()
        shutil.rmtree(d)
    return best_wall, best_cpu

def writes_per_frame():
    """pwrite calls per frame: (writes of 201 steps - writes of 1 step) / 200."""
    if shutil.which("strace") is None:
        return None
    code = ("import sys, os, tempfile; sys.path.insert(0, %r); import bench_record as b; w = b.world(); "
            "w.record(os.path.join(tempfile.mkdtemp(), 'r.h5'), every=1e-5); w.step(int(sys.argv[1])); w.close()"
            % os.path.dirname(os.path.abspath(__file__)))
    counts = []
    for steps in (1, 201):
        r = subprocess.run(["strace", "-f", "-c", "-e", "trace=pwrite64", sys.executable, "-c", code, str(steps)],
                           capture_output=True, text=True)
        lines = [l for l in r.stderr.splitlines() if l.strip().endswith("pwrite64")]
        counts.append(int(lines[0].split()[3]) if lines else 0)
    return (counts[1] - counts[0]) / 200

if __name__ == "__main__":
    label = sys.argv[1] if len(sys.argv) > 1 else ""
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 7
    (aw, ac), (bw, bc) = per_step(False, repeats), per_step(True, repeats)
    wpf = writes_per_frame()
    print(f"{label}: wall: step {aw*1e3:.3f} ms, step+frame {bw*1e3:.3f} ms, frame {1e3*(bw-aw):.3f} ms; "
          f"cpu: step {ac*1e3:.3f} ms, step+frame {bc*1e3:.3f} ms, frame {1e3*(bc-ac):.3f} ms"
          + (f"; {wpf:.2f} writes per frame" if wpf is not None else ""))
