"""A task domain written in Python (oops.register_domain; docs/python.md)."""

import os

import pytest

import oops
from summaries import comparable


class Affine:
    """n -> 2n + 1: the input n on ds; solved when the top of ds is 2n + 1 (costs one unit)."""

    name = "affine"

    def check_instance(self, n):
        if not 1 <= n <= 1000:
            raise ValueError(f"n = {n} is not in 1..1000")

    def init(self, tape, n):
        tape.push(n)

    def solved(self, tape):
        return tape.dp >= 1 and tape.ds(tape.dp) == 2 * tape.n + 1

    def results(self, tape):
        return {"top": tape.ds(tape.dp) if tape.dp else None}


class Faulty:
    """Solves nothing, and raises once a program has pushed three values."""

    name = "faulty"

    def init(self, tape, n):
        tape.push(n)

    def solved(self, tape):
        if tape.dp >= 3:
            raise ZeroDivisionError("three values")
        return False


oops.register_domain(Affine)
oops.register_domain(Faulty())

LANGUAGE = """
[language]
instructions = ["c1", "c2", "inc", "dec", "add", "sub", "mul", "by2", "del", "ex"]
"""


def experiment(domain, first=1, last=4):
    return oops.Experiment.from_toml(
        f'name = "py-{domain}"\ndescription = "a domain written in Python"\n{LANGUAGE}\n'
        f'[[tasks]]\ndomain = "{domain}"\ninstances = [{first}, {last}]\n', f"{domain}.toml")


def test_the_search_solves_a_python_domains_tasks(tmp_path):
    assert "affine" in oops.domains() and oops.domains()[:3] == ["symmetry", "hanoi", "snake"]
    x = experiment("affine")
    r = oops.run(x, out=tmp_path / "one")
    assert [t["solved"] for t in r.tasks] == [True] * 4
    # each task's results come from results(): the top of ds is 2n + 1
    assert [t["top"] for t in r.tasks] == [2 * t["instance"] + 1 for t in r.tasks]
    # the last solution, run again without search, solves its instance as the search said
    last = r.tasks[-1]
    o = oops.exec(x, last["program"], instance=last["instance"])
    assert o["outcome"] == "solved" and o["top"] == 2 * last["instance"] + 1
    # deterministic, with the GIL taken by every worker thread too
    again = oops.run(x, out=tmp_path / "two", threads=2)
    assert comparable(again.summary) == comparable(r.summary)


def test_its_instances_and_errors_are_checked():
    with pytest.raises(oops.Error, match=r"affine: instance n = 0: .*not in 1\.\.1000"):
        experiment("affine", first=0)
    with pytest.raises(oops.Error, match="already"):
        oops.register_domain(Affine)
    with pytest.raises(oops.Error, match="no solved"):
        oops.register_domain(type("NoGoal", (), {"name": "nogoal", "init": lambda s, t, n: None}))
    with pytest.raises(oops.Error, match="name"):
        oops.register_domain(type("Anonymous", (), {"init": None, "solved": None}))


def test_an_exception_in_the_domain_stops_the_run_and_is_raised(tmp_path):
    with pytest.raises(oops.Error, match=r"domain faulty: solved: ZeroDivisionError: three values"):
        oops.run(experiment("faulty"), out=tmp_path / "f")
    run = oops.load(tmp_path / "f")
    assert not run.finished and os.path.exists(tmp_path / "f" / "checkpoint.json")
    # the failure is not kept for the next call
    assert oops.exec(experiment("affine"), "c2 mul inc", instance=3)["outcome"] == "solved"
    with pytest.raises(oops.Error, match="three values"):
        oops.exec(experiment("faulty"), "c1 c1 c1")


def test_a_tape_view_is_only_valid_during_its_call():
    kept = []

    class Keeper:
        name = "keeper"

        def init(self, tape, n):
            kept.append(tape)
            tape.push(n)

        def solved(self, tape):
            with pytest.raises(oops.Error, match="only init"):
                tape.push(1)
            with pytest.raises(oops.Error, match="not in 1..dp"):
                tape.ds(tape.dp + 1)
            return True

    oops.register_domain(Keeper)
    assert oops.exec(experiment("keeper"), "c1", instance=1)["outcome"] == "solved"
    with pytest.raises(oops.Error, match="after the call"):
        kept[0].dp


class ExampleFamily:
    """A problem of the examples domain in Python: task 1, one tape per training example (tape k
    has input k on ds), then the held-out ones; solved(tape) is the problem's own (exact_stack:
    one entry read, one unit, as the C++ test charges), a function's, tested where the program
    ends (goal_at = "end", as the examples domain's)."""

    inputs = []
    training = 0
    goal_at = "end"
    separate_instances = True

    def check_instance(self, n):
        if n != 1:
            raise ValueError(f"n = {n} is no problem (there is one)")

    def tapes(self, n):
        return list(range(1, self.training + 1))

    def held_out(self, n):
        return list(range(self.training + 1, len(self.inputs) + 1))

    def init(self, tape, k):
        tape.push(self.inputs[k - 1])


class Triangle(ExampleFamily):
    """experiments/examples-triangle.toml in Python."""

    name = "triangle8"
    inputs = [1, 2, 3, 4, 5, 6, 10, 20]
    training = 8

    def solved(self, tape):
        m = self.inputs[tape.n - 1]
        return tape.dp == 1 and tape.ds(1) == m * (m + 1) // 2


def test_a_python_domain_searches_as_the_same_domain_in_cpp(tmp_path):
    oops.register_domain(Triangle)
    text = oops.Experiment("examples-triangle").text
    head = text[:text.index("[[tasks]]")]
    py = oops.Experiment.from_toml(
        head + '[[tasks]]\ndomain = "triangle8"\ninstances = [1, 1]\n', "triangle8.toml")
    a = oops.run(py, out=tmp_path / "py").tasks
    b = oops.run("examples-triangle", out=tmp_path / "cpp").tasks
    keys = ["T", "search", "program", "tests", "try_calls", "instructions", "time_units"]
    assert [[t[k] for k in keys] for t in a] == [[t[k] for k in keys] for t in b]
    assert a[-1]["program"] == "up inc mul c2 div"


def twice(x):
    """( v -- 2v ), as the built-in by2: legality first, then the charge, then the logged write."""
    if x.dp < 1:
        return x.halt("ds is empty")
    v = x.ds(x.dp)
    if not -(2**62) <= v < 2**62:
        return x.halt("overflow")
    if not x.charge(1):
        return
    x.set_ds(x.dp, 2 * v)


class AffineWithTwice(ExampleFamily):
    """experiments/examples-affine.toml in Python, with its own instruction `twice` in place of
    by2."""

    name = "affine8twice"
    inputs = [1, 2, 3, 4, 5, 10, 0, -4, 100, -50]  # eight to learn from, two held out
    training = 8
    instructions = [("twice", twice, 1, 1, "( v -- 2v ) doubles the top of ds")]

    def solved(self, tape):
        return tape.dp == 1 and tape.ds(1) == 2 * self.inputs[tape.n - 1] + 1


def test_a_python_domains_instruction_is_searched_and_undone_as_a_builtin_one(tmp_path):
    oops.register_domain(AffineWithTwice)
    text = oops.Experiment("examples-affine").text
    head = text[:text.index("[[tasks]]")].replace('"by2"', '"twice"')
    py = oops.Experiment.from_toml(
        head + '[[tasks]]\ndomain = "affine8twice"\ninstances = [1, 1]\n', "twice.toml")
    assert "twice" in [r["name"] for r in oops.instructions(py)]
    a = oops.run(py, out=tmp_path / "py").tasks
    b = oops.run("examples-affine", out=tmp_path / "cpp").tasks
    keys = ["T", "search", "tests", "try_calls", "instructions", "time_units"]
    assert [[t[k] for k in keys] for t in a] == [[t[k] for k in keys] for t in b]
    assert [t["program"] for t in a] == [t["program"].replace("by2", "twice") for t in b]
    assert a[-1]["program"] == "twice inc"
    assert a[-1]["held_out"] == b[-1]["held_out"] == {"passed": 2, "total": 2}
    assert a[-1]["tapes"] == 8
    # illegal use halts the prefix with the instruction's reason
    o = oops.exec(py, "del twice", instance=1)
    assert o["outcome"] == "not solved" and o["training"] == {"passed": 0, "total": 8}
    assert o["tapes"][0]["outcome"] == "halted" and o["tapes"][0]["reason"] == "ds is empty"
    o = oops.exec(py, "twice inc", instance=1)
    assert o["outcome"] == "solved" and o["held_out"] == {"passed": 2, "total": 2}


def test_a_python_instruction_that_breaks_the_contract_is_an_error():
    def write_first(x):
        x.set_ds(x.dp, 0)

    class Careless:
        name = "careless"
        instructions = [("wrfirst", write_first, 1, 1, "writes before charging")]

        def init(self, tape, n):
            tape.push(n)

        def solved(self, tape):
            return False

    oops.register_domain(Careless)
    x = oops.Experiment.from_toml(
        'name = "c"\ndescription = "c"\n[language]\ninstructions = ["c1", "wrfirst"]\n'
        '[[tasks]]\ndomain = "careless"\ninstances = [1, 2]\n', "c.toml")
    with pytest.raises(oops.Error, match="domain careless: instruction: .*a write before x.charge"):
        oops.exec(x, "wrfirst", instance=1)


def test_a_goal_test_that_returns_no_bool_is_an_error(tmp_path):
    class Forgetful:
        """solved() forgets its return: None, which must not read as False (an endless search)."""
        name = "forgetful"

        def init(self, tape, n):
            tape.push(n)

        def solved(self, tape):
            tape.dp >= 1 and tape.ds(tape.dp) == 2 * tape.n + 1

    oops.register_domain(Forgetful)
    with pytest.raises(oops.Error, match=r"solved must return True or False.*not NoneType"):
        oops.run(experiment("forgetful"), out=tmp_path / "n", tasks=1)


def test_domain_names_are_one_printable_word():
    for bad in ["a\x00b", "two\nlines", "tab\there", "esc\x1b[31m", "with space", 'q"uote', ""]:
        with pytest.raises(oops.Error, match="name"):
            oops.register_domain(type("Bad", (), {"name": bad, "init": lambda s, t, n: None,
                                                  "solved": lambda s, t: False}))
    assert not any("\n" in d or "\x00" in d for d in oops.domains())


def test_a_domain_says_when_its_goal_is_tested():
    class Bad:
        name = "badgoal"
        goal_at = "sometimes"

        def init(self, tape, n):
            tape.push(n)

        def solved(self, tape):
            return False

    with pytest.raises(oops.Error, match="goal_at must be"):
        oops.register_domain(Bad)

    class PassesThrough:
        """n -> n + 2 as a state goal or as a function: inc inc inc passes n + 2 on its way."""

        def init(self, tape, n):
            tape.push(n)

        def solved(self, tape):
            return tape.dp >= 1 and tape.ds(tape.dp) == tape.n + 2

    state = type("StateGoal", (PassesThrough,), {"name": "state_goal"})
    function = type("FunctionGoal", (PassesThrough,), {"name": "function_goal", "goal_at": "end"})
    oops.register_domain(state)
    oops.register_domain(function)
    assert oops.exec(experiment("state_goal"), "inc inc inc", instance=1)["outcome"] == "solved"
    assert oops.exec(experiment("function_goal"), "inc inc inc", instance=1)["outcome"] != "solved"
    assert oops.exec(experiment("function_goal"), "inc inc", instance=1)["outcome"] == "solved"
