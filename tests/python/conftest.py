import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# Scenario scripts are importable as modules (they build their worlds in functions).
sys.path.insert(0, os.path.join(ROOT, "scenarios"))
sys.path.insert(0, os.path.join(ROOT, "scenarios", "benchmarks"))
# Passive OpenMP waiting (read when the engine loads): the suite shares the cores with ctest
# and other jobs, where spinning worker threads slow everything down. Results do not depend on it.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
