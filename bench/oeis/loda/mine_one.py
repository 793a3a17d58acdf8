#!/usr/bin/env python3
"""Mine one target sequence with `loda mine` under a CPU-time budget.

Usage: python3 mine_one.py LODA_BIN HOME WORK_DIR ANUMBER BUDGET_CPU_S PROFILE LOGFILE

HOME is a per-worker LODA_HOME made by run_loda.sh (its programs/oeis/deny.txt is rewritten
here so that every sequence except ANUMBER is denied, i.e. the miner matches only ANUMBER).
Starts `loda mine -i PROFILE`, waits for the log line "Mining programs" (end of start-up:
loading 154k sequences and the program statistics), then counts the process's own CPU time
(user+sys from /proc/PID/stat) from that moment. Stops the miner as soon as it logs a new
program for ANUMBER ("Found program for ...") or when BUDGET_CPU_S of CPU time is used.
Copies a found program (HOME/programs/local/ANUMBER.asm) next to LOGFILE.
Prints one tab-separated line: anumber found(0/1) mining_cpu_s startup_cpu_s wall_s.
"""
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    try:
        with open("/proc/%d/stat" % pid) as f:
            parts = f.read().rsplit(")", 1)[1].split()
        return (int(parts[11]) + int(parts[12])) / TICK  # utime + stime
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return None


def main():
    loda, home, work, target, budget, profile, logfile = sys.argv[1:8]
    budget = float(budget)
    progs = os.path.join(home, "programs")
    # deny list: the repository's own deny list plus every sequence except the target
    with open(os.path.join(progs, "oeis", "deny.txt"), "w") as out:
        with open(os.path.join(work, "programs", "oeis", "deny.txt")) as base:
            out.write(base.read())
        with open(os.path.join(work, "seqs", "oeis", "stripped")) as s:
            for line in s:
                a = line[:7]
                if a[0] == "A" and a != target:
                    out.write(a + "\n")
    # fresh local programs folder and cache (found programs land in programs/local)
    local = os.path.join(progs, "local")
    shutil.rmtree(local, ignore_errors=True)
    os.makedirs(local)
    with open(os.path.join(local, ".update"), "w") as f:
        f.write("1\n")
    shutil.rmtree(os.path.join(home, "cache"), ignore_errors=True)

    env = dict(os.environ, LODA_HOME=home)
    t0 = time.time()
    log = open(logfile, "w")
    p = subprocess.Popen([loda, "mine", "-i", profile], env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, bufsize=1)
    state = {"start_cpu": None, "found": False}

    def reader():
        for line in p.stdout:
            log.write(line)
            log.flush()
            if state["start_cpu"] is None and "Mining programs" in line:
                state["start_cpu"] = cpu_seconds(p.pid)
            if "Found program for " + target in line:
                state["found_cpu"] = cpu_seconds(p.pid)
                state["found"] = True

    th = threading.Thread(target=reader, daemon=True)
    th.start()
    used = None
    while p.poll() is None:
        time.sleep(0.1)
        c = cpu_seconds(p.pid)
        if state["found"]:
            break
        if state["start_cpu"] is not None and c is not None:
            used = c - state["start_cpu"]
            if used >= budget:
                break
        if time.time() - t0 > 20 * budget + 600:  # safety net
            break
    if p.poll() is None:
        p.send_signal(signal.SIGKILL)
    p.wait()
    th.join(timeout=5)
    wall = time.time() - t0
    start = state["start_cpu"] if state["start_cpu"] is not None else float("nan")
    if state["found"]:
        used = state["found_cpu"] - start
    elif used is None:
        used = float("nan")
    found_prog = os.path.join(local, target + ".asm")
    if os.path.exists(found_prog):
        shutil.copy(found_prog, os.path.join(os.path.dirname(os.path.abspath(logfile)),
                                             target + ".asm"))
    print("%s\t%d\t%.2f\t%.2f\t%.1f" % (target, int(state["found"]), used, start, wall))
    log.close()


if __name__ == "__main__":
    main()
