# SPDX-License-Identifier: Apache-2.0
"""scripts/spdx.py: the SPDX line after a shebang and before the purpose line, once, and the
check mode that scripts/check_format.sh runs over the repository."""
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "spdx.py")


def spdx(*args):
    return subprocess.run([sys.executable, SCRIPT, *map(str, args)], capture_output=True,
                          text=True)


def test_inserts_once_in_the_right_place(tmp_path):
    files = {
        "a.cpp": "// Purpose of a.\n#include <x>\n",
        "b.py": '#!/usr/bin/env python3\n"""Purpose of b."""\nimport os\n',
        "c.sh": "#!/usr/bin/env bash\n# Purpose of c.\nset -e\n",
        "CMakeLists.txt": "# Purpose of the build.\nproject(x)\n",
        "d.cmake.in": "# Purpose of d.\n",
        "notes.md": "# not a source file\n",
        "e.py": '"""Mentions SPDX-License-Identifier: Apache-2.0 in its purpose."""\n',
    }
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    os.chmod(tmp_path / "c.sh", 0o755)
    paths = [tmp_path / n for n in files]
    assert spdx("--check", *paths).returncode == 1
    r = spdx(*paths)
    assert r.returncode == 0 and "6 files" in r.stdout, r.stdout
    read = {n: (tmp_path / n).read_text() for n in files}
    assert read["a.cpp"] == "// SPDX-License-Identifier: Apache-2.0\n" + files["a.cpp"]
    assert read["b.py"].splitlines()[:3] == [
        "#!/usr/bin/env python3", "# SPDX-License-Identifier: Apache-2.0", '"""Purpose of b."""']
    assert read["c.sh"].splitlines()[1] == "# SPDX-License-Identifier: Apache-2.0"
    assert read["CMakeLists.txt"].startswith("# SPDX-License-Identifier: Apache-2.0\n# Purpose")
    assert read["notes.md"] == files["notes.md"]
    assert read["e.py"].startswith("# SPDX-License-Identifier: Apache-2.0\n\"\"\"Mentions")
    assert os.access(tmp_path / "c.sh", os.X_OK)
    # Idempotent: a second run changes nothing, and the check passes.
    assert "0 files" in spdx(*paths).stdout
    assert {n: (tmp_path / n).read_text() for n in files} == read
    assert spdx("--check", *paths).returncode == 0
    # The docstring is still the module's docstring.
    ns = {}
    exec(compile(read["b.py"].replace("import os\n", ""), "b.py", "exec"), ns)
    assert ns["__doc__"] == "Purpose of b."
