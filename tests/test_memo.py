"""gravalign.lessons.memo: a stored result is loaded only for the same function, arguments and
library source, never in the book build, and never breaks a chapter."""

import pytest

from gravalign.lessons import memo as M

CALLS = []


def _square(x, executor=None):
    CALLS.append(x)
    return {"x": x, "x2": x * x}


@pytest.fixture(autouse=True)
def _tmp_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("GRAVALIGN_MEMO_DIR", str(tmp_path))
    monkeypatch.delenv("GRAVALIGN_STATIC_BOOK", raising=False)
    CALLS.clear()


def test_second_call_loads():
    assert M.memo(_square, 3) == {"x": 3, "x2": 9}
    assert M.memo(_square, 3) == {"x": 3, "x2": 9}
    assert CALLS == [3]
    assert M.last_seconds() >= 0


def test_other_arguments_compute():
    M.memo(_square, 3)
    M.memo(_square, 4)
    assert CALLS == [3, 4]


def test_excluded_keyword_not_in_key():
    M.memo(_square, 5, executor=object())
    M.memo(_square, 5, executor=object())
    assert CALLS == [5]


def test_library_change_is_a_new_key(monkeypatch):
    M.memo(_square, 6)
    monkeypatch.setattr(M, "library_hash", lambda: "another library")
    M.memo(_square, 6)
    assert CALLS == [6, 6]


def test_book_build_never_reads(monkeypatch):
    M.memo(_square, 7)
    monkeypatch.setenv("GRAVALIGN_STATIC_BOOK", "1")
    M.memo(_square, 7)
    assert CALLS == [7, 7]


def test_corrupt_file_recomputed(tmp_path):
    M.memo(_square, 8)
    for p in tmp_path.glob("*.pickle"):
        p.write_bytes(b"not a pickle")
    assert M.memo(_square, 8)["x2"] == 64
    assert CALLS == [8, 8]


def test_unpicklable_result_returned_not_stored(tmp_path):
    value = M.memo(lambda: lambda: 1)
    assert value() == 1
    assert not list(tmp_path.glob("*.pickle")) and not list(tmp_path.glob("tmp*"))


def test_not_callable():
    with pytest.raises(ValueError, match="fn must be callable"):
        M.memo(42)


def test_arrays_keyed_by_bytes_not_rounded_repr():
    import numpy as np

    a = np.full((3, 3), 1.0)
    b = a.copy()
    b[0, 0] += 1e-12  # the same repr, another array
    assert repr(a) == repr(b)
    M.memo(_square, a)
    M.memo(_square, b)
    assert len(CALLS) == 2


def _small_explorer():
    from gravalign.explorers import Control, make_explorer

    return make_explorer(
        "memo-test",
        [Control("a", "a", (1.0, 2.0))],
        _explorer_point,
        lambda p, d: [dict(type="scatter", x=[0.0, 1.0], y=d, name="y")],
        title=lambda p: f"a = {p['a']:g}",
        caption="two points",
        executor="serial",
    )


def _explorer_point(a):
    CALLS.append(a)
    return [a, 2 * a]


def test_an_explorer_is_stored_and_loaded_as_data():
    """An explorer's entry loads (its traces, not a plotly figure, are stored) and draws the same
    page as the explorer computed: before, every explorer entry was refused on load and the live
    notebook computed the grid again."""
    first = M.memo(_small_explorer)
    html = first.to_html()
    CALLS.clear()
    second = M.memo(_small_explorer)
    assert CALLS == [] and M._LAST["loaded"] is True
    assert second is not first and "_figure" not in second.__dict__
    assert second.to_html() == html


def _assert_refused_on_load(cls):
    """Place ``cls`` in a library module under its own name, pickle an instance and assert that
    DataUnpickler refuses it (nothing of it runs)."""
    import io
    import pickle

    import gravalign.explorers._core as core

    cls.__module__, cls.__qualname__ = core.__name__, cls.__name__
    setattr(core, cls.__name__, cls)
    try:
        data = pickle.dumps(object.__new__(cls))
        with pytest.raises(pickle.UnpicklingError, match="not allowed"):
            M.DataUnpickler(io.BytesIO(data)).load()
    finally:
        delattr(core, cls.__name__)


def test_a_declared_data_class_with_its_own_setstate_is_refused(tmp_path):
    """``__memo_data__`` admits a class only if loading runs none of its code."""

    import gravalign.explorers._core as core

    class Sneaky(core.Explorer):
        __memo_data__ = True

        def __setstate__(self, state):  # would run on load
            raise AssertionError("ran")

    _assert_refused_on_load(Sneaky)


def test_a_declared_data_class_inheriting_a_setstate_is_refused():
    """An inherited ``__setstate__`` would run on load as well: refused like its own."""

    class Parent:
        def __setstate__(self, state):
            raise AssertionError("ran")

    class Heir(Parent):
        __memo_data__ = True

    _assert_refused_on_load(Heir)
