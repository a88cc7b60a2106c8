"""Cost of recording 3,000 bodies with a frame every step: wall time per step with and without
record(), min of 7 repeats of 200 steps. Usage: .venv/bin/python tools/bench_record.py [label]"""
import os, sys, tempfile, time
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

def per_step(record):
    best = 1e9
    for r in range(7):
        w = world()
        d = tempfile.mkdtemp()
        if record:
            w.record(os.path.join(d, "r.h5"), every=1e-5)
        w.step(1)
        t = time.perf_counter()
        w.step(200)
        best = min(best, (time.perf_counter() - t) / 200)
        w.close()
    return best

a, b = per_step(False), per_step(True)
print(f"{sys.argv[1] if len(sys.argv) > 1 else ''}: step {a*1e3:.3f} ms, step+frame {b*1e3:.3f} ms, frame {1e3*(b-a):.3f} ms")
