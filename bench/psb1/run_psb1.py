#!/usr/bin/env python3
"""The PSB1 benchmark: the suite's 13 integer problems, each a problem of the examples domain
trained on its edge cases plus sampled random ones and judged on held-out random cases (the
suite's protocol, make_cases.py), searched by oops with one stated language. Prints a line per
problem: solved on training, right on every test case, the program, and the wall time.

    python3 bench/psb1/run_psb1.py [--seeds 1] [--max-phase 32] [--seconds 60] [--jobs 2]

A benchmark, not a test: wall times vary with the machine; the rest is a function of the seed,
the budget and the language (a run cut by --seconds depends on the machine too, and says so).
"""
import argparse, json, os, subprocess, sys, tempfile, time
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
PROBLEMS = ["collatz-numbers", "sum-of-squares", "smallest", "small-or-large", "grade",
            "count-odds", "last-index-of-zero", "negative-to-zero", "vectors-summed",
            "mirror-image", "even-squares", "for-loop-index", "digits"]
# arithmetic and comparisons, stack shuffles, and the jumps that make loops (docs/semantics.md)
LANGUAGE = ["c0", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8", "c9", "inc", "dec", "neg",
            "add", "sub", "mul", "div", "mod", "up", "ex", "del", "grt", "eq", "geq", "not",
            "and", "or", "min", "max", "jmp1", "pip"]


def one(a, work, name, seed):
    cases = os.path.join(work, f"{name}-{seed}")
    subprocess.run([sys.executable, os.path.join(HERE, "make_cases.py"), name, "--seed",
                    str(seed), "--out", cases], check=True, capture_output=True)
    text = (f'name = "{name}"\ndescription = "PSB1 {name}, seed {seed}"\n'
            f'[language]\ninstructions = {json.dumps(LANGUAGE)}\n'
            f'[search]\nmax_phase = {a.max_phase}\nincremental = false\n'
            f'[[tasks]]\ndomain = "examples"\n[tasks.options]\nexact_stack = true\n'
            f'file = "{name}-train.json"\ntest_file = "{name}-test.json"\n')
    path = os.path.join(cases, name + ".toml")
    with open(path, "w") as f:
        f.write(text)
    out = os.path.join(cases, "run")
    t0, cut = time.time(), False
    try:
        subprocess.run([a.oops, "run", path, "-q", "--out", out], capture_output=True,
                       timeout=a.seconds)
    except subprocess.TimeoutExpired:
        cut = True
    wall = time.time() - t0
    try:
        task = json.load(open(os.path.join(out, "summary.json")))["tasks"][0]
    except (OSError, ValueError, IndexError):
        task = None
    return name, seed, task, wall, cut


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--oops", default=os.path.join(HERE, "..", "..", "build", "oops"))
    p.add_argument("--seeds", type=int, default=1, help="runs a problem, seeds 1..N")
    p.add_argument("--max-phase", type=int, default=32)
    p.add_argument("--seconds", type=float, default=60)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--problems", default=",".join(PROBLEMS))
    p.add_argument("--keep", help="keep the cases and run directories here")
    a = p.parse_args()
    work = a.keep or tempfile.mkdtemp(prefix="oops-psb1-")
    os.makedirs(work, exist_ok=True)
    runs = [(n, s) for n in a.problems.split(",") for s in range(1, a.seeds + 1)]
    print(f"{len(LANGUAGE)} tokens, max_phase {a.max_phase}, {a.seconds:g} s limit, "
          f"{a.jobs} at once, seeds 1..{a.seeds}")
    print(f"{'problem':20} {'seed':>4} {'solved':>6} {'test':>12} {'T':>6} {'wall s':>7}  program")
    general = {}
    with ThreadPoolExecutor(a.jobs) as pool:
        for name, seed, t, wall, cut in pool.map(lambda r: one(a, work, *r), runs):
            solved = bool(t and t["solved"])
            h = (t or {}).get("held_out") if solved else None
            test = f"{h['passed']}/{h['total']}" if h else "-"
            ok = bool(h and h["passed"] == h["total"])
            general[name] = general.get(name, 0) + ok
            T = f"2^{t['T'].bit_length() - 1}" if t else "-"
            print(f"{name:20} {seed:4} {('yes' if solved else 'no'):>6} {test:>12} {T:>6} "
                  f"{wall:7.1f}  {t['program'] if solved else ('(cut)' if cut else '')}")
    print(f"general on every test case: {sum(general.values())} of {len(runs)} runs; by problem "
          + ", ".join(f"{n} {general[n]}/{a.seeds}" for n in a.problems.split(",")))
    if not a.keep:
        subprocess.run(["rm", "-rf", work])


if __name__ == "__main__":
    sys.exit(main())
