"""The book's exercises: every solution cell gives an answer that ``check`` accepts, a value just
outside the tolerance is refused with the hint, a value of the wrong type or shape gets a clear
message; where cheap, the expected value is confirmed by an independent means.

The solution cells are read from the chapters (the code cells between ``{solution-start}`` and
``{solution-end}``) and run here with the chapters' imports, so a test failure names the
chapter's solution, without building the book.
"""

import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

import gravalign as ga
import gravalign.lessons
from gravalign.lessons import exercises as E

ROOT = pathlib.Path(__file__).resolve().parents[1]
PREAMBLE = "import gravalign as ga\n"  # the chapters' one import line: a solution needs nothing else


def _solution_cells(chapter):
    import jupytext

    nb = jupytext.read(ROOT / "book" / f"{chapter}.md")
    inside, cells = False, []
    for c in nb.cells:
        if c.cell_type == "markdown" and "{solution-start}" in c.source:
            inside = True
        elif c.cell_type == "markdown" and "{solution-end}" in c.source:
            inside = False
        elif inside and c.cell_type == "code":
            cells.append(c.source)
    return cells


@pytest.fixture(scope="module")
def solution_answers():
    """{exercise id: the answer the book's solution passes to check}, by running the solutions."""
    seen = {}
    real = gravalign.lessons.check

    def recording(exercise_id, answer, strict=None):
        seen.setdefault(exercise_id, []).append(answer)
        return real(exercise_id, answer, strict=True)  # a wrong solution fails here

    gravalign.lessons.check = recording
    try:
        for chapter in sorted({e.chapter for e in E.EXERCISES.values()}):
            ns = {}
            exec(PREAMBLE, ns)  # noqa: S102  (the chapters' own code)
            for src in _solution_cells(chapter):
                exec(compile(src, f"book/{chapter}.md (solution)", "exec"), ns)  # noqa: S102
    finally:
        gravalign.lessons.check = real
    return seen


def test_every_exercise_has_a_solution_in_its_chapter(solution_answers):
    assert set(solution_answers) == set(E.EXERCISES)
    for ex in E.EXERCISES.values():
        text = (ROOT / "book" / f"{ex.chapter}.md").read_text(encoding="utf-8")
        assert f'check("{ex.id}"' in text, ex.id


@pytest.mark.parametrize("exercise_id", list(E.EXERCISES))
def test_solution_answer_accepted(solution_answers, exercise_id):
    for answer in solution_answers[exercise_id]:
        v = E.check(exercise_id, answer, strict=False)
        assert v.right, v.message
        assert "right" in v.message


def _just_outside(ex):
    want = E.expected(ex.id)
    if ex.kind == "integer":
        return [want + 1, want - 1]
    if ex.kind == "relative":
        return [want * (1 + 1.5 * ex.tolerance), want * (1 - 1.5 * ex.tolerance)]
    if ex.kind == "digits":
        return [want + 1.5 * ex.tolerance, want - 1.5 * ex.tolerance]
    if ex.kind == "choice":
        return [o for o in ex.options if o != want]
    return [-want, want + sp.Symbol("R"), 2 * want]


@pytest.mark.parametrize("exercise_id", list(E.EXERCISES))
def test_value_just_outside_refused_with_hint(exercise_id):
    ex = E.exercise(exercise_id)
    for bad in _just_outside(ex):
        v = E.check(exercise_id, bad, strict=False)
        assert not v.right, (bad, v.message)
        assert ex.hint in v.message
        with pytest.raises(E.ExerciseError):
            E.check(exercise_id, bad, strict=True)


@pytest.mark.parametrize("exercise_id", [i for i, e in E.EXERCISES.items() if e.kind in ("relative", "digits")])
def test_value_just_inside_accepted(exercise_id):
    ex = E.exercise(exercise_id)
    want = E.expected(exercise_id)
    inside = want * (1 + 0.5 * ex.tolerance) if ex.kind == "relative" else want - 0.5 * ex.tolerance
    assert E.check(exercise_id, inside, strict=False).right


@pytest.mark.parametrize("exercise_id", list(E.EXERCISES))
def test_wrong_type_or_shape_clear_message(exercise_id):
    ex = E.exercise(exercise_id)
    wrongs = [None, {"a": 1}, True, np.zeros((2, 2))]
    if ex.kind in ("integer", "relative", "digits"):
        wrongs += ["twelve", [1.0, 2.0]]
    for w in wrongs:
        v = E.check(exercise_id, w, strict=False)
        assert not v.right
        assert v.message.startswith(f"{exercise_id}: ")
        assert (
            "expected" in v.message
            or "not one of the options" in v.message
            or "not an expression" in v.message
            or (w is None and "no answer yet" in v.message)
        ), v.message
        assert "Traceback" not in v.message


def test_numeric_answers_in_other_forms():
    want = E.expected("kalman-1")
    assert E.check("kalman-1", np.float32(want), strict=False).right
    assert E.check("kalman-1", np.array([want]), strict=False).right
    assert E.check("observability-1", np.int64(18), strict=False).right
    assert E.check("observability-1", 18.0, strict=False).right
    assert not E.check("observability-1", 18.5, strict=False).right
    assert "whole number" in E.check("observability-1", 18.5, strict=False).message
    assert not E.check("kalman-1", float("nan"), strict=False).right
    # a unit mix-up (m/s^2 instead of mGal) is named
    assert "m/s^2" in E.check("kalman-1", want * 1e-5, strict=False).message


def test_unknown_id_lists_the_known_ones():
    v = E.check("observability-99", 18, strict=False)
    assert not v.right
    for known in E.EXERCISES:
        assert known in v.message
    assert not E.check(42, 18, strict=False).right
    with pytest.raises(ValueError, match="known ones"):
        E.exercise("nope")


def test_strict_default_follows_the_book_build(monkeypatch):
    monkeypatch.setenv("GRAVALIGN_STATIC_BOOK", "1")
    with pytest.raises(E.ExerciseError, match="off by"):
        E.check("observability-1", 17)
    monkeypatch.delenv("GRAVALIGN_STATIC_BOOK")
    assert not E.check("observability-1", 17)


def test_solve_cached_per_process(monkeypatch):
    E.expected("model-1")
    calls = []
    ex = E.EXERCISES["model-1"]
    monkeypatch.setitem(E.EXERCISES, "model-1", E.Exercise(**{**ex.__dict__, "solve": lambda **k: calls.append(1)}))
    E.expected("model-1")
    assert calls == []


def test_symbolic_answers():
    R, w1, w2 = sp.symbols("R w1 w2")  # the reader's own symbols, no assumptions
    assert E.check("derivation-1", R * w2, strict=False).right
    assert E.check("derivation-1", "w2*R", strict=False).right
    v = E.check("derivation-1", -R * w2, strict=False)
    assert not v.right and "sign" in v.message
    assert "do not occur" in E.check("derivation-1", R * w1 + sp.Symbol("zz"), strict=False).message
    assert not E.check("derivation-1", "R*(", strict=False).right


# ------------------------------------------------------------------ independent expected values


def test_observability_ranks_exact():
    from gravalign.observability import exact_rank

    assert exact_rank(ga.Experiment.paper(latitude=0.0)).rank == E.expected("observability-1")
    assert exact_rank(ga.Experiment.paper(latitude=90.0, dims=2)).rank == E.expected("observability-2")


def test_derived_model_loses_g1_physically():
    """The rotation about the Earth's axis (observability chapter) has g = ((w x p) x beta) along east only."""
    exp = ga.Experiment.paper(latitude=45.0)
    u, phi, R = exp.site.earth_rate, math.radians(45.0), exp.site.radius
    w = np.array([0.0, u * math.cos(phi), u * math.sin(phi)])
    p = np.cross(w, [0.0, 0.0, R])
    g = np.cross(np.cross(w, p), w / u)
    lost = [f"g{i + 1}" for i in range(3) if abs(g[i]) > 1e-12 * np.abs(g).max()]
    assert ",".join(lost) == E.expected("observability-3")


def test_phi_entry_closed_form():
    """A constant force on a free point: dq = g h^2 / 2; the Earth's rotation changes it by O((u h)^2)."""
    h = E.EXERCISES["model-2"].parameters["h"]
    assert abs(E.expected("model-2") / (h * h / 2) - 1) < 1e-4


def test_derivation_term_closed_form():
    """beta x (w x q), q = (0, 0, R): second component b3 w2 R - b1 * 0."""
    from gravalign.derivation import symbols

    S = symbols()
    assert sp.simplify(E.expected("derivation-1") - S["R"] * S["w"][1]) == 0


def test_lg_mu_inside_certified_enclosure():
    from gravalign.conditioning import mu_enclosure

    for eid in ("conditioning-1", "conditioning-2"):
        p = E.EXERCISES[eid].parameters
        lo, hi = mu_enclosure(
            ga.Experiment.paper(latitude=p["latitude"]), p["N"], h=p["h"], dps=p["dps"], normalised=p["normalised"]
        )
        lg = E.expected(eid)
        assert math.log10(float(lo)) - 1e-9 <= lg <= math.log10(float(hi)) + 1e-9


@pytest.mark.parametrize("exercise_id", ["kalman-1", "kalman-2", "kalman-3"])
def test_sigma_g_joseph_form(exercise_id):
    """The 50-digit covariance filter (another algorithm at higher precision) gives the same sigma(g)
    (the Joseph form breaks down in float64 with the better accelerometers)."""
    p = E.EXERCISES[exercise_id].parameters
    exp = ga.Experiment.paper(sig_f=p["sig_f"], sig_v=p["sig_v"])
    dm = ga.discrete_model(exp)
    run = ga.kalman.covariance_run(
        dm, ga.Prior().covariance(exp, dm.state_names), int(round(p["hours"] * 3600 / exp.h)), form="mp50"
    )
    s = run.sigma[-1, list(dm.state_names).index(f"g{p['component']}")] / 1e-5
    assert s == pytest.approx(E.expected(exercise_id), rel=1e-3)


def test_real_ins_1_is_decided_by_the_data():
    """real_ins-1 (issue #22): the Joseph form (another algorithm) gives the same sigma, and that sigma
    is not the prior's echo (the prior x10 leaves it) -- unlike GNSS alone."""
    from gravalign.case import Case

    p = E.EXERCISES["real_ins-1"].parameters
    case = Case(variant=p["variant"], rotation=p["rotation"], aids=(p["aid"],), hours=p["hours"], form="joseph")
    done = case.run()
    assert max(done.sigma_g[:2]) / 1e-5 == pytest.approx(E.expected("real_ins-1"), rel=1e-6)
    marks = case.replace(form="sqrt").prior_marks()
    assert not marks["g1"] and not marks["g2"]
    assert Case(variant=p["variant"], hours=p["hours"]).prior_marks()["g1"]  # GNSS alone: the echo


def test_model_rank_R_from_singular_values():
    """R = E diag(sigma_q^2) E^T: its rank is the number of singular values of E above round-off."""
    m = ga.continuous_model(ga.Experiment.paper(latitude=30.0, dims=2))
    s = np.linalg.svd(np.asarray(m.R, float), compute_uv=False)
    assert int(np.sum(s > s[0] * 1e-12)) == E.expected("model-1")


# ------------------------------------------------------------------ the instructor build

MINI_CONF = """
import sys
sys.path.insert(0, {ext!r})
extensions = ["myst_nb", "sphinx_exercise", "sphinx_togglebutton", "instructor", "exercise_numbers",
              "notebook_download"]
nb_execution_mode = "off"
myst_enable_extensions = ["colon_fence", "dollarmath", "amsmath"]
math_numfig = False
exclude_patterns = ["_b", "jupyter_execute"]
"""

MINI_PAGE = """---
jupytext:
  text_representation:
    extension: .md
    format_name: myst
kernelspec:
  display_name: Python 3
  language: python
  name: python3
---
# Mini

$$
x = 1
$$ (eq-mini)

See {eq}`eq-mini`.

:::{exercise}
:label: ex-mini-1

Compute the thing.
:::

+++

:::{solution-start} ex-mini-1
:class: dropdown
:::

```{code-cell} ipython3
answer_of_the_solution = 41 + 1
```

:::{solution-end}
:::

+++

```{figure} data:image/gif;base64,R0lGODlhAQABAAAAACw=
:name: fig-mini

A caption.
```
"""


def _mini_build(tmp_path, instructor):
    (tmp_path / "conf.py").write_text(MINI_CONF.format(ext=str(ROOT / "book" / "_ext")))
    (tmp_path / "index.md").write_text(MINI_PAGE)
    env = {**os.environ, "GRAVALIGN_INSTRUCTOR": "1" if instructor else "0"}
    subprocess.run(
        [sys.executable, "-m", "sphinx", "-q", "-b", "html", str(tmp_path), str(tmp_path / "_b")],
        check=True,
        env=env,
        capture_output=True,
    )
    return ((tmp_path / "_b" / "index.html").read_text(), (tmp_path / "_b" / "_sources" / "index.ipynb").read_text())


def test_instructor_switch(tmp_path):
    html, nb = _mini_build(tmp_path, instructor=False)
    # the page keeps its collapsed solution; its notebook is the practice one: no solution in it
    assert "Exercise 1" in html and "answer_of_the_solution" in html and "answer_of_the_solution" not in nb
    assert 'class="solution dropdown' in html
    assert "Fig. 1" not in html  # only exercises are numbered
    html, nb = _mini_build(tmp_path, instructor=True)  # same output directory: the switch rewrites
    assert "Exercise 1" in html
    assert "answer_of_the_solution" not in html and "answer_of_the_solution" not in nb
    assert 'class="solution' not in html


def test_instructor_env_value_checked(monkeypatch):
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    import instructor

    monkeypatch.setenv("GRAVALIGN_INSTRUCTOR", "maybe")
    with pytest.raises(ValueError, match="GRAVALIGN_INSTRUCTOR"):
        instructor.instructor_mode()
    monkeypatch.setenv("GRAVALIGN_INSTRUCTOR", "1")
    assert instructor.instructor_mode()


MISTAKES = [(eid, m.name) for eid, ex in E.EXERCISES.items() for m in ex.mistakes]


@pytest.mark.parametrize("exercise_id,name", MISTAKES)
def test_every_recorded_mistake_is_caught_with_its_hint(exercise_id, name):
    """Each mistake students make (wrong component, steps for hours, variance for sigma, a unit slip,
    the wrong grade) gives a value outside the tolerance, and check() names it."""
    ex = E.EXERCISES[exercise_id]
    m = next(m for m in ex.mistakes if m.name == name)
    value = E.mistake_value(exercise_id, name)
    want = float(E.expected(exercise_id))
    assert abs(value - want) > 2 * ex.tolerance * abs(want), f"{name} lands within the tolerance: {value} vs {want}"
    v = E.check(exercise_id, value, strict=False)
    assert not v.right and m.hint in v.message, v.message


def test_unit_hint_only_for_a_unit_ratio():
    want = E.expected("kalman-1")
    for wrong in (want * 1.3, want * 7.0, want / 3.0):  # no unit explains these ratios
        msg = E.check("kalman-1", wrong, strict=False).message
        assert "the question asks mGal" not in msg and "1e5 times" not in msg, msg
    assert "the question asks mGal" in E.check("kalman-1", want * 1e-5, strict=False).message


def test_lg_mu_given_as_mu_is_named_readably():
    want = E.expected("conditioning-1")
    msg = E.check("conditioning-1", 10**want, strict=False).message
    assert "mu itself" in msg and "e+" in msg and len(msg) < 200


def test_no_answer_yet():
    v = E.check("kalman-1", None, strict=False)
    assert not v.right and "no answer yet" in v.message


def test_instructor_build_replaces_only_its_own(tmp_path, monkeypatch):
    """build_beside swaps in a new build only over a _build it wrote (its marker), checked again
    after the build: one that lost the marker meanwhile is left as it is (the build is faked)."""
    import types

    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    import instructor

    root = tmp_path / "root"
    for c in (*instructor.CACHES, "html"):
        (root / "_build" / c).mkdir(parents=True)

    def fake(cmd, **kw):
        html = pathlib.Path(cmd[cmd.index("--path-output") + 1]) / "_build" / "html"
        html.mkdir(parents=True, exist_ok=True)
        (html / "index.html").write_text("new")
        return types.SimpleNamespace(returncode=0, stdout="", stderr="")

    monkeypatch.setattr(instructor.subprocess, "run", fake)
    out = tmp_path / "out"
    instructor.build_beside(root, out)
    (out / "_build" / "html" / "index.html").write_text("old")
    assert instructor.build_beside(root, out) == out / "_build" / "html"
    assert (out / "_build" / "html" / "index.html").read_text() == "new"
    assert [p.name for p in out.iterdir()] == ["_build"]  # no stage or old build left behind

    def taken(cmd, **kw):
        (out / "_build" / instructor.MARKER).unlink()
        (out / "_build" / "user.txt").write_text("mine")
        return fake(cmd, **kw)

    monkeypatch.setattr(instructor.subprocess, "run", taken)
    with pytest.raises(ValueError, match="changed during the build"):
        instructor.build_beside(root, out)
    assert (out / "_build" / "user.txt").read_text() == "mine"
    assert [p.name for p in out.iterdir()] == ["_build"]
