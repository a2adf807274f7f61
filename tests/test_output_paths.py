"""`figures --out` is resolved and checked before any work (issue #18)."""

import os
import pathlib

import pytest

from gravalign.cli import main
from gravalign.output import check_output_dir


@pytest.fixture
def no_work(monkeypatch):
    """Fail the test if write_figures gets past the path check and starts computing."""

    def boom(*a, **k):
        raise AssertionError("computation started before the output path was checked")

    import gravalign.conditioning as cond

    monkeypatch.setattr(cond, "condition_curve", boom)


def refused(capsys, out):
    rc = main(["figures", "--out", str(out), "--hours", "1", "--N", "5"])
    o, err = capsys.readouterr()
    assert rc == 2 and o == "" and err.startswith("error: out") and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    return err


def test_dangling_symlink_is_refused_before_any_work(capsys, tmp_path, no_work):
    link = tmp_path / "figs"
    os.symlink(tmp_path / "missing" / "dir", link)
    assert "symbolic link" in refused(capsys, link) and not (tmp_path / "missing").exists()
    # a dangling link further up the path too
    assert "symbolic link" in refused(capsys, link / "sub")


def test_overlong_names_are_refused(capsys, tmp_path, no_work):
    assert "255" in refused(capsys, tmp_path / ("x" * 300))
    assert "255" in refused(capsys, tmp_path / ("\u00e9" * 128))  # 128 characters, 256 bytes in UTF-8
    deep = tmp_path.joinpath(*(["d" * 200] * 25))  # every component fine, 5000+ bytes
    assert "4096" in refused(capsys, deep)


def test_a_file_in_the_way_and_unwritable_parents_are_refused(capsys, tmp_path, no_work):
    f = tmp_path / "a_file"
    f.write_text("x")
    assert "exists and is not one" in refused(capsys, f)
    assert "is not a directory" in refused(capsys, f / "sub")
    assert "cannot write into" in refused(capsys, "/proc/gravalign-x")
    d = tmp_path / "figs"
    (d / "fig1_conditioning.png").mkdir(parents=True)  # a directory where a figure goes
    assert "in the way" in refused(capsys, d)


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_read_only_directory_is_refused(capsys, tmp_path, no_work):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        assert "cannot write into" in refused(capsys, ro / "figs")
    finally:
        ro.chmod(0o700)


@pytest.mark.parametrize("out", [None, 3, b"", "", "   ", "a\0b", True])
def test_bad_types_are_value_errors_naming_out(out):
    with pytest.raises(ValueError, match="^out"):
        check_output_dir(out)


def test_good_paths_pass_and_leave_nothing(tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    link = tmp_path / "link"
    os.symlink(real, link)
    for out in (real, link, tmp_path / "new" / "deeper", str(tmp_path / "x"), "\u00e9" * 127):
        assert check_output_dir(out) == pathlib.Path(os.fsdecode(os.fsencode(out)))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]  # no probe left, nothing created
    assert list(real.iterdir()) == []


@pytest.mark.parametrize("umask,mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_files_honour_the_umask(tmp_path, umask, mode):
    import os

    from gravalign.output import atomic_write_text

    old = os.umask(umask)
    try:
        p = atomic_write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(old)
    assert (p.stat().st_mode & 0o777) == mode
