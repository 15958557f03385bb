#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Keeps the generated tables in README.md and docs/*.md equal to what the irnuc CLI prints.

A parameter table is the block between `<!-- irnuc methods NAME -->` and
`<!-- end irnuc methods -->` (`irnuc methods NAME --markdown`); the command table is the block
between `<!-- irnuc commands -->` and `<!-- end irnuc commands -->` (every subcommand of
`irnuc --help` with its description); the format table is the block between
`<!-- irnuc formats -->` and `<!-- end irnuc formats -->` (`irnuc formats --markdown`, the
io library's format catalogue); the metric table is the block between `<!-- irnuc metrics -->`
and `<!-- end irnuc metrics -->` (`irnuc metrics --markdown`, the core's metric table).
Usage: docs_tables.py [--check] [--cli PATH]  (default: rewrite the blocks; --check: exit 1 and
list the blocks that differ).
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FILES = ["README.md", "docs/methods.md", "docs/python.md", "docs/metrics.md"]
BLOCK = re.compile(r"(<!-- irnuc methods ([a-z0-9-]+) -->\n)(.*?)(<!-- end irnuc methods -->)", re.S)
COMMANDS = re.compile(r"(<!-- irnuc commands -->\n)(.*?)(<!-- end irnuc commands -->)", re.S)
FORMATS = re.compile(r"(<!-- irnuc formats -->\n)(.*?)(<!-- end irnuc formats -->)", re.S)
METRICS = re.compile(r"(<!-- irnuc metrics -->\n)(.*?)(<!-- end irnuc metrics -->)", re.S)


def table(cli, name):
    out = subprocess.run([cli, "methods", name, "--markdown"], check=True, capture_output=True,
                         text=True).stdout
    # The parameter table, then the diagnostics table: each a block of "|" lines, kept apart.
    blocks, cur = [], []
    for line in out.splitlines() + [""]:
        if line.startswith("|"):
            cur.append(line)
        elif cur:
            blocks.append("\n".join(cur) + "\n")
            cur = []
    if not blocks or not blocks[0].startswith("| flag"):
        blocks.insert(0, "No parameters.\n")
    return "\n".join(blocks)


def commands(cli):
    """The markdown table of `irnuc --help`'s subcommands, in its order."""
    out = subprocess.run([cli, "--help"], check=True, capture_output=True, text=True).stdout
    rows, inside = [], False
    for line in out.splitlines():
        if line.strip().endswith(":") and not line.startswith(" "):
            inside = line.strip() == "Subcommands:"
            continue
        m = re.match(r"^  ([a-z][a-z0-9-]*)\s+(\S.*)$", line) if inside else None
        if m:
            rows.append(f"| `irnuc {m.group(1)}` | {m.group(2).replace('|', chr(92) + '|')} |")
        elif inside and line.startswith("    ") and rows:  # a wrapped description
            rows[-1] = rows[-1][:-2] + " " + line.strip() + " |"
    if not rows:
        raise SystemExit(f"{cli} --help lists no subcommands")
    return "| command | what it does |\n|---|---|\n" + "\n".join(rows) + "\n"


def formats(cli):
    """The markdown table of the format catalogue."""
    out = subprocess.run([cli, "formats", "--markdown"], check=True, capture_output=True,
                         text=True).stdout
    rows = [l for l in out.splitlines() if l.startswith("|")]
    if len(rows) < 3:
        raise SystemExit(f"{cli} formats --markdown lists no format")
    return "\n".join(rows) + "\n"


def metrics(cli):
    """The markdown table of the metric table."""
    out = subprocess.run([cli, "metrics", "--markdown"], check=True, capture_output=True,
                         text=True).stdout
    rows = [l for l in out.splitlines() if l.startswith("|")]
    if len(rows) < 3:
        raise SystemExit(f"{cli} metrics --markdown lists no metric")
    return "\n".join(rows) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="report differences, change nothing")
    ap.add_argument("--cli", default=os.environ.get("IRNUC_CLI",
                                                    os.path.join(ROOT, "build/tools/irnuc/irnuc")))
    a = ap.parse_args()
    stale, blocks = [], 0
    for rel in FILES:
        path = os.path.join(ROOT, rel)
        with open(path, encoding="utf-8") as f:
            text = f.read()

        def fill(m):
            nonlocal blocks
            blocks += 1
            want = table(a.cli, m.group(2))
            if m.group(3) != want:
                stale.append(f"{rel}: {m.group(2)}")
            return m.group(1) + want + m.group(4)

        def whole_table(label, make):
            """The filler of a block that holds one table, make(cli), named `label`."""
            def fill_block(m):
                nonlocal blocks
                blocks += 1
                want = make(a.cli)
                if m.group(2) != want:
                    stale.append(f"{rel}: {label}")
                return m.group(1) + want + m.group(3)
            return fill_block

        new = BLOCK.sub(fill, text)
        for block, label, make in ((COMMANDS, "commands", commands), (FORMATS, "formats", formats),
                                    (METRICS, "metrics", metrics)):
            new = block.sub(whole_table(label, make), new)
        if not a.check and new != text:
            fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), prefix=".docs_tables.")
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(new)
            os.replace(tmp, path)
    if a.check and stale:
        print("tables differ from `irnuc methods NAME --markdown` / `irnuc --help` / "
              "`irnuc formats --markdown` / `irnuc metrics --markdown` (run "
              "scripts/docs_tables.py):\n  " + "\n  ".join(stale), file=sys.stderr)
        return 1
    print(f"{blocks} tables {'checked' if a.check else 'written'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
