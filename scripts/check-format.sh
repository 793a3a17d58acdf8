#!/usr/bin/env bash
# Checks that every C++ source is formatted as .clang-format says (run by .ci/run).
# To fix: git ls-files '*.cpp' '*.hpp' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
command -v clang-format >/dev/null 2>&1 || { echo "check-format.sh: error: clang-format not found (bash scripts/setup.sh installs it)" >&2; exit 1; }
if ! git ls-files -z '*.cpp' '*.hpp' | xargs -0 clang-format --dry-run --Werror; then
  echo "check-format.sh: error: sources not formatted; run: git ls-files '*.cpp' '*.hpp' | xargs clang-format -i" >&2
  exit 1
fi
