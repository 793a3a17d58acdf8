#!/usr/bin/env python3
"""Judges the programs of a run_sample.py --tsv file by what they leave at their end: runs each
solved program with `oops exec` on its sequence's 10 training and 20 held-out terms, the goal
tested where the program ends, and counts those right on all of them. For a --goal-at
every_instruction run, this says how many of its "solved" compute the sequence.

    python3 bench/oeis/judge_at_end.py RUN.tsv [--oops build/oops]
"""
import sys, json, subprocess, os, tempfile, types
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import run_sample as rs
OOPS = sys.argv[sys.argv.index("--oops") + 1] if "--oops" in sys.argv else os.path.join(
    HERE, "..", "..", "build", "oops")
rows = rs.classes()
work = tempfile.mkdtemp()
a = types.SimpleNamespace(max_phase=32, train=10, test=20, goal_at="end")
train_ok = general = n = 0
for line in open(sys.argv[1]):
    if line.startswith("#"): continue
    q, cls, solved, gen, T, wall, prog = line.rstrip("\n").split("\t")
    if solved != "1": continue
    n += 1
    path = rs.experiment(work, q, [q], rows, a, False)
    # "c0 del" stands for the empty program (oops exec needs a token)
    out = subprocess.run([OOPS, "exec", "-e", path, "--json", prog or "c0 del"],
                         capture_output=True, text=True)
    j = json.loads(out.stdout)
    t = j["training"]; h = j.get("held_out", {"passed": 0, "total": 1})
    train_ok += t["passed"] == t["total"]
    general += t["passed"] == t["total"] and h["passed"] == h["total"]
subprocess.run(["rm", "-rf", work])
print(f"{n} solved in the run; by what they leave at their end: {train_ok} right on "
      f"all 10 training terms, {general} on all 30")
