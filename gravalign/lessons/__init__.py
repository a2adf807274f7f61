"""The chapters' plumbing (as Labbe's book keeps it in ``kf_book/*_internal.py``): one module
per chapter with the studies its cells call, each returning a :class:`~gravalign.lessons.table.Table`
or a frozen dataclass, so that a chapter cell is one call and the numbers have one source.

Modules: ``table`` (the Markdown table every chapter shows), ``derivation``, ``observability``,
``conditioning``, ``kalman``, ``report``, ``exercises`` (the exercises and :func:`check`),
``answers`` (an answer string parsed from a whitelisted syntax tree, never evaluated), ``practice``
(the notebook a student works in: exercises without solutions, answer and check cells).
"""

import importlib as _importlib

from gravalign.lessons.exercises import check as _check

_MODULES = (
    "table",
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
