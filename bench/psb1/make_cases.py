#!/usr/bin/env python3
"""Train/test case maker for 13 integer problems of PSB1 (Helmuth & Spector, GECCO 2015).

Data: data/NAME-edge.json (every problem) and data/NAME-random.json.gz (4 problems),
unchanged from thelmuth/program-synthesis-benchmark-datasets at commit 58817a4 (MIT).

    python3 make_cases.py NAME --seed S --out DIR [--train N] [--test M]
    python3 make_cases.py all  --seed S --out DIR
    python3 make_cases.py --check
    python3 make_cases.py --list

Writes DIR/NAME-train.json (every edge case, then random cases up to N in all) and
DIR/NAME-test.json (M random cases), one JSON object per line in the suite's own format.
Standard library only; the output depends only on NAME, S, N, M (random.Random(S)).
See README.md for the protocol and for the input distributions of the generated problems.
"""

import argparse
import gzip
import hashlib
import json
import os
import random
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "data")

# How many times to redraw a generated case whose inputs equal an edge case's inputs or an
# earlier generated case's inputs before accepting the duplicate (only reached when a
# requested size exceeds what a small sub-domain can give).
MAX_REDRAWS = 200

# --------------------------------------------------------------------------------------
# Reference implementations, written from the problem descriptions.  Each takes the list
# of inputs [input1, input2, ...] and returns output1.
# --------------------------------------------------------------------------------------


def ref_collatz_numbers(ins):
    # number of terms in the Collatz sequence starting at n and ending at 1 (both counted)
    n = ins[0]
    if n < 1:
        raise ValueError("collatz-numbers needs n >= 1")
    count = 1
    while n != 1:
        n = n // 2 if n % 2 == 0 else 3 * n + 1
        count += 1
    return count


def ref_sum_of_squares(ins):
    n = ins[0]
    return sum(i * i for i in range(1, n + 1))


def ref_smallest(ins):
    return min(ins)


def ref_small_or_large(ins):
    n = ins[0]
    if n < 1000:
        return "small"
    if n >= 2000:
        return "large"
    return ""


def ref_grade(ins):
    a, b, c, d, score = ins
    if score >= a:
        letter = "A"
    elif score >= b:
        letter = "B"
    elif score >= c:
        letter = "C"
    elif score >= d:
        letter = "D"
    else:
        letter = "F"
    return "Student has a %s grade." % letter


def ref_count_odds(ins):
    return sum(1 for x in ins[0] if x % 2 != 0)


def ref_last_index_of_zero(ins):
    v = ins[0]
    return len(v) - 1 - v[::-1].index(0)


def ref_negative_to_zero(ins):
    return [0 if x < 0 else x for x in ins[0]]


def ref_vectors_summed(ins):
    a, b = ins
    if len(a) != len(b):
        raise ValueError("vectors-summed needs equal lengths")
    return [x + y for x, y in zip(a, b)]


def ref_mirror_image(ins):
    a, b = ins
    return a == b[::-1]


def ref_even_squares(ins):
    # the positive even squares strictly less than n, one per line
    n = ins[0]
    out = []
    i = 2
    while i * i < n:
        out.append(str(i * i))
        i += 2
    return "\n".join(out)


def ref_for_loop_index(ins):
    start, finish, step = ins
    return "\n".join(str(i) for i in range(start, finish, step))


def ref_digits(ins):
    # digits from least to most significant, one per line; a minus sign goes on the
    # most significant (last printed) digit
    n = ins[0]
    ds = list(str(abs(n)))[::-1]
    if n < 0:
        ds[-1] = "-" + ds[-1]
    return "\n".join(ds)


# --------------------------------------------------------------------------------------
# Input generators for the 9 problems whose random files are not shipped here.  Each
# problem's random cases are a mixture of sub-domains, given as [(weight, generator), ...];
# a generator takes a random.Random and returns the list of inputs.  Proportions: each
# problem's README.md; ranges: the problem descriptions (see README.md here).
# --------------------------------------------------------------------------------------


def uniform(rng, lo, hi):
    """Uniform integer in [lo, hi]."""
    return lo + rng.randrange(hi - lo + 1)


def pick(rng, weighted):
    """Pick one of [(weight, value), ...] with probability proportional to weight."""
    total = sum(w for w, _ in weighted)
    r = rng.random() * total
    for w, v in weighted:
        r -= w
        if r < 0:
            return v
    return weighted[-1][1]


# smallest: four integers
def smallest_three_same(rng):
    a, b = uniform(rng, -100, 100), uniform(rng, -100, 100)
    v = [a, a, a, b]
    rng.shuffle(v)
    return v


def smallest_all_same(rng):
    return [uniform(rng, -100, 100)] * 4


def smallest_0_100(rng):
    return [uniform(rng, 0, 100) for _ in range(4)]


def smallest_any(rng):
    return [uniform(rng, -100, 100) for _ in range(4)]


# grade: four distinct thresholds in descending order, then the score
def grade_random(rng):
    while True:
        t = sorted((uniform(rng, 0, 100) for _ in range(4)), reverse=True)
        if len(set(t)) == 4:
            return t + [uniform(rng, 0, 100)]


# count-odds: length 1..50; each element odd with probability p
def count_odds_vector(rng, p):
    v = []
    for _ in range(uniform(rng, 1, 50)):
        if rng.random() < p:
            v.append(2 * uniform(rng, -500, 499) + 1)   # odd in [-999, 999]
        else:
            v.append(2 * uniform(rng, -500, 500))       # even in [-1000, 1000]
    return [v]


def count_odds_all_odd(rng):
    return count_odds_vector(rng, 1.0)


def count_odds_all_even(rng):
    return count_odds_vector(rng, 0.0)


def count_odds_mixed(rng):
    return count_odds_vector(rng, rng.random())


# last-index-of-zero: one zero, 0..5 more zeros and 0..44 values in [-50, 50], shuffled
def last_index_of_zero_random(rng):
    v = [0] * (1 + uniform(rng, 0, 5))
    v += [uniform(rng, -50, 50) for _ in range(uniform(rng, 0, 44))]
    rng.shuffle(v)
    return [v]


# negative-to-zero: length 1..50; each element negative with probability p
def negative_to_zero_vector(rng, p):
    v = []
    for _ in range(uniform(rng, 1, 50)):
        if rng.random() < p:
            v.append(uniform(rng, -1000, -1))
        else:
            v.append(uniform(rng, 0, 1000))
    return [v]


def negative_to_zero_all_negative(rng):
    return negative_to_zero_vector(rng, 1.0)


def negative_to_zero_all_positive(rng):
    return negative_to_zero_vector(rng, 0.0)


def negative_to_zero_mixed(rng):
    return negative_to_zero_vector(rng, rng.random())


# vectors-summed: two vectors of the same length, elements in [-1000, 1000]
def vectors_summed_pair(rng, n):
    return [[uniform(rng, -1000, 1000) for _ in range(n)],
            [uniform(rng, -1000, 1000) for _ in range(n)]]


def vectors_summed_length_50(rng):
    return vectors_summed_pair(rng, 50)


def vectors_summed_random_length(rng):
    return vectors_summed_pair(rng, uniform(rng, 1, 50))


# mirror-image: a of length 1..50 with elements in [-1000, 1000], and b of the same length
def mirror_image_a(rng):
    return [uniform(rng, -1000, 1000) for _ in range(uniform(rng, 1, 50))]


def mirror_image_true(rng):
    a = mirror_image_a(rng)
    return [a, a[::-1]]


def mirror_image_equal(rng):
    a = mirror_image_a(rng)
    return [a, list(a)]


def mirror_image_close_call(rng):
    # the mirror image with 1..5 random positions set to random values
    a = mirror_image_a(rng)
    b = a[::-1]
    for _ in range(uniform(rng, 1, 5)):
        b[rng.randrange(len(b))] = uniform(rng, -1000, 1000)
    return [a, b]


def mirror_image_random(rng):
    a = mirror_image_a(rng)
    return [a, [uniform(rng, -1000, 1000) for _ in a]]


# for-loop-index: step 1..10, start in [-500, 499], start < finish <= start + 20*step
def for_loop_index_random(rng):
    step = uniform(rng, 1, 10)
    start = uniform(rng, -500, 499)
    finish = start + 1 + rng.randrange(20 * step)
    return [start, finish, step]


# digits: number of digits 1..10 uniformly, then uniform among those numbers, sign +/- 50:50
def digits_random(rng):
    ndig = uniform(rng, 1, 10)
    x = uniform(rng, 10 ** (ndig - 1), 10 ** ndig - 1)
    return [-x if rng.random() < 0.5 else x]


GENERATORS = {
    "smallest": [(1, smallest_three_same), (1, smallest_all_same),
                 (2, smallest_0_100), (6, smallest_any)],
    "grade": [(1, grade_random)],
    "count-odds": [(1, count_odds_all_odd), (1, count_odds_all_even), (8, count_odds_mixed)],
    "last-index-of-zero": [(1, last_index_of_zero_random)],
    "negative-to-zero": [(15, negative_to_zero_all_negative),
                         (15, negative_to_zero_all_positive), (70, negative_to_zero_mixed)],
    "vectors-summed": [(1, vectors_summed_length_50), (9, vectors_summed_random_length)],
    "mirror-image": [(5, mirror_image_true), (1, mirror_image_equal),
                     (2, mirror_image_close_call), (2, mirror_image_random)],
    "for-loop-index": [(1, for_loop_index_random)],
    "digits": [(1, digits_random)],
}


# --------------------------------------------------------------------------------------
# Problem table: (n inputs, reference, generated?, default train total, test size).
# generated: True = random cases made by GENERATORS, False = sampled from the random file.
# --------------------------------------------------------------------------------------

PROBLEMS = {
    "collatz-numbers":    (1, ref_collatz_numbers,    False,  200, 2000),
    "sum-of-squares":     (1, ref_sum_of_squares,     False,   50,  100),
    "smallest":           (4, ref_smallest,           True,   100, 1000),
    "small-or-large":     (1, ref_small_or_large,     False,  100, 1000),
    "grade":              (5, ref_grade,              True,   200, 2000),
    "count-odds":         (1, ref_count_odds,         True,   200, 2000),
    "last-index-of-zero": (1, ref_last_index_of_zero, True,   150, 1000),
    "negative-to-zero":   (1, ref_negative_to_zero,   True,   200, 2000),
    "vectors-summed":     (2, ref_vectors_summed,     True,   150, 1500),
    "mirror-image":       (2, ref_mirror_image,       True,   100, 1000),
    "even-squares":       (1, ref_even_squares,       False,  100, 1000),
    "for-loop-index":     (3, ref_for_loop_index,     True,   100, 1000),
    "digits":             (1, ref_digits,             True,   100, 1000),
}

# The stated input domain of each generated problem, checked on generated inputs by --check.
def _ints(v, lo, hi):
    return all(type(x) is int and lo <= x <= hi for x in v)


VALID = {
    "smallest": lambda i: _ints(i, -100, 100),
    "grade": lambda i: _ints(i, 0, 100) and i[0] > i[1] > i[2] > i[3],
    "count-odds": lambda i: 1 <= len(i[0]) <= 50 and _ints(i[0], -1000, 1000),
    "last-index-of-zero": lambda i: 1 <= len(i[0]) <= 50 and 0 in i[0] and _ints(i[0], -50, 50),
    "negative-to-zero": lambda i: 1 <= len(i[0]) <= 50 and _ints(i[0], -1000, 1000),
    "vectors-summed": lambda i: 1 <= len(i[0]) == len(i[1]) <= 50
    and _ints(i[0] + i[1], -1000, 1000),
    "mirror-image": lambda i: 1 <= len(i[0]) == len(i[1]) <= 50
    and _ints(i[0] + i[1], -1000, 1000),
    "for-loop-index": lambda i: _ints(i, -500, 10 ** 4) and 1 <= i[2] <= 10
    and -500 <= i[0] <= 499 and i[0] < i[1] <= i[0] + 20 * i[2],
    "digits": lambda i: type(i[0]) is int and 0 < abs(i[0]) < 10 ** 10,
}

# SHA-256 of the data files as taken from the dataset repository (commit 58817a4): the
# edge files gunzipped, the random files as the original .json.gz.
SHA256 = {
    "collatz-numbers-edge.json": "a90fa9edc7167bdaa2129a283d468cc095201c6600f13e263a072cdbb4987caa",
    "count-odds-edge.json": "0b39a8f2d61cffccf9b0c5bc01b6eb50ab662c0689b525598d62b27d35173638",
    "digits-edge.json": "6fb7424d27ad1e0712331a45efe909c33870906dca00852ef55620952cdf21b9",
    "even-squares-edge.json": "154a9e518cb9928f034729f75a0a903c98ca9ecde5463e94dfee2e2f578655ea",
    "for-loop-index-edge.json": "d1d94d034f26dc0a0bb12e65bfc7f2d8ee84726b574fef49d6f25e0bfce1d7b8",
    "grade-edge.json": "ae03b4d283d21e13a484dca4d9a41d93453e305c2e96bc2f1d7b06782a9e9740",
    "last-index-of-zero-edge.json": "e4bd5834d84d59abbc2477651b675acdae30b22a2c1f79174d854fb19e56f33a",
    "mirror-image-edge.json": "42771b9ab48afb8754fde2d6ee39918b115060329468b943da6e732cc6797617",
    "negative-to-zero-edge.json": "a1c817d65eea65bca4fa2326fb61a3c51f616fa3c4f8bf48a801eaf3ede55d4d",
    "small-or-large-edge.json": "9c02a8cad78b5b36eaa822db6502809c848f8ac1212982d305f0ed82ba10dcf7",
    "smallest-edge.json": "dcbeabdba31ff663529cb7cc4b5dd8b51ba5fc794a78ef89a010cf4012aa2367",
    "sum-of-squares-edge.json": "d1488700bb0f1707852ed75047c8681fc92e150534dfc70fb9d5c83b5d5e8a66",
    "vectors-summed-edge.json": "0180f5032652bdb38312d37c279f99a3952420feaefe87be15dab001d8c7459c",
    "collatz-numbers-random.json.gz": "0e89d5b5d6aac5ac27da3087ce5291bea77ec57d862e5aabc4849ac72903d9df",
    "even-squares-random.json.gz": "7708e466aed607640652c8e9bdc2926edbe7782fa02bad1831bd897390494a36",
    "small-or-large-random.json.gz": "bba834d09ba16f2c5f252b3a46920c264d1a1c6cb6205fb4bcb8fd3fa30b7ef3",
    "sum-of-squares-random.json.gz": "35f189abc5bfec691c7c83f411d370104e2d668ea6333617a8db35fff4d253fd",
}

# --------------------------------------------------------------------------------------
# Reading and writing cases
# --------------------------------------------------------------------------------------


def dumps(obj):
    return json.dumps(obj, separators=(",", ":"))


def warn(msg):
    print("make_cases.py: " + msg, file=sys.stderr)


def edge_path(name):
    return os.path.join(DATA, name + "-edge.json")


def random_path(name):
    return os.path.join(DATA, name + "-random.json.gz")


def read_lines(path):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt", encoding="utf-8", newline="") as f:
        lines = f.read().split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return lines


def parse_case(line, n_in, where):
    """Parse one JSON line into (inputs, output), checking the key layout."""
    obj = json.loads(line)
    keys = ["input%d" % (i + 1) for i in range(n_in)] + ["output1"]
    if list(obj.keys()) != keys:
        raise ValueError("%s: keys %s, expected %s" % (where, list(obj.keys()), keys))
    return [obj[k] for k in keys[:-1]], obj["output1"]


def read_cases(path, n_in):
    cases = []
    for i, line in enumerate(read_lines(path)):
        cases.append(parse_case(line, n_in, "%s:%d" % (os.path.basename(path), i + 1)))
    return cases


def case_line(ins, out):
    obj = {}
    for i, x in enumerate(ins):
        obj["input%d" % (i + 1)] = x
    obj["output1"] = out
    return dumps(obj)


def inputs_key(ins):
    return dumps(ins)


def write_cases(path, cases):
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        for ins, out in cases:
            f.write(case_line(ins, out) + "\n")


# --------------------------------------------------------------------------------------
# Making cases
# --------------------------------------------------------------------------------------


def make_cases(name, seed, n_train=None, n_test=None):
    """Return (train, test), each a list of (inputs, output)."""
    n_in, ref, generated, d_train, d_test = PROBLEMS[name]
    n_train = d_train if n_train is None else n_train
    n_test = d_test if n_test is None else n_test
    edges = read_cases(edge_path(name), n_in)
    if n_train < len(edges):
        raise SystemExit("make_cases.py: %s has %d edge cases; --train must be at least that"
                         % (name, len(edges)))
    if n_test < 0:
        raise SystemExit("make_cases.py: --test must be >= 0")
    n_train_random = n_train - len(edges)
    edge_keys = {inputs_key(ins) for ins, _ in edges}
    rng = random.Random(seed)

    if not generated:
        # Sample without replacement from the shipped random file.  Rows whose inputs equal
        # an edge case's inputs are left out of the pool (small-or-large's file holds 20).
        rows = read_cases(random_path(name), n_in)
        pool = [c for c in rows if inputs_key(c[0]) not in edge_keys]
        if len(pool) < len(rows):
            warn("%s: %d of the %d random-file cases repeat an edge case's input; "
                 "they are left out of the pool (%d left)"
                 % (name, len(rows) - len(pool), len(rows), len(pool)))
        if n_train_random > len(pool):
            warn("%s: wanted %d random training cases, the random file has only %d; using all"
                 % (name, n_train_random, len(pool)))
            n_train_random = len(pool)
        order = rng.sample(range(len(pool)), len(pool))
        train_random = [pool[i] for i in order[:n_train_random]]
        rest = order[n_train_random:]
        if n_test > len(rest):
            warn("%s: wanted %d test cases, only %d random cases are left after the %d "
                 "random training cases; the test set has %d"
                 % (name, n_test, len(rest), n_train_random, len(rest)))
            n_test = len(rest)
        test = [pool[i] for i in rest[:n_test]]
    else:
        # Generate: pick a sub-domain by its weight, then draw from it; a draw whose inputs
        # equal an edge case's or an earlier generated case's inputs is redrawn from the
        # same sub-domain (so the proportions hold), up to MAX_REDRAWS times.  Train and
        # test are thus disjoint.
        mixture = GENERATORS[name]
        seen = set(edge_keys)
        dup_accepted = [0]

        def draw():
            sub = pick(rng, mixture)
            for _ in range(MAX_REDRAWS):
                ins = sub(rng)
                k = inputs_key(ins)
                if k not in seen:
                    break
            else:
                dup_accepted[0] += 1
            seen.add(k)
            return (ins, ref(ins))

        train_random = [draw() for _ in range(n_train_random)]
        test = [draw() for _ in range(n_test)]
        if dup_accepted[0]:
            warn("%s: %d generated cases repeat an earlier input (sub-domain exhausted)"
                 % (name, dup_accepted[0]))
    return edges + train_random, test


def write_problem(name, seed, out_dir, n_train=None, n_test=None):
    train, test = make_cases(name, seed, n_train, n_test)
    os.makedirs(out_dir, exist_ok=True)
    p_train = os.path.join(out_dir, name + "-train.json")
    p_test = os.path.join(out_dir, name + "-test.json")
    write_cases(p_train, train)
    write_cases(p_test, test)
    n_edge = len(read_lines(edge_path(name)))
    src = "generated" if PROBLEMS[name][2] else "random file"
    warn("%s: %s (%d = %d edge + %d random, %s), %s (%d)"
         % (name, p_train, len(train), n_edge, len(train) - n_edge, src, p_test, len(test)))


# --------------------------------------------------------------------------------------
# Check mode
# --------------------------------------------------------------------------------------


def sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def check_file(name, path):
    """Every line: layout, exact compact re-serialisation, and reference output.
    Returns (n_lines, n_good_lines, list of failure strings)."""
    n_in, ref = PROBLEMS[name][0], PROBLEMS[name][1]
    fails = []
    bad = set()
    lines = read_lines(path)
    for i, line in enumerate(lines):
        n_before = len(fails)
        where = "%s:%d" % (os.path.basename(path), i + 1)
        try:
            ins, out = parse_case(line, n_in, where)
            if case_line(ins, out) != line:
                fails.append(where + ": line differs from its compact re-serialisation")
            got = ref(ins)
            if dumps(got) != dumps(out):   # type-strict (true != 1)
                fails.append("%s: reference gives %s, file says %s" % (where, dumps(got), dumps(out)))
        except Exception as e:   # noqa: BLE001
            fails.append("%s: %s" % (where, e))
        if len(fails) > n_before:
            bad.add(i)
    return len(lines), len(lines) - len(bad), fails


def check_generated(name, n=20000):
    """Generated inputs: same JSON shape as the edge cases' inputs, inside the stated
    domain (VALID); and the determinism of make_cases."""
    n_in, ref = PROBLEMS[name][:2]
    fails = []
    edge_ins = read_cases(edge_path(name), n_in)[0][0]
    rng = random.Random(12345)
    for _ in range(n):
        ins = pick(rng, GENERATORS[name])(rng)
        if len(ins) != n_in or [type(x) for x in ins] != [type(x) for x in edge_ins]:
            fails.append("generated input of the wrong shape: %s" % dumps(ins))
            break
        if not VALID[name](ins):
            fails.append("generated input outside the stated domain: %s" % dumps(ins))
            break
        ref(ins)
    a = make_cases(name, 7)
    b = make_cases(name, 7)
    if a != b:
        fails.append("make_cases is not deterministic")
    return fails


def run_check():
    ok = True
    for fname, want in sorted(SHA256.items()):
        got = sha256_file(os.path.join(DATA, fname))
        if got != want:
            print("FAIL data/%s: sha256 %s, expected %s" % (fname, got, want))
            ok = False
    for name in PROBLEMS:
        parts, fails = [], []
        n, good, f = check_file(name, edge_path(name))
        parts.append("edge %d/%d lines match" % (good, n))
        fails += f
        if not PROBLEMS[name][2]:
            n, good, f = check_file(name, random_path(name))
            parts.append("random %d/%d lines match" % (good, n))
            fails += f
        else:
            f = check_generated(name)
            parts.append("generator %s" % ("ok" if not f else "FAIL"))
            fails += f
        status = "ok  " if not fails else "FAIL"
        ok = ok and not fails
        print("%s %-19s %s" % (status, name, ", ".join(parts)))
        for x in fails[:10]:
            print("     " + x)
    print("all checks passed" if ok else "SOME CHECKS FAILED")
    return 0 if ok else 1


# --------------------------------------------------------------------------------------


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("name", nargs="?", help="problem name, or 'all'")
    ap.add_argument("--seed", type=int, help="random seed (integer >= 0)")
    ap.add_argument("--out", help="output directory")
    ap.add_argument("--train", type=int, help="training set size in all (edge + random)")
    ap.add_argument("--test", type=int, help="test set size")
    ap.add_argument("--check", action="store_true",
                    help="check the reference implementations against every shipped case")
    ap.add_argument("--list", action="store_true", help="list the problems and default sizes")
    a = ap.parse_args(argv)
    if a.check:
        return run_check()
    if a.list:
        for name, (n_in, _, generated, tr, te) in PROBLEMS.items():
            print("%-19s inputs %d  train %4d  test %4d  random cases: %s"
                  % (name, n_in, tr, te, "generated" if generated else "random file"))
        return 0
    if a.name is None or a.seed is None or a.out is None:
        ap.error("need NAME, --seed and --out (or --check / --list)")
    if a.seed < 0:
        ap.error("--seed must be >= 0 (random.Random(-S) is random.Random(S))")
    names = list(PROBLEMS) if a.name == "all" else [a.name]
    for name in names:
        if name not in PROBLEMS:
            ap.error("unknown problem %r; one of: %s" % (name, ", ".join(PROBLEMS)))
    if a.name == "all" and (a.train is not None or a.test is not None):
        ap.error("--train/--test go with a single problem")
    for name in names:
        write_problem(name, a.seed, a.out, a.train, a.test)
    return 0


if __name__ == "__main__":
    sys.exit(main())
