#!/usr/bin/env python3
"""Prepare an offline LODA_HOME for mining the sample300 targets with loda-cpp.

Usage: python3 prepare.py PROGRAMS_GIT SAMPLE_DIR WORK_DIR

PROGRAMS_GIT: (bare) git directory of loda-lang/loda-programs (HEAD is used; the sample was
drawn at 8869aa54ee614fbd42adaa0419521c24eccc0290).
SAMPLE_DIR: bench/oeis/sample300 (stripped, names, classes.tsv).
WORK_DIR: created; receives
  programs/   checkout of loda-programs HEAD with the programs of ALL 300 sample
              sequences deleted (oeis/NNN/ANNNNNN.asm), so the miner cannot look them up
              nor mutate/call them;
  seqs/oeis/  stripped, names, offsets: every other sequence that has a program (terms,
              name and #offset from its program header; the miner needs these so its
              statistics and mutation generators see the other ~155k programs), plus the
              300 targets with exactly the sample's 30 terms and classes.tsv offsets;
              b/NNN/bNNNNNN.txt for the 300 targets (the same 30 terms), so that LODA's
              validation (which loads b-files) never tries the network.
  targets.txt the 300 target A-numbers.
Python 3 standard library and git only; no network.
"""
import os
import re
import shutil
import subprocess
import sys

NAME_RE = re.compile(r"^; (A\d{6}): (.*)$")
TERMS_RE = re.compile(r"^;\s*(-?\d+(?:\s*,\s*-?\d+)*)\s*$")
PATH_RE = re.compile(r"^A\d{6}\.asm$")


def main():
    git_dir, sample, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    progs = os.path.join(work, "programs")
    if os.path.exists(progs):
        shutil.rmtree(progs)
    os.makedirs(progs)
    commit = subprocess.run(["git", "--git-dir=" + git_dir, "rev-parse", "HEAD"],
                            stdout=subprocess.PIPE, check=True).stdout.decode().strip()
    print("loda-programs commit", commit)
    arch = subprocess.Popen(["git", "--git-dir=" + git_dir, "archive", "HEAD"],
                            stdout=subprocess.PIPE)
    subprocess.run(["tar", "-x", "-C", progs], stdin=arch.stdout, check=True)
    arch.wait()

    # targets
    targets = {}
    for line in open(os.path.join(sample, "classes.tsv")):
        if line.startswith("#") or not line.strip():
            continue
        a, length, cls, off = line.rstrip("\n").split("\t")[:4]
        targets[a] = (int(length), cls, int(off))
    terms = {}
    for line in open(os.path.join(sample, "stripped")):
        if line.startswith("#") or not line.strip():
            continue
        a, rest = line.split(" ", 1)
        terms[a] = [t for t in rest.strip().strip(",").split(",")]
    names = {}
    for line in open(os.path.join(sample, "names")):
        if line.startswith("#") or not line.strip():
            continue
        a, rest = line.rstrip("\n").split(" ", 1)
        names[a] = rest
    assert len(targets) == 300 and set(terms) == set(targets) == set(names)

    # delete the targets' programs
    removed = 0
    for a in targets:
        p = os.path.join(progs, "oeis", a[1:4], a + ".asm")
        if os.path.exists(p):
            os.remove(p)
            removed += 1
    print("removed", removed, "target programs")

    # sequence data from the remaining program headers
    rows = {}  # anumber -> (name, terms list of str, offset)
    oeis = os.path.join(progs, "oeis")
    for d in sorted(os.listdir(oeis)):
        dp = os.path.join(oeis, d)
        if not os.path.isdir(dp):
            continue
        for f in sorted(os.listdir(dp)):
            if not PATH_RE.match(f):
                continue
            a = f[:-4]
            with open(os.path.join(dp, f), encoding="utf-8", errors="replace") as fh:
                lines = fh.read().split("\n")
            m = NAME_RE.match(lines[0].rstrip("\r"))
            if not m or m.group(1) != a:
                continue
            t = None
            off = 0
            for line in lines[1:]:
                line = line.rstrip("\r")
                if t is None and TERMS_RE.match(line):
                    t = [x.strip() for x in TERMS_RE.match(line).group(1).split(",")]
                    continue
                code = line.split(";", 1)[0].strip()
                if code.startswith("#offset"):
                    off = int(code.split()[1])
            if t is None or len(t) < 10:
                continue
            rows[a] = (m.group(2).strip(), t, off)
    for a, (length, cls, off) in targets.items():
        assert a not in rows
        rows[a] = (names[a], terms[a], off)
    seqs = os.path.join(work, "seqs", "oeis")
    if os.path.exists(seqs):
        shutil.rmtree(seqs)
    os.makedirs(seqs)
    keys = sorted(rows)
    with open(os.path.join(seqs, "stripped"), "w") as fs, \
            open(os.path.join(seqs, "names"), "w") as fn, \
            open(os.path.join(seqs, "offsets"), "w") as fo:
        for a in keys:
            name, t, off = rows[a]
            fs.write("%s ,%s,\n" % (a, ",".join(t)))
            fn.write("%s %s\n" % (a, name))
            fo.write("%s: %d\n" % (a, off))
    for a, (length, cls, off) in targets.items():
        bp = os.path.join(seqs, "b", a[1:4], "b" + a[1:] + ".txt")
        os.makedirs(os.path.dirname(bp), exist_ok=True)
        with open(bp, "w") as fb:
            for i, v in enumerate(terms[a]):
                fb.write("%d %s\n" % (off + i, v))
    with open(os.path.join(work, "targets.txt"), "w") as ft:
        for a in sorted(targets):
            ft.write(a + "\n")
    print("sequences written:", len(keys), "(targets: %d)" % len(targets))


if __name__ == "__main__":
    main()
