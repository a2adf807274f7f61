"""The package's architecture, checked: lint clean, no import cycle, every public name at one path,
a wheel that installs and imports.

The rules (CONTRIBUTING.md, "Where things go"): a subpackage's ``__init__`` is its one public face and the only
module that imports names to export them; private parts are ``_name.py``; no import cycle, counting the
imports inside functions too (so none can hide a cycle); every function and class of the public API is
listed in the ``__all__`` of exactly one public module.
"""

from __future__ import annotations

import ast
import importlib
import os
import pathlib
import shutil
import subprocess
import sys
import types

ROOT = pathlib.Path(__file__).resolve().parents[1]
PKG = ROOT / "gravalign"


def _module_name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PKG.rglob("*.py")) if p.name != "__main__.py"}
PACKAGES = {m for m, p in MODULES.items() if p.name == "__init__.py"}


def _is_public(mod: str) -> bool:
    return not any(part.startswith("_") for part in mod.split("."))


def import_graph() -> dict[str, set[str]]:
    """module -> the package modules it imports anywhere in its text (top level or in a function)."""
    graph = {}
    for mod, path in MODULES.items():
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                raise AssertionError(f"{mod}: relative import at line {node.lineno} (the package uses absolute ones)")
            if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "gravalign":
                deps.add(node.module)
                deps.update(f"{node.module}.{a.name}" for a in node.names if f"{node.module}.{a.name}" in MODULES)
            elif isinstance(node, ast.Import):
                deps.update(a.name for a in node.names if a.name.split(".")[0] == "gravalign")
        graph[mod] = {d for d in deps if d in MODULES and d != mod}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the directed graph (a list of nodes, first = last), or None (iterative DFS)."""
    state = {}
    for start in graph:
        if state.get(start):
            continue
        stack = [(start, iter(sorted(graph[start])))]
        path = [start]
        state[start] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[node] = 2
                stack.pop()
                path.pop()
            elif state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            elif not state.get(nxt):
                state[nxt] = 1
                stack.append((nxt, iter(sorted(graph.get(nxt, ())))))
                path.append(nxt)
    return None


def test_cycle_finder_finds_a_planted_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_no_import_cycle_not_even_inside_functions():
    cycle = find_cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_ruff_lint_clean():
    """Lint as pyproject.toml sets it (pyflakes -- unused imports: re-exports outside an __init__ --,
    import order, pycodestyle at 120 columns, pyupgrade, bugbear, numpy rules, numpydoc
    docstrings), and the layout ``ruff format`` writes."""
    ruff = shutil.which("ruff", path=str(pathlib.Path(sys.executable).parent)) or shutil.which("ruff")
    assert ruff, "ruff is pinned in requirements.txt"
    paths = ["gravalign", "tests", "tests_browser", "bench", "conftest.py"]
    for args in (["check", "--no-cache"], ["format", "--check", "--no-cache"]):
        r = subprocess.run([ruff, *args, *paths], cwd=ROOT, capture_output=True, text=True)
        assert r.returncode == 0, f"ruff {' '.join(args)}:\n{r.stdout}{r.stderr}"


def test_ruff_refuses_a_re_export_outside_an_init(tmp_path):
    """The lint rule itself: an imported, unused name in a plain module fails; in an __init__ it passes."""
    ruff = shutil.which("ruff", path=str(pathlib.Path(sys.executable).parent)) or shutil.which("ruff")
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "__init__.py").write_text('"""A package."""\n\nfrom pkg.mod import f\n')
    (tmp_path / "pkg" / "mod.py").write_text(
        '"""A module."""\n\nfrom math import pi\n\n\ndef f():\n    """One."""\n    return 1\n'
    )
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    r = subprocess.run([ruff, "check", "--no-cache", "pkg"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 1 and "pkg/mod.py" in r.stdout and "F401" in r.stdout and "__init__" not in r.stdout
    # the widened families: an undocumented public function and a line past 120 columns fail too
    (tmp_path / "pkg" / "mod.py").write_text(f'"""A module."""\n\n\ndef f():\n    return {"1 + " * 40}1\n')
    r = subprocess.run([ruff, "check", "--no-cache", "pkg"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 1 and "D103" in r.stdout and "E501" in r.stdout, r.stdout


def _public_modules():
    return [m for m in MODULES if _is_public(m)]


def test_every_public_module_declares_its_names():
    for mod in _public_modules():
        m = importlib.import_module(mod)
        assert hasattr(m, "__all__"), f"{mod} has no __all__"
        for name in m.__all__:
            assert hasattr(m, name), f"{mod}.__all__ lists {name!r}, which it does not have"


def _public_attributes(m) -> set:
    """The names a module offers: attributes not starting with ``_``, less submodules and the
    ``from __future__`` feature objects."""
    import __future__

    return {
        k
        for k, v in vars(m).items()
        if not k.startswith("_") and not isinstance(v, types.ModuleType) and not isinstance(v, __future__._Feature)
    }


def test_every_public_face_offers_exactly_its_all():
    """A package's ``__init__`` (its one public face) offers exactly its ``__all__`` (less
    submodules): nothing imported for its own use is left reachable there (a leftover a move
    leaves behind; ``import gravalign`` once loaded the Kalman package that way).  Names a face
    needs only for itself are imported as ``_name``, or inside the function that uses them."""
    extra = {}
    for mod in sorted(p for p in PACKAGES if _is_public(p)):
        m = importlib.import_module(mod)
        diff = _public_attributes(m) - set(m.__all__)
        if diff:
            extra[mod] = sorted(diff)
    assert not extra, f"attributes not in __all__: {extra}"


def test_every_public_module_is_reachable_from_the_package():
    """``gravalign.X`` works for every public module and subpackage X (``SUBMODULES``, loaded on
    first use): a room added or moved without its row is found here (``ga.studies`` once raised
    AttributeError)."""
    import gravalign

    root = pathlib.Path(gravalign.__file__).parent
    public = {
        p.stem if p.is_file() else p.name
        for p in root.iterdir()
        if not p.name.startswith("_") and (p.suffix == ".py" or (p / "__init__.py").is_file())
    }
    assert public == set(gravalign.SUBMODULES)
    for name in sorted(public):
        assert getattr(gravalign, name).__name__ == f"gravalign.{name}"


def test_every_private_part_is_named_in_its_package_docstring():
    """A package's docstring names each of its private parts (``_name``): a newcomer reading the
    face finds every room behind it, and a part moved or added without a word fails here."""
    missing = {}
    for pkg in sorted(PACKAGES):
        folder = MODULES[pkg].parent
        doc = importlib.import_module(pkg).__doc__ or ""
        parts = [p.stem for p in folder.glob("_*.py") if p.name not in ("__init__.py", "__main__.py")]
        lost = [p for p in parts if f"``{p}``" not in doc]
        if lost:
            missing[pkg] = lost
    assert not missing, f"private parts not named in their package docstring: {missing}"


def test_state_names_become_columns_in_one_place():
    """No ``.index(`` lookup of a state name in the library or the chapters: a name becomes a
    column only through ``gravalign.columns`` (and results are read with ``sigma_of``)."""
    import re

    pattern = re.compile(r"(names|NAMES\w*|state_names)\)?\.index\(")
    hits = []
    for path in sorted(PKG.rglob("*.py")) + sorted((ROOT / "book").glob("*.md")):
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if pattern.search(line):
                hits.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert hits == [], "state names looked up by position:\n" + "\n".join(hits)


def test_every_public_function_and_class_has_one_path():
    """No function or class is listed in the __all__ of two public modules, and a plain (non-package)
    public module lists only what it defines itself; no two of them share a name."""
    seen, by_name = {}, {}
    for mod in _public_modules():
        m = importlib.import_module(mod)
        for name in m.__all__:
            obj = getattr(m, name)
            if isinstance(obj, types.ModuleType) or not callable(obj):
                continue
            if mod not in PACKAGES:
                assert getattr(obj, "__module__", mod) == mod, f"{mod} re-exports {name} from {obj.__module__}"
            key = id(obj)
            assert key not in seen, f"{name} is reachable as {seen[key]} and as {mod}.{name}"
            seen[key] = f"{mod}.{name}"
            assert name not in by_name, f"two functions or classes are called {name}: {by_name[name]}, {mod}.{name}"
            by_name[name] = f"{mod}.{name}"
    assert len(seen) > 100


def test_private_parts_are_imported_only_inside_their_own_package():
    """A private module (``_name.py``) is imported only by modules of the package that owns it (the
    top-level package's private core by any module of the package)."""
    for mod, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("gravalign"):
                for t in [node.module] + [f"{node.module}.{a.name}" for a in node.names]:
                    tp = t.split(".")
                    for i in range(1, len(tp)):
                        if tp[i].startswith("_") and ".".join(tp[: i + 1]) in MODULES:
                            owner = ".".join(tp[:i])
                            assert mod == owner or mod.startswith(owner + "."), (
                                f"{mod} imports {t}, a private part of {owner}"
                            )


def test_one_home_for_each_unit():
    """The conversion factors are written once, in gravalign.units (no 206264.8, no stray 1e-5 mGal)."""
    import re

    bad = []
    for mod, path in MODULES.items():
        if mod == "gravalign.units":
            continue
        text = path.read_text()
        for pat in (r"206264", r"648_?000", r"pi\s*/\s*180\s*/\s*3600", r"^\s*_?MGAL\s*=", r"^\s*_?ARCSEC\s*="):
            if re.search(pat, text, flags=re.M):
                bad.append((mod, pat))
    assert not bad, bad


def _third_party_imports() -> tuple[set, set]:
    """Top-level names of the non-stdlib modules the package imports: (at module level, in functions)."""
    top, inner = set(), set()
    for path in MODULES.values():
        tree = ast.parse(path.read_text())
        body = {id(n) for n in tree.body}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module.split(".")[0]]
            else:
                continue
            for nm in names:
                if nm != "gravalign" and nm not in sys.stdlib_module_names:
                    (top if id(node) in body else inner).add(nm)
    return top, inner


def test_the_built_wheel_installs_and_imports_every_module(tmp_path):
    """Build the wheel; it holds every module; installed in a fresh venv (dependencies from this
    environment, the package only from the wheel) every module imports, from outside the repository;
    and what the modules import is what the package declares (module-level imports: the core
    dependencies; imports inside functions: the core or an optional group)."""
    import importlib.metadata as md
    import re
    import zipfile

    wheels, src = tmp_path / "wheels", tmp_path / "src"
    src.mkdir()  # built from a copy: setuptools leaves build/ behind
    shutil.copy(ROOT / "pyproject.toml", src)
    shutil.copytree(PKG, src / "gravalign", ignore=shutil.ignore_patterns("__pycache__"))
    r = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(wheels), str(src)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    (whl,) = wheels.glob("gravalign-*.whl")
    zf = zipfile.ZipFile(whl)
    names = zf.namelist()
    for path in MODULES.values():
        assert str(path.relative_to(ROOT)) in names, f"{path.relative_to(ROOT)} missing from the wheel"
    meta = next(n for n in names if n.endswith(".dist-info/METADATA"))
    requires = [
        ln.split(":", 1)[1].strip() for ln in zf.read(meta).decode().splitlines() if ln.startswith("Requires-Dist:")
    ]
    dist_of = md.packages_distributions()

    def norm(x):
        return re.sub(r"[-_.]+", "-", x).lower()

    core = {norm(re.split(r"[ ;<>=!\[]", q)[0]) for q in requires if "extra ==" not in q}
    extra = {norm(re.split(r"[ ;<>=!\[]", q)[0]) for q in requires if "extra ==" in q}
    top, inner = _third_party_imports()
    for mod in sorted(top | inner):
        dists = {norm(d) for d in dist_of.get(mod, [mod])}
        allowed = core if mod in top else core | extra
        assert dists & allowed, (
            f"gravalign imports {mod} ({'module level' if mod in top else 'in a function'}), "
            f"from {sorted(dists)}: not declared in pyproject.toml ({sorted(allowed)})"
        )
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    site = next((venv / "lib").glob("python3*/site-packages"))
    zf.extractall(site)  # what pip install --no-deps of a wheel does
    here = [p for p in sys.path if p.endswith("site-packages")]
    code = (
        f"import importlib, pathlib, gravalign; mods = {sorted(MODULES)!r}\n"
        "for m in mods: importlib.import_module(m)\n"
        "print(pathlib.Path(gravalign.__file__).resolve())"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = os.pathsep.join(here)  # the dependencies; no editable finder runs from here
    r = subprocess.run(
        [str(venv / "bin" / "python"), "-c", code], cwd=tmp_path, capture_output=True, text=True, env=env
    )
    assert r.returncode == 0, r.stderr[-3000:]
    assert str(site.resolve()) in r.stdout, r.stdout


def test_import_gravalign_loads_no_heavy_library():
    code = (
        "import sys, gravalign; heavy = [m for m in ('matplotlib', 'sympy', 'plotly', 'ipywidgets', 'scipy.optimize')"
        " if m in sys.modules]; print(heavy)"
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr
