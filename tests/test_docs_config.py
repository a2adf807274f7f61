"""The book's cross-reference checks, held in place (#26).

``_config.yml`` turns Sphinx's ``nitpicky`` on, so that the README's build (``-W``) fails on any
reference that resolves nowhere, and ignores only the words of numpydoc type phrases
(``nitpick_ignore_regex``, matched by Sphinx with ``re.fullmatch``). These tests fail if nitpicky is
switched off, or if an ignore pattern would swallow a name of the package: a wrong
``gravalign.X`` or a capitalised class name must still warn.
"""

from __future__ import annotations

import pathlib
import re
import sys

import pytest

yaml = pytest.importorskip("yaml")

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((ROOT / "_config.yml").read_text())["sphinx"]["config"]
IGNORED = [tuple(entry) for entry in CONFIG.get("nitpick_ignore_regex", [])]

# names of the package, spelled as docstrings spell them: never ignored
PACKAGE_NAMES = [
    "gravalign",
    "gravalign.kalman.covariance_run",
    "gravalign.kalman.FORMS",
    "gravalign.Experiment",
    "gravalign.Experiment.paper",
    "gravalign.lessons.kalman.SecondOrder",
    "gravalign.prior_limits",
    "Experiment",
    "Experiment.paper",
    "TurnStep",
    "KalmanResult",
    "DiscreteModel",
    "LiveExplorer",
    "PRIOR_RANGES",
    "Ka",
]
# words of type phrases and outside classes (no intersphinx offline): ignored
TYPE_WORDS = [
    "float",
    "array of shape (n,)",
    "array",
    "optional",
    "n",
    "3",
    "3-vector",
    "sequence of float",
    '{"sqrt"',
    '"joseph"}',
    "array_like",
    "ndarray",
    "numpy.ndarray",
    "concurrent.futures.Executor",
    "xarray.Dataset",
    "K",
    "K+1",
    "Executor",
    "True",
]


def _ignored(reftype: str, target: str) -> bool:
    return any(re.fullmatch(t, reftype) and re.fullmatch(p, target) for t, p in IGNORED)


def test_nitpicky_is_on():
    assert CONFIG.get("nitpicky") is True


def test_only_py_class_targets_are_ignored():
    assert IGNORED, "nitpick_ignore_regex is expected (the type phrases)"
    assert {t for t, _ in IGNORED} == {"py:class"}
    assert not CONFIG.get("nitpick_ignore"), "exact ignores: keep them out, or test them here"


@pytest.mark.parametrize("name", PACKAGE_NAMES)
def test_package_names_still_warn(name):
    for reftype in ("py:class", "py:func", "py:meth", "py:data", "py:mod", "py:obj"):
        assert not _ignored(reftype, name), (reftype, name)


@pytest.mark.parametrize("word", TYPE_WORDS)
def test_type_phrase_words_are_ignored(word):
    assert _ignored("py:class", word)
    assert not _ignored("py:func", word)


def test_reexported_constant_documented_from_its_home():
    """``gravalign.kalman.FORMS`` is documented from the ``#:`` comment in ``kalman/_forms.py``."""
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        import reexported_docs
    finally:
        sys.path.remove(str(ROOT / "book" / "_ext"))
    import gravalign.kalman

    docs = {}
    reexported_docs.add_home_comments(gravalign.kalman, docs, ["FORMS", "covariance_run", "NO_SUCH"])
    assert docs.get(("", "FORMS"))
    assert ("", "covariance_run") not in docs  # a function carries its own docstring
    assert list(docs) == [("", "FORMS")]
