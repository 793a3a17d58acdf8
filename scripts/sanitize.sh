#!/usr/bin/env bash
# Builds oops with AddressSanitizer and UBSan into build-sanitize/ and runs the fast tests there
# (.ci/run calls it after the Release tests; docs/reliability.md). Every memory error, leak or
# undefined behaviour fails the test that meets it.
#
#   bash scripts/sanitize.sh           # the fast tests (a few minutes)
#   bash scripts/sanitize.sh --all     # every test (slow: the physics and report tests too)
#
# -O1 keeps the build and the tests quick enough for CI; the benchmarks are left out, and so are the
# Python package (an ASan module would need libasan preloaded into python3) and the MPI backend
# (OpenMPI's own allocations at MPI_Init would be reported as leaks).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# the slow tests, left out of the fast set: each takes seconds in Release (MuJoCo walks, headless
# Chromium, ffmpeg, whole-run replays) and several times that under the sanitizers; the code they
# cover is the code the fast tests run
SLOW='^(PhysicsCache|ContinueRoot|ScorecardOfRuns|Render|RenderCli|Report|Bench|Replay)\.|^bench_signatures$|^layers$|^Resume\.AfterSigkillAtManyMoments$'

mkdir -p build-sanitize
LOG=build-sanitize/build.log
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" \
  -DOOPS_SANITIZE=ON -DOOPS_BENCH=OFF -DOOPS_PYTHON=OFF -DOOPS_MPI=OFF > "$LOG" 2>&1 || { cat "$LOG"; exit 1; }
cmake --build build-sanitize -j2 >> "$LOG" 2>&1 || { tail -50 "$LOG"; exit 1; }

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
if [ "${1:-}" = "--all" ]; then
  ctest --test-dir build-sanitize --output-on-failure -j2
else
  ctest --test-dir build-sanitize --output-on-failure -j2 -E "$SLOW"
fi
