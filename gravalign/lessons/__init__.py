"""The chapters' plumbing (as Labbe's book keeps it in ``kf_book/*_internal.py``): one module
per chapter that turns the library's studies into the chapter's tables (a
:class:`~gravalign.table.Table`), its glue and its exercises, so that a chapter cell is one call
and the numbers have one source.  A chapter imports only ``import gravalign as ga``, in its first
cell, and reaches its module as ``ga.lessons.<chapter>``.

The rule (CONTRIBUTING.md, "Where things go"): a study that a second caller reuses -- another chapter, a
test, another module of the library -- lives in its room (:mod:`gravalign.experiments`,
:mod:`gravalign.realins`, ...), never here; a chapter module keeps only the chapter's own
computations, the tables and the glue.

Modules: ``derivation``, ``observability``, ``conditioning``, ``kalman``, ``real_ins``, ``report``
(one a chapter), ``show`` (figures and values as the book shows them), ``toc`` (the chapters of the
table of contents), ``memo`` (heavy results stored by the build, loaded by a live notebook),
``exercises`` (the exercises and :func:`check`), ``answers`` (an answer string parsed from a
whitelisted syntax tree, never evaluated), ``practice`` (the notebook a student works in:
exercises without solutions, answer and check cells).
"""

import importlib as _importlib

from gravalign.lessons.exercises import check as _check

_MODULES = (
    "show",
    "toc",
    "derivation",
    "observability",
    "conditioning",
    "kalman",
    "real_ins",
    "report",
    "exercises",
    "answers",
    "practice",
    "memo",
)


def check(exercise_id, answer, strict=None):
    """Check an answer to one of the book's exercises (:func:`!gravalign.lessons.exercises.check`).

    Parameters
    ----------
    exercise_id : str
        The exercise's id, as the book prints it (e.g. ``"observability-1"``).
    answer : object
        Your answer, in the unit the question names.
    strict : bool, optional
        Raise on a wrong answer (the book's build does) instead of returning the verdict.

    Returns
    -------
    Verdict
        Right, or how far off and a hint.
    """
    return _check(exercise_id, answer, strict=strict)


def solution(exercise_id):
    """The book's solution of an exercise, shown when you ask for it; nothing of it is run
    (:func:`!gravalign.lessons.practice.solution`).

    Parameters
    ----------
    exercise_id : str
        E.g. ``"kalman-3"``.

    Returns
    -------
    IPython.display.Markdown
    """
    from gravalign.lessons.practice import solution as _solution

    return _solution(exercise_id)


def __getattr__(name: str):
    if name in _MODULES:
        return _importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'gravalign.lessons' has no attribute {name!r}")


__all__ = list(_MODULES) + ["check", "solution"]
