#!/usr/bin/env python3
"""Runs oops on each sequence of sample.tsv as an examples family and prints a table: does the
program found on the first TRAIN terms give each of the next TEST terms (held out, never searched)?

    python3 bench/oeis/run_sample.py [--oops build/oops] [--goal-at end|every_instruction]
                                     [--train 10] [--test 20] [--seconds 60] [--max-phase 34]

A benchmark, not a test: wall times vary; every other figure is a function of the sample and the
options. Results go to a temporary folder, removed at the end unless --keep DIR is given.
"""
import argparse, json, os, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
LANGUAGE = ["c0", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8", "c9", "inc", "dec", "by2", "add",
            "sub", "mul", "div", "powr", "up", "ex", "del"]


def sample():
    for line in open(os.path.join(HERE, "sample.tsv")):
        if line.startswith("#") or not line.strip():
            continue
        a, ops, name, terms = line.rstrip("\n").split("\t")
        yield a, int(ops), name, [int(t) for t in terms.split(",")]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--oops", default=os.path.join(HERE, "..", "..", "build", "oops"))
    p.add_argument("--goal-at", default="end", choices=["end", "every_instruction"])
    p.add_argument("--train", type=int, default=10)
    p.add_argument("--test", type=int, default=20)
    p.add_argument("--seconds", type=float, default=60)
    p.add_argument("--max-phase", type=int, default=34)
    p.add_argument("--keep", help="keep the experiments and run directories here")
    a = p.parse_args()
    work = a.keep or tempfile.mkdtemp(prefix="oops-oeis-")
    os.makedirs(work, exist_ok=True)
    print(f"goal_at = {a.goal_at}, train {a.train}, test {a.test}, max_phase {a.max_phase}, "
          f"{a.seconds:g} s a sequence")
    print(f"{'sequence':9} {'ops':>3}  {'solved':7} {'held out':9} {'wall s':>7}  program")
    general = 0
    rows = list(sample())
    for anum, ops, name, terms in rows:
        ex = ", ".join("{in = %d, out = %d}" % (n, v) for n, v in enumerate(terms[:a.train + a.test]))
        toml = (f'name = "{anum}"\ndescription = "{name}"\n[language]\ninstructions = '
                f'{json.dumps(LANGUAGE)}\n[search]\nmax_phase = {a.max_phase}\n[[tasks]]\n'
                f'domain = "examples"\noptions = {{ exact_stack = true, goal_at = "{a.goal_at}", '
                f'train = {a.train}, test = "rest", examples = [{ex}] }}\n')
        path = os.path.join(work, anum + ".toml")
        with open(path, "w") as f:
            f.write(toml)
        out = os.path.join(work, anum)
        t0 = time.time()
        try:
            subprocess.run([a.oops, "run", path, "-q", "--out", out], capture_output=True,
                           timeout=a.seconds)
        except subprocess.TimeoutExpired:
            pass
        wall = time.time() - t0
        try:
            tasks = json.load(open(os.path.join(out, "summary.json")))["tasks"]
        except (OSError, ValueError):
            tasks = []
        last = tasks[-1] if tasks else {}  # the one task: all TRAIN terms at once
        solved = last.get("solved", False)
        h = last.get("held_out") if solved else None
        held = f"{h['passed']}/{h['total']}" if h else "-"
        general += bool(h and h["passed"] == h["total"])
        print(f"{anum:9} {ops:>3}  {('yes' if solved else 'no'):7} {held:9} {wall:7.1f}  "
              f"{last.get('program', '') if solved else ''}")
    print(f"{general} of {len(rows)} generalize to every held-out term")
    if not a.keep:
        subprocess.run(["rm", "-rf", work])


if __name__ == "__main__":
    sys.exit(main())
