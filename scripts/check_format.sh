#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Checks that every tracked C++ file is formatted by .clang-format (clang-format 14) and every
# source file has its SPDX line (scripts/spdx.py --check); exit 1 lists the others.
set -euo pipefail
cd "$(dirname "$0")/.."
cf=$(command -v clang-format-14 || command -v clang-format || true)
if [ -z "$cf" ]; then echo "check_format: clang-format not found" >&2; exit 1; fi
bad=()
while IFS= read -r f; do
  "$cf" --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done < <(git ls-files '*.cpp' '*.hpp' '*.h')
if [ ${#bad[@]} -gt 0 ]; then
  echo "check_format: not formatted (run: $cf -i FILE):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "check_format: $(git ls-files '*.cpp' '*.hpp' '*.h' | wc -l) files formatted"
/usr/bin/python3 scripts/spdx.py --check
