"""oops: the Optimal Ordered Problem Solver from Python.

The search runs in C++ (the same code as the ``oops`` command); Python gets its results as plain
data: the run directory's summary.json as dicts, ``oops exec``'s outcome as a dict.

    >>> import oops
    >>> r = oops.run("symmetry", out="/tmp/sym", tasks=3)
    >>> [t["T"] for t in r.tasks]
    >>> oops.exec("symmetry", "defnp 2toD", instance=3)["outcome"]

Errors are ``oops.Error`` with the command line's one-line message (``FILE:LINE: what``).
Ctrl-C stops a run, keeps its checkpoint and raises KeyboardInterrupt; ``oops.resume(dir)``
continues it. Nothing is printed unless a ``progress`` callback prints.

See docs/python.md in the repository.
"""

from __future__ import annotations

# Imported under private names, and the typing names only for type checkers, so that the
# package's namespace is its API (__all__).
import json as _json
import os as _os
import typing as _typing

from . import _oops

if _typing.TYPE_CHECKING:
    import os
    from typing import Any, Callable, Dict, List, Optional, Union

    ExperimentLike = Union["Experiment", str, os.PathLike]
    Progress = Callable[[Dict[str, Any]], Any]

Error = _oops.Error
Error.__doc__ = "An oops error: a malformed experiment, program, run directory or argument."

Tape = _oops.Tape
Tape.__doc__ = """A task tape as a domain written in Python sees it (register_domain).

n: the instance; dp, Dp: the depths of ds and Ds; ds(k), Ds(k): entry k (1 = bottom);
ds_values(), Ds_values(): the whole stacks, bottom first; cells, cell(i): the domain's own cells
(i = 0..cells-1, as many as state_cells(n) asked for). In init() only: push(v), push_D(v) and
set_cell(i, v). A view is valid only during the call it is passed to."""

Exec = _oops.Exec
Exec.__doc__ = """What an instruction of a Python domain gets (register_domain): n, dp, ds(k),
cells, cell(i), budget_left(); halt(why) (before any charge), charge(cost) -> bool, then
set_ds(k, v), set_dp(d), set_cell(i, v). Valid only during the call."""

__all__ = ["Error", "Experiment", "Run", "Tape", "Exec", "run", "resume", "load", "exec", "instructions",
           "register_domain", "domains", "options"]


class Experiment:
    """An experiment: a TOML file of instructions, limits and task families (README, "Writing an experiment").

    ``Experiment("symmetry")`` loads experiments/symmetry.toml (searched in $OOPS_EXPERIMENTS,
    ./experiments and the source tree) or a path; ``Experiment.from_toml(text)`` reads TOML text.
    """

    def __init__(self, name_or_path: Union[str, os.PathLike]):
        self._x = _oops.load_experiment(_os.fspath(name_or_path))

    @classmethod
    def from_toml(cls, text: str, source: str = "<string>") -> "Experiment":
        """The experiment of TOML `text`; `source` names it in errors ("SOURCE:LINE: ...")."""
        e = cls.__new__(cls)
        e._x = _oops.parse_experiment(text, source)
        return e

    @property
    def name(self) -> str:
        return self._x.name

    @property
    def description(self) -> str:
        return self._x.description

    @property
    def path(self) -> str:
        """The file it was read from ("" for TOML text)."""
        return self._x.path

    @property
    def text(self) -> str:
        """Its TOML text, as a run directory keeps it."""
        return self._x.text

    @property
    def task_count(self) -> int:
        """The number of tasks of its sequence (an adaptive family counts its first)."""
        return self._x.task_count()

    @property
    def domains(self) -> List[str]:
        """The domain of each task family, in order."""
        return self._x.domains()

    def __repr__(self) -> str:
        return f"oops.Experiment({self.name!r})"


_PATH = (str, _os.PathLike)


def _experiment(x: ExperimentLike) -> Any:
    if isinstance(x, Experiment):
        return x._x
    if not isinstance(x, _PATH):
        raise TypeError("oops: experiment must be an oops.Experiment, a name or a path, not "
                        f"{type(x).__name__}")
    return Experiment(x)._x


class Run:
    """A run directory: its summary (summary.json) and events (events.jsonl), read when asked."""

    def __init__(self, dir: Union[str, os.PathLike]):
        self.dir = _os.fspath(dir)

    @property
    def summary(self) -> Dict[str, Any]:
        """summary.json as a dict: "experiment", "tasks", "totals", "frozen_code", ...

        Raises oops.Error if the run has not finished a task yet (there is no summary)."""
        return _json.loads(_oops.read_summary(self.dir))

    @property
    def tasks(self) -> List[Dict[str, Any]]:
        """One dict per finished task, with summary.json's fields (T, solved, program, tests,
        time_units, ...); [] if none has finished."""
        if not _os.path.exists(_os.path.join(self.dir, "summary.json")):
            return []
        return self.summary["tasks"]

    def events(self) -> List[Dict[str, Any]]:
        """events.jsonl as dicts (a line cut short by a kill is skipped)."""
        out = []
        try:
            with open(_os.path.join(self.dir, "events.jsonl"), encoding="utf-8") as f:
                for line in f:
                    try:
                        out.append(_json.loads(line))
                    except ValueError:
                        pass
        except FileNotFoundError:
            pass
        return out

    @property
    def finished(self) -> bool:
        """Whether the run's last start ran to its end (not stopped)."""
        ends = [e["event"] for e in self.events() if e.get("event") in ("run_finished", "run_stopped")]
        return bool(ends) and ends[-1] == "run_finished"

    def __repr__(self) -> str:
        return f"oops.Run({self.dir!r})"




def _require(function: str, argument: str, value: Any, types: Any, what: str) -> None:
    """A TypeError naming the argument and what it must be, before a wrong type reaches C++."""
    # bool is an int to isinstance; no argument here takes True for a number
    if not isinstance(value, types) or (isinstance(value, bool) and bool not in
                                        (types if isinstance(types, tuple) else (types,))):
        raise TypeError(f"oops.{function}: {argument} must be {what}, not {type(value).__name__}")


def _progress(callback: Optional[Progress]) -> Optional[Callable[[str], None]]:
    if callback is None:
        return None
    return lambda text: callback(_json.loads(text))


def run(experiment: ExperimentLike, out: Optional[Union[str, os.PathLike]] = None,
        tasks: Optional[int] = None, threads: int = 1,
        progress: Optional[Progress] = None) -> Run:
    """Runs an experiment's task sequence, as ``oops run``; returns its Run.

    out: the run directory (must not exist or be empty; None: a new one under runs/).
    tasks: stop after this many tasks (None: the whole sequence).
    threads: search threads; the results do not depend on them.
    progress: called with each event as it is written to events.jsonl (a dict with "event":
        "task_started", "phase_finished", "solution_found", ...) and with {"event": "progress",
        "task", "T", "tests", "time_units"} at most five times a second. An exception it raises
        stops the run (its checkpoint is kept) and is raised again.
    """
    if out is not None:
        _require("run", "out", out, _PATH, "a path or None")
    if tasks is not None:
        _require("run", "tasks", tasks, int, "an int or None")
    _require("run", "threads", threads, int, "an int")
    if progress is not None and not callable(progress):
        raise TypeError(f"oops.run: progress must be callable or None, not {type(progress).__name__}")
    x = _experiment(experiment)
    dir = _oops.run(x, None if out is None else _os.fspath(out), tasks, threads,
                    _progress(progress))
    return Run(dir)


def resume(dir: Union[str, os.PathLike], tasks: Optional[int] = None, threads: int = 1,
           progress: Optional[Progress] = None) -> Run:
    """Continues a stopped run from its checkpoint, as ``oops resume``; returns its Run.

    tasks: as in run() (None: the limit the run was started with)."""
    _require("resume", "dir", dir, _PATH, "a path")
    if tasks is not None:
        _require("resume", "tasks", tasks, int, "an int or None")
    _require("resume", "threads", threads, int, "an int")
    if progress is not None and not callable(progress):
        raise TypeError(
            f"oops.resume: progress must be callable or None, not {type(progress).__name__}")
    d = _os.fspath(dir)
    _oops.resume(d, tasks, threads, _progress(progress))
    return Run(d)


def load(dir: Union[str, os.PathLike]) -> Run:
    """The Run of an existing run directory; raises oops.Error if it is none."""
    d = _os.fspath(dir)
    if not _os.path.isdir(d):
        raise Error(f"{d}: no such run directory")
    if not _os.path.exists(_os.path.join(d, "experiment.toml")):
        raise Error(f"{d}/experiment.toml: missing (not a run directory?)")
    return Run(d)


def exec(experiment: ExperimentLike, program: str, instance: Optional[int] = None,
         trace: bool = False, max_time: Optional[int] = None,
         domain: str = "") -> Dict[str, Any]:
    """Runs a program on one task instance without search, as ``oops exec``.

    program: program text; "p1 | p2 | p3" freezes p1 and p2 first as q^1, q^2.
    instance: the instance (None: the domain's choice).
    trace: include "trace", one dict per instruction (ip, opcode, name, quoted, dp, ds top first).
    max_time: time units at most (None: 10**11, as the command line).
    domain: the task family's domain (""; the last family's).
    Returns {"outcome": "solved" | "halted" | "out of time" | "ended", "reason", "time_units",
    "steps", "domain", "instance", "start", ...the domain's results}.
    """
    _require("exec", "program", program, str, "a str of program text")
    if instance is not None:
        _require("exec", "instance", instance, int, "an int or None")
    if max_time is not None:
        _require("exec", "max_time", max_time, int, "an int or None")
    _require("exec", "domain", domain, str, "a str")
    x = _experiment(experiment)
    text = _oops.exec(x, program, None if instance is None else int(instance), domain, trace,
                      10**11 if max_time is None else int(max_time))
    return _json.loads(text)


def instructions(experiment: ExperimentLike, domain: str = "") -> List[Dict[str, Any]]:
    """The instruction table of ``oops instructions``: one dict per token (opcode, name, group,
    pops, pushes, probability in the family's first tasks, cost)."""
    _require("instructions", "domain", domain, str, "a str")
    return _oops.instructions(_experiment(experiment), domain)


def register_domain(domain: Any, name: Optional[str] = None) -> None:
    """Registers a task domain written in Python, for the experiments loaded after it.

    `domain` is an object (or a class, made with no arguments) with
        init(tape, n)       writes instance n's inputs: tape.push(v) onto ds, tape.push_D(v),
                            tape.set_cell(i, v)
        solved(tape)        the goal test: True or False, or (bool, cost) with the time units it
                            costs (default 1; the built-in domains charge the cells they read)
    and optionally goal_at: "every_instruction" (the default: a state goal, asked after every
    instruction) or "end" (a function's answer, asked only where the program ends: when it asks
    for its next token or its main program returns; docs/semantics.md, "Goal tests"),
    check_instance(n) (raise for no instance), state_cells(n) (how many cells of
    its own a tape needs, default 0), results(tape) (a dict for summary.json), tapes(n) (the
    tapes of task n, a list of ints, each what init and tape.n get: one program must solve them
    all; default [n]), held_out(n) (tapes the search never sees, run on the program found: a
    list of ints, default []), separate_instances (True: the instances are separate problems,
    so a fresh program is tested on its own task only; default False) and instructions,
    a list of (name, function, pops, pushes, help): function(x) gets an oops.Exec, checks
    legality first (return x.halt("why")), then calls x.charge(cost) (False: return), then
    writes with x.set_ds, x.set_dp, x.set_cell (undone by the search as needed). Its `name`
    attribute, or `name`, is what experiments give as `domain = "..."`.

    Every call takes the GIL, so a Python domain searches far slower than a C++ one
    (docs/python.md gives the figure). It must be deterministic, as every domain: the same
    tape, the same answer. An exception it raises stops the run (the last checkpoint is kept)
    and is raised as oops.Error once the run returns.
    """
    obj = domain() if isinstance(domain, type) else domain
    n = name if name is not None else getattr(obj, "name", None)
    if not isinstance(n, str) or not n:
        raise Error("register_domain: give the domain a name (a `name` attribute or name=...)")
    _oops.register_domain(n, obj)


def domains() -> List[str]:
    """The names of the registered domains: the built-in ones, then those of register_domain."""
    return _oops.domain_names()


def options(domain: str) -> List[Dict[str, str]]:
    """The options of ``oops options DOMAIN``: one dict per option a [[tasks]] entry of the domain
    takes (name, kind: what it must be, default: as TOML writes it or "", doc)."""
    _require("options", "domain", domain, str, "a str")
    return _oops.domain_options(domain)

del annotations  # bound by the __future__ import; not part of the API
