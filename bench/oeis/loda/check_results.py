#!/usr/bin/env python3
"""Check the programs found by the miner and write results.tsv and the table by class.

Usage: python3 check_results.py LODA_BIN LODA_HOME SAMPLE_DIR OUT_DIR

OUT_DIR is WORK_DIR/out of run_loda.sh: selection.tsv, logs/ANUMBER.done (one line from
mine_one.py) and logs/ANUMBER.asm (the found program). Each found program is evaluated with
`loda eval PROGRAM -t 30` (LODA_HOME is needed for programs that call other sequences) and
counts as found only if the output equals the sample's 30 terms. Sequences not mined yet
(no .done file) are left out. Writes OUT_DIR/results.tsv and prints a table by class.
"""
import os
import subprocess
import sys

CLASSES = ["1-2", "3-4", "5-6", "7-9", "10-14"]


def main():
    loda, home, sample, out = sys.argv[1:5]
    terms = {}
    for line in open(os.path.join(sample, "stripped")):
        if not line.startswith("#") and line.strip():
            a, rest = line.split(" ", 1)
            terms[a] = rest.strip().strip(",")
    rows = ["anumber\tclass\tloda_length\tfound\tseconds\tprogram_length\tprogram"]
    table = {c: [0, 0] for c in CLASSES}
    for line in open(os.path.join(out, "selection.tsv")):
        a, cls, length, off = line.rstrip("\n").split("\t")
        done = os.path.join(out, "logs", a + ".done")
        if not os.path.exists(done):
            continue
        r = open(done).read().split("\t")
        found, secs = int(r[1]), float(r[2])
        prog = os.path.join(out, "logs", a + ".asm")
        plen, ptxt, ok = "", "", 0
        if found and os.path.exists(prog):
            code = [l.split(";", 1)[0].strip() for l in open(prog)]
            code = [c for c in code if c]
            instr = [c for c in code if not c.startswith("#")]
            plen, ptxt = str(len(instr)), " | ".join(code)
            res = subprocess.run([loda, "eval", prog, "-t", "30"],
                                 env=dict(os.environ, LODA_HOME=home), stdout=subprocess.PIPE,
                                 stderr=subprocess.DEVNULL, text=True)
            lines = res.stdout.strip().splitlines()
            got = lines[-1] if lines else ""
            ok = int(got == terms[a])
            if not ok:
                print("CHECK FAILED", a, got, "expected", terms[a], file=sys.stderr)
        table[cls][0] += 1
        table[cls][1] += ok
        rows.append("\t".join([a, cls, length, str(ok), "%.1f" % secs, plen, ptxt]))
    with open(os.path.join(out, "results.tsv"), "w") as f:
        f.write("\n".join(rows) + "\n")
    print("class\tmined\tfound")
    tot = [0, 0]
    for c in CLASSES:
        print("%s\t%d\t%d" % (c, table[c][0], table[c][1]))
        tot[0] += table[c][0]
        tot[1] += table[c][1]
    print("all\t%d\t%d" % tuple(tot))


if __name__ == "__main__":
    main()
