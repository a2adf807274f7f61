"""Where the book's build time goes: execute every chapter cell by cell and print the times.

Run on demand: ``python bench/book_timing.py [chapter ...] [--live]``.  Prints per-chapter
totals and the ten heaviest cells (the issue's budget: whole cold build <= 5 min, heaviest
cell < 60 s).

Without ``--live`` the kernels run as the build's do (``GRAVALIGN_STATIC_BOOK=1``: every
result computed, the heavy ones stored by :mod:`gravalign.lessons.memo`).  With ``--live``
they run as a reader's notebook does (stored results loaded): run once without, then with it,
to see where a live "Run All" spends its time (issue #17: <= 60 s per chapter).
"""

import argparse
import os
import pathlib
import time

import jupytext
import nbclient

from gravalign.lessons.toc import is_notebook, toc_files

ROOT = pathlib.Path(__file__).resolve().parents[1]


def notebook_chapters():
    """The chapters of _toc.yml that are notebooks (MyST with a kernelspec)."""
    return [ROOT / f"{f}.md" for f in toc_files(ROOT) if is_notebook(ROOT / f"{f}.md")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("chapters", nargs="*", help="chapter names, e.g. real_ins (default: all)")
    ap.add_argument("--live", action="store_true", help="as a reader's notebook: stored results loaded")
    ap.add_argument(
        "--cpu",
        action="store_true",
        help="also CPU seconds of each cell (the kernel and its worker processes): a figure a loaded machine keeps",
    )
    args = ap.parse_args(argv)
    paths = notebook_chapters()
    names = {p.stem for p in paths}
    unknown = sorted(set(args.chapters) - names)
    if unknown:
        ap.error(f"chapters must be among {', '.join(sorted(names))}; got {', '.join(unknown)}")
    if args.chapters:
        paths = [p for p in paths if p.stem in args.chapters]
    if args.live:
        os.environ.pop("GRAVALIGN_STATIC_BOOK", None)
    else:
        os.environ["GRAVALIGN_STATIC_BOOK"] = "1"  # the kernels inherit it, as the build's do
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as book/_ext/kernel_env.py and conftest.py
    cells = []
    total = total_cpu = 0.0
    for path in paths:
        nb = jupytext.read(path)
        client = nbclient.NotebookClient(
            nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
        )
        t_ch = time.perf_counter()
        cpu_ch = 0.0
        with client.setup_kernel():
            kernel = _kernel_process(client) if args.cpu else None
            for i, cell in enumerate(nb.cells):
                if cell.cell_type != "code":
                    continue
                t, c = time.perf_counter(), _cpu_seconds(kernel)
                client.execute_cell(cell, i)
                dt, dc = time.perf_counter() - t, _cpu_seconds(kernel) - c
                cpu_ch += dc
                cells.append((dt, path.stem, i, cell.source.splitlines()[0][:60] if cell.source else "", dc))
        ch = time.perf_counter() - t_ch
        total += ch
        total_cpu += cpu_ch
        print(f"{path.stem:15s} {ch:7.1f} s" + (f"  {cpu_ch:7.1f} s CPU" if args.cpu else ""))
    print(
        f"{'all chapters':15s} {total:7.1f} s"
        + (f"  {total_cpu:7.1f} s CPU" if args.cpu else "")
        + " (execution only; Sphinx adds ~15 s)"
    )
    print("heaviest cells:")
    for dt, stem, i, first, dc in sorted(cells, key=lambda c: c[4] if args.cpu else c[0], reverse=True)[:15]:
        print(f"  {dt:6.1f} s" + (f" {dc:6.1f} s CPU" if args.cpu else "") + f"  {stem}[{i}]  {first}")


def _kernel_process(client):
    """The kernel's process (psutil), or None where the provisioner does not say."""
    import psutil

    proc = getattr(getattr(client.km, "provisioner", None), "process", None)
    return psutil.Process(proc.pid) if proc is not None else None


def _cpu_seconds(kernel) -> float:
    """User + system CPU seconds of the kernel and of its live children (the shared pool's workers)."""
    if kernel is None:
        return 0.0
    total = 0.0
    for p in [kernel, *kernel.children(recursive=True)]:
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except Exception:  # a worker that ended between the listing and the reading
            continue
    return total


if __name__ == "__main__":
    main()
