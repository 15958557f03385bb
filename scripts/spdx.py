#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Puts an `SPDX-License-Identifier: Apache-2.0` line into every source file (idempotent).

C++ (.cpp .hpp .h .cc) get `// SPDX-License-Identifier: Apache-2.0`; CMake (CMakeLists.txt,
.cmake, .cmake.in), Python (.py) and shell (.sh) get `# SPDX-License-Identifier: Apache-2.0`.
The line goes first, after a shebang when there is one, so the purpose line follows it. A file
whose first (or, after a shebang, second) line is already such a line is left as it is.
Usage: spdx.py [--check] [FILE...]   (default: every file `git ls-files` lists in the
repository; --check: change nothing, list the files without the line and exit 1 if any).
"""
import argparse
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LICENSE = "Apache-2.0"
TAG = "SPDX-License-Identifier:"
SLASH = (".cpp", ".hpp", ".h", ".cc")
HASH = (".py", ".sh", ".cmake", ".cmake.in")
SKIP_DIRS = (".ci/",)  # the CI entry point is left as it is


def comment(path):
    """The comment leader for `path`, or None when it is not a source file handled here."""
    name = os.path.basename(path)
    if name.endswith(SLASH):
        return "//"
    if name == "CMakeLists.txt" or name.endswith(HASH):
        return "#"
    return None


def tracked():
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, check=True, capture_output=True,
                         text=True).stdout
    return [os.path.join(ROOT, p) for p in out.splitlines()
            if not p.startswith(SKIP_DIRS) and comment(p)]


def with_spdx(text, lead):
    """`text` with the SPDX line added, or None when it already has one."""
    lines = text.splitlines(keepends=True)
    if any(l.startswith(f"{lead} {TAG}") for l in lines[:2]):
        return None
    at = 1 if lines and lines[0].startswith("#!") else 0
    lines.insert(at, f"{lead} {TAG} {LICENSE}\n")
    return "".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="list files without the line, exit 1")
    ap.add_argument("files", nargs="*", help="files to handle (default: the tracked ones)")
    a = ap.parse_args()
    files = a.files or tracked()
    missing = []
    for path in files:
        lead = comment(path)
        if lead is None or not os.path.isfile(path):
            continue
        with open(path, encoding="utf-8") as f:
            text = f.read()
        new = with_spdx(text, lead)
        if new is None:
            continue
        missing.append(os.path.relpath(path, ROOT))
        if not a.check:
            mode = os.stat(path).st_mode
            fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), prefix=".spdx.")
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(new)
            os.chmod(tmp, mode)  # scripts stay executable
            os.replace(tmp, path)
    if a.check:
        if missing:
            print(f"spdx: {len(missing)} files without `{TAG} {LICENSE}` (run scripts/spdx.py):"
                  "\n  " + "\n  ".join(missing), file=sys.stderr)
            return 1
        print(f"spdx: every one of {len(files)} source files has the line")
        return 0
    print(f"spdx: added the line to {len(missing)} files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
