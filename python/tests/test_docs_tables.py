# SPDX-License-Identifier: Apache-2.0
"""The tables in README.md and docs/*.md are the CLI's: the parameter tables
(`irnuc methods --markdown`), the command table (`irnuc --help`) and the format tables
(`irnuc formats --markdown`, the io library's catalogue, which the Python docstrings read too)."""
import os
import re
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


def test_readme_command_table_lists_every_command():
    cli = os.environ.get("IRNUC_CLI")
    if not cli:
        pytest.skip("IRNUC_CLI is not set (the irnuc binary to ask)")
    help_text = subprocess.run([cli, "--help"], capture_output=True, text=True).stdout
    names = [l.split()[0] for l in help_text.split("Subcommands:")[1].splitlines() if l.strip()]
    readme = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
    block = readme.split("<!-- irnuc commands -->")[1].split("<!-- end irnuc commands -->")[0]
    assert {"convert", "methods", "correct", "report"} <= set(names)
    for n in names:
        assert f"| `irnuc {n}` |" in block, n


def test_format_tables_and_docstrings_are_the_catalogue():
    cli = os.environ.get("IRNUC_CLI")
    if not cli:
        pytest.skip("IRNUC_CLI is not set (the irnuc binary to ask)")
    out = subprocess.run([cli, "formats", "--markdown"], capture_output=True, text=True,
                         check=True).stdout
    rows = [l for l in out.splitlines() if l.startswith("|")]
    names = [r.split("|")[1].strip() for r in rows[2:]]
    assert {"npy", "tiff", "png", "pgm", "video", "raw"} <= set(names), rows
    for rel in ("README.md", os.path.join("docs", "python.md")):
        text = open(os.path.join(ROOT, rel), encoding="utf-8").read()
        block = text.split("<!-- irnuc formats -->\n")[1].split("<!-- end irnuc formats -->")[0]
        assert block.splitlines() == rows, rel
    import irnuc
    for r in rows[2:]:
        cells = [c.strip() for c in r.split("|")[1:-1]]
        for ext in re.findall(r"`([^`]+)`", cells[1]):
            assert ext in irnuc.read.__doc__, ext
        for ext in re.findall(r"`([^`]+)`", cells[2]):
            assert ext in irnuc.write.__doc__, ext


def test_metric_table_in_docs_is_the_core_table():
    """docs/metrics.md's metric table is `irnuc metrics --markdown`, one row per entry of the
    core's table as Python sees it (irnuc.metric_table()), with its unit and direction."""
    cli = os.environ.get("IRNUC_CLI")
    if not cli:
        pytest.skip("IRNUC_CLI is not set (the irnuc binary to ask)")
    out = subprocess.run([cli, "metrics", "--markdown"], capture_output=True, text=True,
                         check=True).stdout
    rows = [l for l in out.splitlines() if l.startswith("|")]
    text = open(os.path.join(ROOT, "docs", "metrics.md"), encoding="utf-8").read()
    block = text.split("<!-- irnuc metrics -->\n")[1].split("<!-- end irnuc metrics -->")[0]
    assert block.splitlines() == rows
    import irnuc
    table = irnuc.metric_table()
    assert [r.split("|")[1].strip().strip("`") for r in rows[2:]] == [m["name"] for m in table]
    for r, m in zip(rows[2:], table):
        cells = [c.strip() for c in r.split("|")[1:-1]]
        assert cells[1] == (m["unit"] or "—"), r
        assert cells[2].startswith({"lower": "lower", "higher": "higher",
                                    "near_raw": "near"}[m["better"]]), r
        assert m["meaning"] in cells[4], r
