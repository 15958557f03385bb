"""The parameter tables in README.md and docs/methods.md are the registry's (`irnuc methods --markdown`)."""
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_docs_parameter_tables_match_the_registry():
    cli = os.environ.get("IRNUC_CLI")
    if not cli:
        pytest.skip("IRNUC_CLI is not set (the irnuc binary to ask)")
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "docs_tables.py"), "--check",
                        "--cli", cli], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    n = int(r.stdout.split()[0])
    assert n >= 6, r.stdout  # kalman (README) and every method with parameters (docs/methods.md)
