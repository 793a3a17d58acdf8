"""The Python package against the command line (docs/python.md); run by ctest as `python`."""

import json
import os
import signal
import subprocess
import sys
import tempfile
import textwrap
import threading
import time

import pytest

import oops
from summaries import comparable

BUILD = os.environ.get("OOPS_BUILD_DIR", os.path.join(os.path.dirname(__file__), "../../build"))
CLI = os.path.join(BUILD, "oops")


def cli_summary(tmp_path, *args):
    out = tmp_path / "cli"
    subprocess.run([CLI, "run", *args, "--out", str(out), "--quiet"], check=True,
                   capture_output=True)
    with open(out / "summary.json") as f:
        return json.load(f)


def test_a_python_run_writes_the_summary_of_the_command_line(tmp_path, capfd):
    r = oops.run("symmetry", out=tmp_path / "py", tasks=4)
    assert capfd.readouterr() == ("", "")  # no prints unless asked
    assert len(r.tasks) == 4 and all(t["solved"] for t in r.tasks)
    assert r.finished
    assert comparable(r.summary) == comparable(cli_summary(tmp_path, "symmetry", "--tasks", "4"))
    assert oops.load(r.dir).tasks == r.tasks


def test_threads_do_not_change_the_results(tmp_path):
    one = oops.run("symmetry", out=tmp_path / "one", tasks=3)
    two = oops.run("symmetry", out=tmp_path / "two", tasks=3, threads=2)
    assert comparable(one.summary) == comparable(two.summary)


def test_resume_goes_on_to_the_uninterrupted_run(tmp_path):
    part = oops.run("symmetry", out=tmp_path / "part", tasks=2)
    assert len(part.tasks) == 2
    whole = oops.resume(part.dir, tasks=4)
    assert [t["index"] for t in whole.tasks] == [1, 2, 3, 4]
    straight = oops.run("symmetry", out=tmp_path / "straight", tasks=4)
    assert comparable(whole.summary) == comparable(straight.summary)


def test_progress_sees_every_event_and_a_raise_stops_the_run(tmp_path):
    seen = []
    oops.run("symmetry", out=tmp_path / "all", tasks=2, progress=seen.append)
    kinds = [e["event"] for e in seen]
    assert kinds[0] == "run_started" and kinds[-1] == "run_finished"
    assert kinds.count("solution_found") == 2
    assert [e for e in seen if e["event"] != "progress"] == oops.load(tmp_path / "all").events()

    class Enough(Exception):
        pass

    def stop_at_second_task(e):
        if e["event"] == "task_started" and e["task"] == 2:
            raise Enough()

    with pytest.raises(Enough):
        oops.run("symmetry", out=tmp_path / "stopped", tasks=3, progress=stop_at_second_task)
    stopped = oops.load(tmp_path / "stopped")
    assert not stopped.finished and len(stopped.tasks) == 1
    assert os.path.exists(tmp_path / "stopped" / "checkpoint.json")
    resumed = oops.resume(stopped.dir)  # the run's own tasks=3
    assert comparable(resumed.summary) == comparable(cli_summary(tmp_path, "symmetry", "--tasks", "3"))


def test_ctrl_c_stops_keeps_the_checkpoint_and_raises_keyboard_interrupt(tmp_path):
    out = tmp_path / "run"
    script = textwrap.dedent(f"""
        import oops, sys
        try:
            oops.run("symmetry", out={str(out)!r}, tasks=12,
                     progress=lambda e: print(e["event"], flush=True))
        except KeyboardInterrupt:
            print("KeyboardInterrupt", flush=True)
        # Python's own handler is back after the run: a Ctrl-C now interrupts Python at once
        import os, signal, time
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(5)
        except KeyboardInterrupt:
            print("second KeyboardInterrupt", flush=True)
            sys.exit(3)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                         env=dict(os.environ))
    for line in p.stdout:
        if line.strip() == "solution_found":  # the first task is done: its checkpoint is there
            p.send_signal(signal.SIGINT)
            break
    rest = p.stdout.read()
    assert p.wait(timeout=120) == 3, rest
    assert "KeyboardInterrupt\nsecond KeyboardInterrupt" in rest
    run = oops.load(out)
    assert not run.finished and 1 <= len(run.tasks) < 12
    assert run.events()[-1]["event"] == "run_stopped"
    more = len(run.tasks) + 2
    resumed = oops.resume(out, tasks=more)
    assert comparable(resumed.summary) == comparable(
        cli_summary(tmp_path, "symmetry", "--tasks", str(more)))


def test_the_search_releases_the_gil(tmp_path):
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    t = threading.Thread(target=tick)
    t.start()
    time.sleep(0.05)
    start = time.monotonic()
    try:
        oops.run("symmetry", out=tmp_path / "r", tasks=8)
    finally:
        done.set()
        t.join()
    end = time.monotonic()
    during = [x for x in ticks if start < x < end]
    # the ticking thread went on while the search ran (it could not, were the GIL held): about one
    # tick per 10 ms, of which a fifth is asked for on a loaded machine
    assert end - start > 0.05
    assert len(during) >= max(2, (end - start) / 0.05)


def test_exec_gives_the_outcome_and_the_trace():
    o = oops.exec("symmetry", "defnp c1 calltp c2 endnp", instance=3)
    assert o["outcome"] == "solved" and o["domain"] == "symmetry" and o["instance"] == 3
    assert o["time_units"] == 167 and "trace" not in o
    cli = subprocess.run([CLI, "exec", "-e", "symmetry", "-n", "3", "--json",
                          "defnp c1 calltp c2 endnp"], capture_output=True, text=True)
    assert json.loads(cli.stdout) == o
    t = oops.exec("symmetry", "defnp c1 calltp c2 endnp", instance=3, trace=True)
    assert len(t["trace"]) == t["steps"]
    assert t["trace"][0]["name"] == "defnp" and t["trace"][0]["ip"] == t["start"]
    short = oops.exec("symmetry", "defnp c1 calltp c2 endnp", instance=3, max_time=20)
    assert short["outcome"] == "out of time" and short["time_units"] <= 20


def test_instructions_are_the_commands_table():
    rows = oops.instructions("hanoi")
    names = [r["name"] for r in rows]
    assert "c1" in names and "mvdsk" in names
    assert abs(sum(r["probability"] for r in rows) - 1) < 1e-9
    cli = subprocess.run([CLI, "instructions", "hanoi"], capture_output=True, text=True).stdout
    assert sum(1 for line in cli.splitlines()[2:] if "(unused)" not in line) == len(rows)


def test_experiments_from_files_and_toml_text(tmp_path):
    x = oops.Experiment("symmetry")
    assert x.name == "symmetry" and x.domains == ["symmetry"] and x.task_count == 30
    y = oops.Experiment.from_toml(x.text, "copy.toml")
    r = oops.run(y, out=tmp_path / "r", tasks=1)
    assert r.tasks[0]["solved"]
    f = tmp_path / "mine.toml"
    f.write_text(x.text)
    assert oops.Experiment(f).path == str(f)


def test_errors_are_oops_errors_with_the_commands_message(tmp_path):
    lines = oops.Experiment("symmetry").text.split("\n")
    k = lines.index("instances = [1, 30]")
    lines[k] = 'instances = "many"'
    with pytest.raises(oops.Error, match=rf"^bad\.toml:{k + 1}: .*instances") as e:
        oops.Experiment.from_toml("\n".join(lines), "bad.toml")
    assert "\n" not in str(e.value)
    with pytest.raises(oops.Error, match="no experiment 'nosuch'"):
        oops.run("nosuch")
    with pytest.raises(oops.Error, match="nosuchword"):
        oops.exec("symmetry", "c1 nosuchword")
    with pytest.raises(oops.Error):
        oops.exec("hanoi", "c1", instance=-4)
    with pytest.raises(oops.Error, match="no such run directory"):
        oops.load(tmp_path / "none")
    with pytest.raises(oops.Error, match="no such run directory"):
        oops.resume(tmp_path / "none")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("x")
    with pytest.raises(oops.Error, match="not empty"):
        oops.run("symmetry", out=tmp_path / "full")
    with pytest.raises(oops.Error, match="threads"):
        oops.run("symmetry", out=tmp_path / "t", threads=0)
    assert issubclass(oops.Error, RuntimeError)


def test_help_and_docstrings():
    for f in (oops.run, oops.resume, oops.load, oops.exec, oops.instructions, oops.Experiment,
              oops.Run):
        assert f.__doc__ and len(f.__doc__) > 40
    assert os.path.exists(os.path.join(os.path.dirname(oops.__file__), "__init__.pyi"))


def test_the_example_script_plots_the_runs_phases(tmp_path):
    pytest.importorskip("matplotlib")
    script = os.path.join(os.path.dirname(__file__), "../../examples/symmetry_phases.py")
    png = tmp_path / "t.png"
    out = subprocess.run([sys.executable, script, "--tasks", "3", "--out", str(tmp_path / "r"),
                          "--png", str(png)], capture_output=True, text=True, env=dict(os.environ))
    assert out.returncode == 0, out.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    tasks = oops.load(tmp_path / "r").tasks
    assert [line.split()[-1] for line in out.stdout.splitlines()[:3]] == [
        f"2^{t['T'].bit_length() - 1}" for t in tasks]


def test_the_notebook_runs(tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    pytest.importorskip("matplotlib")
    import matplotlib
    matplotlib.use("Agg")
    path = os.path.join(os.path.dirname(__file__), "../../examples/symmetry_phases.ipynb")
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    monkeypatch.setattr(tempfile, "mkdtemp", lambda prefix="": str(tmp_path))
    scope = {}
    for cell in nb.cells:
        if cell.cell_type == "code":
            exec(compile(cell.source, path, "exec"), scope)
    assert len(scope["run"].tasks) == 8 and len(scope["Ts"]) == 8


def test_wrong_argument_types_name_the_argument(tmp_path):
    cases = [
        (lambda: oops.run("symmetry", out=tmp_path / "a", tasks="3"), r"oops\.run: tasks must be an int"),
        (lambda: oops.run("symmetry", out=tmp_path / "b", threads=2.0), r"oops\.run: threads must be an int"),
        (lambda: oops.run("symmetry", out=3), r"oops\.run: out must be a path"),
        (lambda: oops.run("symmetry", out=tmp_path / "c", tasks=True), r"tasks must be an int"),
        (lambda: oops.run(42), r"experiment must be an oops\.Experiment, a name or a path, not int"),
        (lambda: oops.resume(tmp_path / "d", tasks=[1]), r"oops\.resume: tasks must be an int"),
        (lambda: oops.exec("symmetry", b"c1 \xff c2"), r"oops\.exec: program must be a str.*not bytes"),
        (lambda: oops.exec("symmetry", "c1", instance="3"), r"oops\.exec: instance must be an int"),
        (lambda: oops.exec("symmetry", "c1", max_time=1.5), r"oops\.exec: max_time must be an int"),
        (lambda: oops.instructions("symmetry", domain=None), r"oops\.instructions: domain must be a str"),
    ]
    for call, message in cases:
        with pytest.raises(TypeError, match=message):
            call()
    assert not list(tmp_path.iterdir())


def test_an_error_about_bytes_that_are_no_utf8_says_what_it_is():
    # a program text with a byte that is no UTF-8 (surrogateescape gives such a str): the error
    # names it as an escape instead of arriving empty
    with pytest.raises(oops.Error) as e:
        oops.exec("symmetry", "c1 \udcff c2".encode("utf-8", "surrogateescape").decode("latin-1"))
    assert str(e.value)
    with pytest.raises(oops.Error, match=r"\\xff|ÿ"):
        oops.Experiment.from_toml('name = "x"\n[language]\ninstructions = ["c1\\u00ff"]\n'
                                  '[[tasks]]\ndomain = "symmetry"\ninstances = [1, 1]\n', "x.toml")


def test_the_namespace_is_the_api():
    public = sorted(n for n in dir(oops) if not n.startswith("_"))
    assert public == sorted(oops.__all__)
    for name in oops.__all__:
        assert getattr(oops, name).__doc__, name


def test_a_domains_options_are_those_of_oops_options():
    options = {o["name"]: o for o in oops.options("snake")}
    assert options["k"]["default"] == "100"
    assert options["k"]["kind"] == "an integer in 0..1000000000"
    assert options["goal"]["default"] == '"walk"'
    assert oops.options("hanoi") == []
    with pytest.raises(oops.Error, match="no domain called 'nope'"):
        oops.options("nope")
