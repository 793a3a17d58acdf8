#!/usr/bin/env python3
"""Checks that README.md and docs/*.md say nothing that the code or the build contradicts.

    python3 scripts/check-docs.py [--root DIR] [--build DIR] [--sanitize-build DIR]

.ci/run runs it after both builds. Each problem is one line, FILE:LINE: what is wrong, and the
exit status is 1 if there is any (2 if the check itself cannot run). It checks:

* counts the code decides: tests in the suite (`ctest --test-dir BUILD -N`), tests of the
  sanitizer run (the same in build-sanitize/, less scripts/sanitize.sh's slow ones), bench
  workloads and their names (`oops bench`'s list), the random programs of the interpreter
  signature test, the experiments experiments/examples-*.toml; a count is read as a numeral
  (156, 1,009) or a word (one .. twenty); a claim the build at hand cannot check is a problem too;
* links and file names: every relative link, every path under a folder of the repository
  (docs/runs.md, src/search/split.hpp) and every bare NAME.md names a file or folder that exists;
  the same for the comments and text of experiments/, models/, python/, scripts/, bench/,
  examples/ and .ci/;
* the tense: no "today", no issue numbers (dated figures go to docs/measurements.md);
* the layer table of docs/architecture.md: its layers, their folders and what each depends on are
  CMakeLists.txt's oops_layer calls (the one source: the build enforces them);
* the robot's option table of docs/domains.md ("Your own robot"): its options are the ones the
  snake domain declares (`oops options snake --json`).

docs/measurements.md is the one place for dated figures: its counts are those of the date and
commit it names, so only its links and file names are checked. Python 3 standard library only.
"""

import argparse
import glob
import json
import os
import re
import subprocess
import sys

WORDS = {
    "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8,
    "nine": 9, "ten": 10, "eleven": 11, "twelve": 12, "thirteen": 13, "fourteen": 14,
    "fifteen": 15, "sixteen": 16, "seventeen": 17, "eighteen": 18, "nineteen": 19, "twenty": 20,
}
NUMBER = r"(\d{1,3}(?:,\d{3})+|\d+|" + "|".join(WORDS) + r")"
# the folders of the repository whose paths a text may name (build outputs and run directories
# are not checked)
FOLDERS = ("docs", "src", "tests", "scripts", "experiments", "models", "bench", "python", "apps",
           "cmake", "examples", ".ci")
# where a non-doc file may name a doc
OTHER_TEXT = ("experiments", "models", "python", "scripts", "bench", "examples", ".ci", "src", "tests",
              "apps")
MEASUREMENTS = "docs/measurements.md"

problems = []


def problem(path, line, text):
    problems.append(f"{path}:{line}: {text}")


def number(text):
    text = text.lower()
    return WORDS[text] if text in WORDS else int(text.replace(",", ""))


class Truth:
    """What the code and the build say, read once and only when a claim needs it."""

    def __init__(self, root, build, sanitize_build):
        self.root, self.build, self.sanitize_build = root, build, sanitize_build
        self.cache = {}

    def show(self, path):
        """path as a message gives it: relative to the root when inside it."""
        rel = os.path.relpath(path, self.root)
        return path if rel.startswith("..") else rel

    def get(self, key):
        if key not in self.cache:
            self.cache[key] = getattr(self, "_" + key)()
        return self.cache[key]

    def _ctest_count(self, build, exclude=None):
        shown = self.show(build)
        if not os.path.isfile(os.path.join(build, "CTestTestfile.cmake")):
            return None, f"no tests in {shown} (build it first)"
        cmd = ["ctest", "--test-dir", build, "-N"] + (["-E", exclude] if exclude else [])
        try:
            out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
        except (OSError, subprocess.CalledProcessError) as e:
            return None, f"`{' '.join(cmd)}` failed ({e})"
        m = re.search(r"Total Tests: (\d+)", out)
        if not m:
            return None, f"`{' '.join(cmd)}` printed no 'Total Tests'"
        return int(m.group(1)), f"`ctest --test-dir {shown} -N" + (" -E SLOW`" if exclude else "`")

    def _suite_tests(self):
        return self._ctest_count(self.build)

    def _sanitizer_tests(self):
        script = os.path.join(self.root, "scripts", "sanitize.sh")
        m = re.search(r"^SLOW='([^']*)'", read(script), re.M)
        if not m:
            return None, "scripts/sanitize.sh defines no SLOW='...'"
        count, how = self._ctest_count(self.sanitize_build, m.group(1))
        return count, how + (" (SLOW from scripts/sanitize.sh)" if count is not None else "")

    def _workloads(self):
        oops = os.path.join(self.build, "oops")
        cmd = [oops, "bench", "--filter", "/no workload has this name/"]
        try:
            err = subprocess.run(cmd, capture_output=True, text=True, cwd=self.root).stderr
        except OSError as e:
            return None, f"cannot run {self.show(oops)} ({e})"
        m = re.search(r"\(workloads: ([^)]*)\)", err)
        if not m:
            return None, f"`{self.show(oops)} bench --filter NONE` listed no workloads"
        return m.group(1).split(), f"`{self.show(oops)} bench`"

    def _signature_programs(self):
        path = "tests/interpreter_signature_test.cpp"
        calls = re.findall(r'^\s*sign\("\w+", (\d+),', read(os.path.join(self.root, path)), re.M)
        if not calls:
            return None, f"{path} has no sign(...) calls"
        return sum(int(c) for c in calls), path

    def _snake_options(self):
        oops = os.path.join(self.build, "oops")
        try:
            out = subprocess.run([oops, "options", "snake", "--json"], capture_output=True,
                                 text=True, cwd=self.root).stdout
        except OSError as e:
            return None, f"cannot run {self.show(oops)} ({e})"
        names = [json.loads(line)["name"] for line in out.splitlines() if line.strip()]
        if not names:
            return None, f"`{self.show(oops)} options snake --json` listed no options"
        return names, f"`{self.show(oops)} options snake`"

    def _example_experiments(self):
        return len(glob.glob(os.path.join(self.root, "experiments", "examples-*.toml"))), \
            "experiments/examples-*.toml"


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def paragraphs(text):
    """Yields (first line number, text) for each paragraph: the lines up to a blank one, a list
    item with its continuation lines, each table row and fence line on its own."""
    start, lines = None, []
    for n, line in enumerate(text.split("\n"), 1):
        alone = line.lstrip().startswith(("|", "```"))
        item = re.match(r"\s*([-*]|\d+\.) ", line)
        if not line.strip() or alone or item:
            if lines:
                yield start, "\n".join(lines)
            start, lines = None, []
            if alone:
                yield n, line
                continue
            if not item:
                continue
        if start is None:
            start = n
        lines.append(line)
    if lines:
        yield start, "\n".join(lines)


SUITE = r"\bctest\b|test suite|the suite|googletest"
SANITIZER = r"sanitiz|\basan\b"


def check_counts(path, text, truth):
    def claim(key, value, where, what):
        got, how = truth.get(key)
        if got is None:
            problem(path, where, f"quotes {value} {what}, which this build cannot check: {how}")
        elif value != got:
            problem(path, where, f"quotes {value} {what}; {how} gives {got}")

    for start, para in paragraphs(text):
        def line_of(m):
            return start + para.count("\n", 0, m.start())
        # N tests: of the suite or of the sanitizer run by the nearest of their words before it in
        # the paragraph (or else after it); without either, programs tested by the search
        for m in re.finditer(NUMBER + r" (?:fast |unit |GoogleTest |ctest )?tests\b", para, re.I):
            words = [(w.start(), "sanitizer_tests" if re.match(SANITIZER, w.group(0), re.I)
                      else "suite_tests")
                     for w in re.finditer(SANITIZER + "|" + SUITE, para, re.I)]
            before = [k for at, k in words if at < m.start()]
            kind = before[-1] if before else (words[0][1] if words else None)
            if kind:
                claim(kind, number(m.group(1)), line_of(m),
                      "sanitizer tests" if kind == "sanitizer_tests" else "tests in the suite")
        for m in re.finditer(NUMBER + r" (?:fixed |deterministic |bench |benchmark )*workloads\b",
                             para, re.I):
            workloads, how = truth.get("workloads")
            if workloads is None:
                problem(path, line_of(m), f"quotes {m.group(1)} workloads, which this build "
                        f"cannot check: {how}")
            elif number(m.group(1)) != len(workloads):
                problem(path, line_of(m), f"quotes {m.group(1)} bench workloads; {how} has "
                        f"{len(workloads)} ({' '.join(workloads)})")
        for m in re.finditer(r"`?\b([a-z][a-z0-9]*(?:-[a-z0-9]+)+)`? workload\b", para):
            workloads, how = truth.get("workloads")
            if workloads is not None and m.group(1) not in workloads:
                problem(path, line_of(m), f"names the workload {m.group(1)}, which {how} does "
                        f"not have ({' '.join(workloads)})")
        for m in re.finditer(NUMBER + r" random programs\b", para, re.I):
            claim("signature_programs", number(m.group(1)), line_of(m), "random programs")
        for m in re.finditer(r"examples-\*\.toml`? (?:are|is|holds?) " + NUMBER + r"\b", para,
                             re.I):
            claim("example_experiments", number(m.group(1)), line_of(m), "examples experiments")


def check_tense(path, text):
    for n, line in enumerate(text.split("\n"), 1):
        for m in re.finditer(r"\btoday(?:'s)?\b|\bissues? \d+\b|\bthis session\b", line, re.I):
            problem(path, n, f"'{m.group(0)}': say what holds of the code, and put dated figures "
                    f"in {MEASUREMENTS}")


def exists(root, base, target):
    """Whether target, relative to the folder of the file base or to the root, or (a bare NAME.md)
    in docs/, names a file or folder."""
    target = target.rstrip("/")
    folders = [os.path.join(root, os.path.dirname(base)), root]
    if "/" not in target:
        folders.append(os.path.join(root, "docs"))
    return any(os.path.exists(os.path.normpath(os.path.join(d, target))) for d in folders)


PLACEHOLDERS = {"NAME", "FILE", "DIR", "CASE", "TARGET", "EXPERIMENT", "DOMAIN", "LAYER"}


def placeholder(target):
    """experiments/x.toml, models/X.xml, NAME.clj: a name that stands for any."""
    stem = os.path.basename(target.rstrip("/")).split(".")[0]
    return len(stem) == 1 or stem in PLACEHOLDERS or stem.startswith("my-")


def check_names(root, path, text, doc):
    """Links and names of files in a doc; in another file, only the names of docs (docs/... and
    NAME.md), since its other paths may be of anything (another project's, a counter's name)."""
    for n, line in enumerate(text.split("\n"), 1):
        if path.endswith(".md"):
            for m in re.finditer(r"\[[^\]]*\]\(([^)\s]+)\)", line):
                target = m.group(1).split("#")[0]
                if not target or re.match(r"[a-z][a-z0-9+.-]*:", target):
                    continue  # an anchor on this page, a URL
                if not os.path.exists(os.path.normpath(
                        os.path.join(root, os.path.dirname(path), target))):
                    problem(path, n, f"link to {m.group(1)}: no such file")
        folders = FOLDERS if doc else ("docs",)
        for m in re.finditer(r"(?<![\w./~:$\\-])((?:\.\./)?(?:" + "|".join(map(re.escape, folders))
                             + r")/[A-Za-z0-9_.+/-]*)", line):
            target, after = m.group(1).rstrip("."), line[m.end():m.end() + 1]
            if (after and after in "*<{$") or placeholder(target):
                continue  # a pattern or a placeholder: tests/<domain>_test.cpp, examples-*.toml
            if not exists(root, path, target):
                problem(path, n, f"names {target}: no such file or folder")
        for m in re.finditer(r"(?<![\w./~:$\\{-])([A-Za-z0-9_-]+\.md)\b", line):
            if not placeholder(m.group(1)) and not exists(root, path, m.group(1)):
                problem(path, n, f"names {m.group(1)}: no such file")


def cmake_layers(root):
    """{layer: set of the layers it depends on} from CMakeLists.txt's oops_layer(NAME ... DEPENDS ...)."""
    text = read(os.path.join(root, "CMakeLists.txt"))
    layers = {}
    for m in re.finditer(r"^oops_layer\((\w+)(.*?)\)", text, re.M | re.S):
        deps = re.search(r"DEPENDS((?:\s+\w+)+)", m.group(2))
        layers[m.group(1)] = set(deps.group(1).split()) if deps else set()
    return layers


def check_layer_table(root):
    path = "docs/architecture.md"
    layers = cmake_layers(root)
    seen = set()
    for n, line in enumerate(read(os.path.join(root, path)).splitlines(), 1):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 4 or not cells[1].startswith("`src/"):
            continue
        layer, folder, deps = cells[0], cells[1].strip("`"), cells[3]
        if layer not in layers:
            problem(path, n, f"layer '{layer}' is no oops_layer of CMakeLists.txt")
            continue
        seen.add(layer)
        if folder != f"src/{layer}/":
            problem(path, n, f"layer {layer}'s folder is src/{layer}/, not {folder}")
        said = set() if deps in ("—", "-", "") else {d.strip() for d in deps.split(",")}
        if said != layers[layer]:
            problem(path, n, f"layer {layer} depends on {', '.join(sorted(layers[layer])) or 'none'} "
                             f"(CMakeLists.txt), not {', '.join(sorted(said)) or 'none'}")
    for layer in sorted(set(layers) - seen):
        problem(path, 1, f"the layer table has no row for layer {layer} (CMakeLists.txt)")


def check_option_table(root, truth):
    """The rows of the robot's option table name the options the snake declares, each once."""
    path = "docs/domains.md"
    text = read(os.path.join(root, path))
    start = text.find("## Your own robot")
    if start < 0:
        problem(path, 1, 'no section "Your own robot" with the robot\'s option table')
        return
    names, line_of = [], {}
    for n, line in enumerate(text[start:].splitlines(), text[:start].count("\n") + 1):
        if line.startswith("| option |"):
            line_of["table"] = n
        elif "table" in line_of and line.startswith("| `"):
            for name in re.findall(r"`([A-Za-z_]+)`", line.split("|")[1]):
                names.append(name)
                line_of.setdefault(name, n)
        elif "table" in line_of and not line.startswith("|"):
            break
    declared, source = truth.get("snake_options")
    if declared is None:
        problem(path, line_of.get("table", 1), f"cannot check the option table: {source}")
        return
    for name in sorted(set(declared) - set(names)):
        problem(path, line_of.get("table", 1), f"option `{name}` ({source}) is not in the table")
    for name in sorted(set(names) - set(declared)):
        problem(path, line_of[name], f"option `{name}` is in the table but not in {source}")


def main():
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=here, help="the repository (default: this script's)")
    ap.add_argument("--build", help="the Release build (default: ROOT/build)")
    ap.add_argument("--sanitize-build", help="the sanitizer build (default: ROOT/build-sanitize)")
    a = ap.parse_args()
    root = os.path.abspath(a.root)
    truth = Truth(root, os.path.abspath(a.build or os.path.join(root, "build")),
                  os.path.abspath(a.sanitize_build or os.path.join(root, "build-sanitize")))

    docs = ["README.md"] + sorted(os.path.relpath(p, root)
                                  for p in glob.glob(os.path.join(root, "docs", "*.md")))
    for path in docs:
        text = read(os.path.join(root, path))
        if path != MEASUREMENTS:
            check_counts(path, text, truth)
            check_tense(path, text)
        check_names(root, path, text, doc=True)
    check_layer_table(root)
    check_option_table(root, truth)
    others = 0
    for folder in OTHER_TEXT:
        for dirpath, dirnames, files in os.walk(os.path.join(root, folder)):
            dirnames[:] = [d for d in dirnames if d not in ("__pycache__", "regressions")]
            for f in files:
                full = os.path.join(dirpath, f)
                try:
                    text = read(full)
                except (UnicodeDecodeError, OSError):
                    continue  # data, not text
                if len(text) > 200_000:
                    continue  # a data file
                others += 1
                rel = os.path.relpath(full, root)
                check_names(root, rel, text, doc=False)

    for p in problems:
        print(p)
    if problems:
        print(f"check-docs: {len(problems)} problem{'s' if len(problems) != 1 else ''} "
              f"(see docs/measurements.md for where dated figures go)", file=sys.stderr)
        return 1
    checked = ", ".join(f"{k.replace('_', ' ')} {v[0] if not isinstance(v[0], list) else len(v[0])}"
                        for k, v in sorted(truth.cache.items()) if v[0] is not None)
    print(f"check-docs: {len(docs)} docs and {others} other files agree with the code"
          + (f" ({checked})" if checked else ""))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except OSError as e:
        print(f"check-docs: error: {e}", file=sys.stderr)
        sys.exit(2)
