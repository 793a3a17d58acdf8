#!/usr/bin/env bash
# The calibration sweeps of docs/fidelity.md: each writes one markdown table (oops sweep) into
# OUT (default runs/calibration/), which the document quotes. About 10 minutes on 2 cores.
#
#   bash scripts/calibrate.sh [OUT]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
OOPS=${OOPS:-./build/oops}
OUT=${1:-runs/calibration}
mkdir -p "$OUT"
sweep() {  # NAME, then the arguments of oops sweep
  local name=$1
  shift
  echo "calibrate.sh: $name" >&2
  "$OOPS" sweep "$@" -j2 2>/dev/null >"$OUT/$name.md.tmp"
  mv "$OUT/$name.md.tmp" "$OUT/$name.md"
}

# the first family's boosts (1^n2^n, tasks 1..8)
sweep boosts symmetry --tasks 8 --max-phase 34 -a 'tasks.1.boost=[c2, defnp, calltp, endnp];[c1, c2];[c1, c2, defnp, calltp, endnp];[c2, defnp, endnp];[defnp, calltp, endnp];[c2, defnp, calltp, endnp, boostq];[c2, defnp, calltp, endnp, by2, dec, boostq];[c1, c2, defnp, calltp, endnp, by2, dec, boostq];[]'
# where grt stands in the opcode order, and which operand is on top
sweep order symmetry --tasks 4 --max-phase 30 -a 'language.instructions=as is;div before grt;geq before grt' -a 'semantics.operands=last on top;first on top'
# the instruction readings, one at a time
for axis in 'semantics.program_zero=running program;none' 'semantics.jumps=any code;own program' \
            'semantics.ds_code_end=halt;return' 'semantics.call_cost=1;0' 'semantics.goal_tests=charged;free' \
            'semantics.rt0=zero;nonpositive' 'semantics.first_task=fresh;both halves'; do
  sweep "$(echo "${axis%%=*}" | tr . -)" symmetry --tasks 5 --max-phase 30 -a "$axis"
done
# the data-as-code programs under the old boosts, and the rules that could stop them
sweep data-as-code symmetry --tasks 5 --max-phase 32 -a 'tasks.1.boost=[c1, c2]' -a 'semantics.jumps=any code;own program' -a 'semantics.ds_code_end=halt;return'
echo "calibrate.sh: tables in $OUT/" >&2
