"""Writing output safely: one path that every writer takes (figures, the command line's files,
the memo, studies, the instructor book).

Three rules, each a function here:

* **Check first** (:func:`check_output_dir`): a destination folder is refused -- one line naming
  it and the reason -- before any work: empty, with a NUL byte, too long, under a file, under a
  dangling link, not writable (tried), or inside a folder it must not touch (``forbid``).
* **Whole or absent** (:func:`atomic_write`): a file is written to a temporary sibling and
  renamed into place (``os.replace``, atomic on POSIX); if anything stops it -- an error, a full
  disk, Ctrl-C -- the temporary file is removed and the old file, if any, is left as it was.
* **Never delete what it did not create** (:func:`claim_dir`, :data:`MARKER`): a folder the
  program fills and may later replace carries a marker file it wrote; a non-empty folder
  without the marker is refused, never emptied.
"""

from __future__ import annotations

import os
import pathlib
import tempfile

__all__ = ["MARKER", "atomic_write", "atomic_write_bytes", "atomic_write_text", "check_output_dir", "claim_dir"]

MARKER = ".gravalign-output"  #: the file that says a folder's contents were written by gravalign


def check_output_dir(out, name: str = "out", forbid=(), file_names=()) -> pathlib.Path:
    """The output directory, refused with a one-line message if it cannot be written.

    Checked before any computation starts: the path is a non-empty string or path without NUL
    bytes, at most 4096 bytes long (``PATH_MAX``) with no name component over 255 bytes
    (``NAME_MAX``); no component is a dangling symbolic link; it exists as a directory (a
    symlink to one is followed) or can be created under its nearest existing ancestor, which
    is a writable directory (tried by creating and removing a probe directory); it lies inside
    none of ``forbid``; and none of ``file_names`` in it is taken by a directory.

    Parameters
    ----------
    out : str or path
        The folder.
    name : str
        Its name in the caller's interface, quoted by the messages.
    forbid : sequence of path
        Folders the output must not be, nor lie inside.
    file_names : sequence of str
        Files that will be written in it.

    Returns
    -------
    pathlib.Path
        ``out`` as given (the checks ran on its resolved form).

    Raises
    ------
    ValueError
        Naming ``name`` and the reason.
    """
    if not isinstance(out, (str, os.PathLike)):
        raise ValueError(f"{name} must be a directory path (str or path), got {type(out).__name__}")
    try:
        raw = os.fsencode(out)
    except (TypeError, UnicodeError) as exc:
        raise ValueError(f"{name} must be a directory path, got {out!r} ({exc})") from None
    if not raw.strip():
        raise ValueError(f"{name} must be a directory path, got {out!r}")
    if b"\0" in raw:
        raise ValueError(f"{name} must be a directory path without NUL bytes")
    path = pathlib.Path(os.fsdecode(raw))
    full = os.fsencode(str(path.absolute()))
    if len(full) > 4096:
        raise ValueError(f"{name} must be a path of at most 4096 bytes, got {len(full)} bytes")
    for part in path.parts:
        if len(os.fsencode(part)) > 255:
            raise ValueError(
                f"{name}: a name component is {len(os.fsencode(part))} bytes long, at most 255 are "
                f"allowed ({part[:20]}...)"
            )
    probe = path.absolute()
    existing = None
    for p in [probe, *probe.parents]:  # deepest first
        if os.path.lexists(p):
            if not p.exists():
                raise ValueError(f"{name}: {str(p)!r} is a symbolic link to {os.readlink(p)!r}, which does not exist")
            existing = p
            break
    if existing == probe and not existing.is_dir():
        raise ValueError(f"{name} must be a directory; {str(path)!r} exists and is not one")
    if existing is None or not existing.is_dir():
        raise ValueError(f"{name}: {str(existing)!r} is not a directory")
    resolved = probe.resolve()
    for f in forbid:
        f = pathlib.Path(f).resolve()
        if resolved == f or f in resolved.parents:
            raise ValueError(f"{name} must not be {f} nor lie inside it, got {path}")
    # permissions alone do not tell (root, read-only or virtual file systems): try it, leave nothing
    try:
        tmp = tempfile.mkdtemp(prefix=".gravalign-probe-", dir=existing)
        try:
            with open(os.path.join(tmp, "probe"), "wb") as fh:
                fh.write(b"x")
        finally:
            try:
                os.unlink(os.path.join(tmp, "probe"))
            except OSError:
                pass
            os.rmdir(tmp)
    except OSError as exc:
        raise ValueError(f"{name}: cannot write into {str(existing)!r} ({exc.strerror or exc})") from None
    for fn in file_names:
        f = probe / fn
        if os.path.lexists(f) and (f.is_dir() or not f.exists()):
            raise ValueError(
                f"{name}: {str(f)!r} is in the way (a directory or a dangling link, not a file that can be replaced)"
            )
    return path


def _umask() -> int:
    """The process's umask (read by setting it and back: the one way POSIX offers)."""
    m = os.umask(0o022)
    os.umask(m)
    return m


def atomic_write(path, write, mode: str = "wb"):
    """Write ``path`` whole or not at all: ``write(fh)`` fills a temporary sibling, which is then
    renamed into place; on any exception (Ctrl-C included) the sibling is removed and re-raised.
    The file's mode is 0666 less the umask, as a plain ``open`` makes it (0644 under umask 022).

    Parameters
    ----------
    path : str or path
        The file.
    write : callable
        ``write(fh)`` with an open file of ``mode``.
    mode : {"wb", "w"}
        Binary or text.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = pathlib.Path(path)
    if mode not in ("wb", "w"):
        raise ValueError(f"mode must be 'wb' or 'w', got {mode!r}")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name[:40]}.", suffix=".part", dir=path.parent)
    try:
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8"})) as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600: the user's umask decides, as open() would
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path


def atomic_write_bytes(path, data: bytes) -> pathlib.Path:
    """:func:`atomic_write` of ``data``."""
    return atomic_write(path, lambda fh: fh.write(data), "wb")


def atomic_write_text(path, text: str) -> pathlib.Path:
    """:func:`atomic_write` of ``text`` (UTF-8)."""
    return atomic_write(path, lambda fh: fh.write(text), "w")


def claim_dir(path, name: str = "out") -> pathlib.Path:
    """Create ``path`` (or take it, if empty or marked by :data:`MARKER`) as a folder this program
    owns, and mark it; a non-empty folder without the marker is refused, never emptied.

    Parameters
    ----------
    path : str or path
        The folder.
    name : str
        Its name in the caller's interface.

    Returns
    -------
    pathlib.Path
        The folder (marked).
    """
    path = pathlib.Path(path)
    if path.exists():
        if not path.is_dir():
            raise ValueError(f"{name} must be a folder, but {path} is a file")
        if not (path / MARKER).is_file() and any(path.iterdir()):
            raise ValueError(
                f"{name}: {path} holds files this program did not write; it is left as it is "
                f"(give an empty or new folder)"
            )
    try:
        path.mkdir(parents=True, exist_ok=True)
        if not (path / MARKER).is_file():
            atomic_write_text(path / MARKER, "written by gravalign; its next run may replace this folder's files\n")
    except OSError as exc:
        raise ValueError(f"{name}: {path} cannot be written ({exc.strerror or exc})") from None
    return path
