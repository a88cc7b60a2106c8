"""docs/method.md's table of contact sub-models is the registration table's (tools/contact_model_table.py)."""
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_method_md_table_is_current():
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "contact_model_table.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
