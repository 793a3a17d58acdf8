#!/usr/bin/env python3
"""Runs the 1^n2^n tasks of the OOPS paper from Python and plots the phase T that solved each.

    PYTHONPATH=build/python python3 examples/symmetry_phases.py [--tasks N] [--out DIR] [--png FILE]

The run directory keeps everything (oops show DIR prints it as a table); the plot shows log2 T
per task, prolongations and fresh programs apart (docs/python.md).
"""

import argparse
import math
import os
import tempfile

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt

import oops


def plot_phases(tasks, png):
    """Draws log2 T of each task into `png`; returns the (task, log2 T) points drawn."""
    points = [(t["index"], math.log2(t["T"])) for t in tasks]
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for kind, marker in (("prolongation", "o"), ("fresh", "s")):
        xs = [t["index"] for t in tasks if t["search"] == kind]
        ys = [math.log2(t["T"]) for t in tasks if t["search"] == kind]
        ax.plot(xs, ys, marker, label=kind)
    ax.set_xlabel("task (n of 1^n2^n)")
    ax.set_ylabel("log2 T of the solving phase")
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return points


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tasks", type=int, default=10, help="tasks to solve (default 10 of 30)")
    p.add_argument("--out", help="run directory (default: a new temporary one)")
    p.add_argument("--png", default="symmetry_phases.png", help="the plot (default %(default)s)")
    a = p.parse_args()
    out = a.out or os.path.join(tempfile.mkdtemp(prefix="oops-"), "symmetry")

    def progress(e):
        if e["event"] == "solution_found":
            print(f"task {e['task']:2} solved at T = 2^{int(math.log2(e['T']))}", flush=True)

    run = oops.run("symmetry", out=out, tasks=a.tasks, progress=progress)
    points = plot_phases(run.tasks, a.png)
    for t in run.tasks:
        print(f"{t['name']:16} {t['search']:12} {t['new_tokens']}")
    print(f"{len(points)} tasks; run directory {run.dir}; plot {a.png}")


if __name__ == "__main__":
    main()
