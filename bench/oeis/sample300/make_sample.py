#!/usr/bin/env python3
"""Regenerate the sample300 OEIS benchmark sample from a loda-programs git directory.

Usage: python3 make_sample.py GIT_DIR [OUT_DIR]

GIT_DIR is a (bare or normal) git directory of https://github.com/loda-lang/loda-programs;
the sample is drawn from its HEAD commit. OUT_DIR defaults to this script's folder.
Writes stripped, names and classes.tsv. Python 3 standard library and the git client only;
deterministic; no network.
"""
import os
import random
import re
import subprocess
import sys

SEED = 2026
PER_CLASS = 60
NTERMS = 30
CLASSES = [("1-2", 1, 2), ("3-4", 3, 4), ("5-6", 5, 6), ("7-9", 7, 9), ("10-14", 10, 14)]
INT64_MIN, INT64_MAX = -(2 ** 63), 2 ** 63 - 1
PATH_RE = re.compile(r"^oeis/\d{3}/(A\d{6})\.asm$")
NAME_RE = re.compile(r"^; (A\d{6}): (.*)$")
TERMS_RE = re.compile(r"^;\s*(-?\d+(?:\s*,\s*-?\d+)*)\s*$")


def git(gitdir, *args, data=None):
    return subprocess.run(["git", "--git-dir=" + gitdir] + list(args), input=data,
                          stdout=subprocess.PIPE, check=True).stdout


def read_programs(gitdir, commit):
    """Yield (anumber, text) for every oeis/NNN/ANNNNNN.asm at commit."""
    entries = []
    for line in git(gitdir, "ls-tree", "-r", commit, "oeis/").decode().splitlines():
        meta, path = line.split("\t", 1)
        m = PATH_RE.match(path)
        if m and meta.split()[1] == "blob":
            entries.append((m.group(1), meta.split()[2]))
    out = git(gitdir, "cat-file", "--batch",
              data="".join(sha + "\n" for _, sha in entries).encode())
    pos = 0
    for anum, sha in entries:
        nl = out.index(b"\n", pos)
        head = out[pos:nl].split()
        assert head[0].decode() == sha and head[1] == b"blob", head
        size = int(head[2])
        yield anum, out[nl + 1:nl + 1 + size].decode("utf-8")
        pos = nl + 1 + size + 1


def parse(anum, text):
    """Return a dict describing the program, or None if its header is unusable."""
    lines = text.split("\n")
    m = NAME_RE.match(lines[0].rstrip("\r"))
    if not m or m.group(1) != anum:
        return None
    name = m.group(2).strip()
    terms = None
    offset = 0
    length = 0
    has_loop = calls_seq = False
    for line in lines[1:]:
        line = line.rstrip("\r")
        if terms is None and TERMS_RE.match(line):
            terms = [int(t) for t in TERMS_RE.match(line).group(1).split(",")]
            continue
        code = line.split(";", 1)[0].strip()
        if not code:
            continue                      # blank or comment
        if code.startswith("#"):          # directive such as "#offset 1"
            parts = code.split()
            if parts[0] == "#offset":
                offset = int(parts[1])
            continue
        length += 1                       # an instruction (lpb and lpe count too)
        op = code.split()[0]
        has_loop |= op == "lpb"
        calls_seq |= op == "seq"
    if terms is None:
        return None
    return dict(anum=anum, name=name, terms=terms, offset=offset, length=length,
                has_loop=int(has_loop), calls_seq=int(calls_seq))


def length_class(n):
    for label, lo, hi in CLASSES:
        if lo <= n <= hi:
            return label
    return None


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    gitdir = sys.argv[1]
    outdir = sys.argv[2] if len(sys.argv) == 3 else os.path.dirname(os.path.abspath(__file__))
    commit = git(gitdir, "rev-parse", "HEAD").decode().strip()

    candidates = {label: [] for label, _, _ in CLASSES}
    info = {}
    for anum, text in read_programs(gitdir, commit):
        p = parse(anum, text)
        if p is None or len(p["terms"]) < NTERMS:
            continue
        if not all(INT64_MIN <= t <= INT64_MAX for t in p["terms"]):
            continue                      # every header term must fit in int64
        label = length_class(p["length"])
        if label is None:
            continue
        p["class"] = label
        info[anum] = p
        candidates[label].append(anum)

    rng = random.Random(SEED)
    chosen = []
    for label, _, _ in CLASSES:
        cands = sorted(candidates[label])
        print("class %-5s %6d candidates" % (label, len(cands)), file=sys.stderr)
        chosen += rng.sample(cands, PER_CLASS)
    chosen.sort()

    rule = [
        "Sampling rule: LODA length = number of instruction lines of the sequence's LODA program",
        "(not comments, blank lines or #offset-style directives; lpb and lpe count). Only sequences",
        "whose program header lists >= %d terms, every one of which fits in a signed 64-bit integer."
        % NTERMS,
        "Length classes 1-2, 3-4, 5-6, 7-9, 10-14; from each, %d A-numbers drawn with Python's"
        % PER_CLASS,
        "random.Random(%d): for each class in that order, rng.sample(sorted(candidates), %d)."
        % (SEED, PER_CLASS),
        "First %d header terms of each. Regenerate: python3 make_sample.py <loda-programs git dir>."
        % NTERMS,
    ]
    attribution = [
        "The On-Line Encyclopedia of Integer Sequences, https://oeis.org, data under CC BY-SA 4.0.",
        "Terms and names as given by the program headers of loda-lang/loda-programs",
        "(https://github.com/loda-lang/loda-programs) at commit %s." % commit,
    ]
    header = "".join("# " + l + "\n" for l in attribution + rule)

    with open(os.path.join(outdir, "stripped"), "w", newline="\n") as f:
        f.write("# OEIS stripped format: A-number, then the first %d terms.\n" % NTERMS + header)
        for a in chosen:
            f.write(a + " ," + ",".join(str(t) for t in info[a]["terms"][:NTERMS]) + ",\n")
    with open(os.path.join(outdir, "names"), "w", newline="\n") as f:
        f.write("# OEIS names format: A-number, then the sequence's name.\n" + header)
        for a in chosen:
            f.write(a + " " + info[a]["name"] + "\n")
    with open(os.path.join(outdir, "classes.tsv"), "w", newline="\n") as f:
        f.write("# LODA program facts, loda-lang/loda-programs commit %s; see README.md.\n"
                % commit)
        f.write("# anumber\tloda_length\tlength_class\toffset\thas_loop\tcalls_seq\n")
        for a in chosen:
            p = info[a]
            f.write("\t".join(str(x) for x in (a, p["length"], p["class"], p["offset"],
                                               p["has_loop"], p["calls_seq"])) + "\n")
    print("commit %s: wrote %d sequences to %s" % (commit, len(chosen), outdir), file=sys.stderr)


if __name__ == "__main__":
    main()
