"""Redraw time of the live ipywidgets explorers (gravalign.explorers); the target is <= 1 s.

Run on demand: ``python bench/widgets_redraw.py``.  For each explorer, every control is set
to a few new values through :meth:`LiveExplorer.set` (the callback a reader's change runs:
the library's computation and the matplotlib figure), and the figure is rendered to PNG as
the notebook's inline backend does.  Prints the time of each redraw, the median and the worst.
"""
import contextlib
import io
import statistics
import time

import matplotlib

matplotlib.use("Agg")

from gravalign import explorers as widgets

MOVES = {
    "sigma_explorer": [("latitude", 30.0), ("latitude", 80.0), ("sigma_q", 1.0), ("grade", "tactical"),
                       ("grade", "strategic"), ("h", 10.0), ("h", 100.0), ("hours", 48.0), ("hours", 6.0),
                       ("variant", "derived")],
    "conditioning_explorer": [("latitude", 30.0), ("latitude", 85.0), ("h", 10.0), ("h", 500.0),
                              ("variant", "derived")],
}
TARGET = 1.0


def main():
    worst_all = 0.0
    for name, moves in MOVES.items():
        with contextlib.redirect_stdout(io.StringIO()):      # no kernel: the Output widget would print
            ex = getattr(widgets, name)()
        times = []
        for k, v in moves:
            t0 = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()):
                fig = ex.set(**{k: v})
            fig.savefig(io.BytesIO(), format="png")
            times.append(time.perf_counter() - t0)
            print(f"{name:22s} {k:9s} = {v!s:10s} {times[-1]:6.3f} s")
        worst_all = max(worst_all, max(times))
        print(f"{name:22s} median {statistics.median(times):.3f} s, worst {max(times):.3f} s")
    verdict = "within" if worst_all <= TARGET else "OVER"
    print(f"worst redraw {worst_all:.3f} s: {verdict} the {TARGET:g} s target")


if __name__ == "__main__":
    main()
