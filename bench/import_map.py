"""The import map of the package's rooms, and what a change did to it.

Run on demand: ``python bench/import_map.py [--base REV] [--dot]``.  A room is a top-level module
or subpackage of ``gravalign`` (``gravalign.kalman._sqrt`` belongs to ``kalman``; the package's
own face, which loads the rooms on first use, is left out).  Prints each room with the rooms it
imports (top level or inside a function: the same graph ``tests/test_architecture.py`` checks
for cycles), its layer (0: imports no other room; else one more than the highest room it
imports), and any cycle between rooms.  With ``--base REV`` it prints the edges added and
removed since that revision, and which new arrows point upward (into a room that REV had in a
higher layer than the importer) or sideways (the same layer); ``--dot`` writes the graph in Graphviz form instead.
"""

from __future__ import annotations

import argparse
import importlib.util
import pathlib
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _architecture(root: pathlib.Path):
    """tests/test_architecture.py of this checkout loaded against the tree at ``root``."""
    dest = root / "tests" / "test_architecture.py"
    if root != ROOT:
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(ROOT / "tests" / "test_architecture.py", dest)
    spec = importlib.util.spec_from_file_location(f"_arch_{abs(hash(root))}", dest)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _room(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def room_graph(root: pathlib.Path = ROOT) -> dict[str, set[str]]:
    """Room -> the other rooms its modules import."""
    graph: dict[str, set[str]] = {}
    for mod, deps in _architecture(root).import_graph().items():
        src = _room(mod)
        if src is None:
            continue
        graph.setdefault(src, set()).update(r for r in map(_room, deps) if r is not None and r != src)
    return graph


def layers(graph: dict[str, set[str]]) -> dict[str, int]:
    """Room -> its layer (rooms in a cycle get none and are left out)."""
    out: dict[str, int] = {}
    changed = True
    while changed:
        changed = False
        for room, deps in graph.items():
            if room not in out and all(d in out for d in deps):
                out[room] = 1 + max((out[d] for d in deps), default=-1)
                changed = True
    return out


def _graph_at(rev: str) -> dict[str, set[str]]:
    with tempfile.TemporaryDirectory() as tmp:
        tar = subprocess.run(["git", "archive", rev, "gravalign"], cwd=ROOT, capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=tar, check=True)
        return room_graph(pathlib.Path(tmp))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", help="a git revision to compare with")
    ap.add_argument("--dot", action="store_true", help="write the graph in Graphviz form")
    args = ap.parse_args(argv)
    graph = room_graph()
    if args.dot:
        print("digraph gravalign {\n  rankdir=BT;")
        for room in sorted(graph):
            for dep in sorted(graph[room]):
                print(f'  "{room}" -> "{dep}";')
        print("}")
        return 0
    lay = layers(graph)
    for room in sorted(graph, key=lambda r: (lay.get(r, 99), r)):
        print(f"{lay.get(room, '?')!s:>2}  {room:14s} -> {', '.join(sorted(graph[room])) or '-'}")
    cyclic = sorted(set(graph) - set(lay))
    print(f"rooms: {len(graph)}; in a cycle: {', '.join(cyclic) or 'none'}")
    if args.base:
        old = _graph_at(args.base)
        old_lay = layers(old)
        edges = {(a, b) for a in graph for b in graph[a]}
        old_edges = {(a, b) for a in old for b in old[a]}
        print(
            f"since {args.base}: rooms added {sorted(set(graph) - set(old)) or 'none'}, "
            f"removed {sorted(set(old) - set(graph)) or 'none'}"
        )
        print("edges added:   " + (", ".join(f"{a}->{b}" for a, b in sorted(edges - old_edges)) or "none"))
        print("edges removed: " + (", ".join(f"{a}->{b}" for a, b in sorted(old_edges - edges)) or "none"))
        new_edges = [(a, b) for a, b in sorted(edges - old_edges) if a in old_lay and b in old_lay]
        up = [f"{a}->{b}" for a, b in new_edges if old_lay[b] > old_lay[a]]
        side = [f"{a}->{b}" for a, b in new_edges if old_lay[b] == old_lay[a]]
        print("upward (into a room the base had above the importer): " + (", ".join(up) or "none"))
        print("sideways (between rooms of one layer at the base): " + (", ".join(side) or "none"))
    return 1 if cyclic else 0


if __name__ == "__main__":
    sys.exit(main())
