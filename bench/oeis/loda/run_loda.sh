#!/usr/bin/env bash
# Reproduce the LODA-miner run on bench/oeis/sample300 (see README.md).
#
# Usage: run_loda.sh LODA_BIN PROGRAMS_GIT SAMPLE_DIR WORK_DIR [PER_CLASS] [BUDGET_S] [JOBS] [PROFILE]
#   LODA_BIN      loda executable built from loda-lang/loda-cpp (src/: make -f Makefile.linux-x86.mk)
#   PROGRAMS_GIT  git dir of loda-lang/loda-programs at 8869aa54ee614fbd42adaa0419521c24eccc0290
#   SAMPLE_DIR    bench/oeis/sample300
#   WORK_DIR      scratch folder (about 1.3 GB)
#   PER_CLASS     first N sequences of each length class in A-number order (default 10)
#   BUDGET_S      CPU seconds of mining per sequence, start-up excluded (default 60)
#   JOBS          sequences mined at the same time, one process each (default 2)
#   PROFILE       miner profile of miners.json, -i option (default 0 = "mutate", the default
#                 of a plain `loda mine`)
# Output: WORK_DIR/out/{runs.tsv,results.tsv,logs/...}. No network is used.
set -euo pipefail
LODA=$(readlink -f "$1"); PGIT=$(readlink -f "$2"); SAMPLE=$(readlink -f "$3"); W=$4
PER=${5:-10}; BUDGET=${6:-60}; JOBS=${7:-2}; PROFILE=${8:-0}
HERE=$(cd "$(dirname "$0")" && pwd)
LODA_SRC=$(dirname "$(readlink -f "$LODA")")
[ -f "$LODA_SRC/../miners.default.json" ] && MINERS=$LODA_SRC/../miners.default.json || MINERS=$LODA_SRC/miners.default.json
mkdir -p "$W"; W=$(readlink -f "$W")
OUT=$W/out; mkdir -p "$OUT/logs"

# 1. programs without the 300 targets, sequence data, b-files
[ -f "$W/targets.txt" ] || python3 "$HERE/prepare.py" "$PGIT" "$SAMPLE" "$W"

# 2. one LODA_HOME per job (shared read-only data by symlink; own deny list, local, stats)
make_home() {
  local H=$W/home$1
  [ -f "$H/setup.json" ] && return 0
  mkdir -p "$H/seqs/oeis" "$H/programs/oeis" "$H/programs/local"
  for f in stripped names offsets b; do ln -sfn "$W/seqs/oeis/$f" "$H/seqs/oeis/$f"; done
  for d in "$W"/programs/oeis/*/; do ln -sfn "${d%/}" "$H/programs/oeis/"; done
  cp "$W"/programs/oeis/*.txt "$H/programs/oeis/"
  for d in templates patterns general scripts; do ln -sfn "$W/programs/$d" "$H/programs/$d"; done
  echo 1 > "$H/programs/local/.update"
  cp "$MINERS" "$H/miners.json"
  # local mode: no submissions; huge update intervals: never download OEIS data / git pull
  echo '{"miningMode":"local","oeisUpdateInterval":100000,"githubUpdateInterval":100000,"maxProgramAge":-1,"submittedBy":"bench"}' > "$H/setup.json"
}
for ((j=0; j<JOBS; j++)); do make_home $j; done
# program statistics: generate once (loda does it on first start), copy to the other homes
if [ ! -d "$W/home0/stats" ]; then
  (cd "$W" && LODA_HOME=$W/home0/ timeout 300 "$LODA" mine -i "$PROFILE" > "$OUT/logs/stats.log" 2>&1 & pid=$!
   while ! grep -q "Mining programs" "$OUT/logs/stats.log" 2>/dev/null; do sleep 1; done; kill $pid; wait $pid || true)
fi
for ((j=1; j<JOBS; j++)); do [ -d "$W/home$j/stats" ] || cp -r "$W/home0/stats" "$W/home$j/"; done
rm -rf "$W"/home*/programs/local/A*.asm

# 3. selection: first PER of each class in A-number order
awk -F'\t' -v n="$PER" '!/^#/ && c[$3]++ < n {print $1"\t"$3"\t"$2"\t"$4}' "$SAMPLE/classes.tsv" > "$OUT/selection.tsv"

# 4. mine each selected sequence alone, JOBS at a time
worker() {
  local j=$1
  awk -v j="$j" -v m="$JOBS" '(NR-1) % m == j {print $1}' "$OUT/selection.tsv" | while read -r a; do
    [ -f "$OUT/logs/$a.done" ] && continue
    python3 "$HERE/mine_one.py" "$LODA" "$W/home$j" "$W" "$a" "$BUDGET" "$PROFILE" "$OUT/logs/$a.log" > "$OUT/logs/$a.done.tmp"
    mv "$OUT/logs/$a.done.tmp" "$OUT/logs/$a.done"
  done
}
for ((j=0; j<JOBS; j++)); do worker $j & done
wait
cat "$OUT"/logs/*.done | sort > "$OUT/runs.tsv"

# 5. check found programs with `loda eval -t 30` against the sample's 30 terms;
#    write out/results.tsv and print the table by class
python3 "$HERE/check_results.py" "$LODA" "$W/home0" "$SAMPLE" "$OUT" | tee "$OUT/table.tsv"
echo "results: $OUT/results.tsv"
