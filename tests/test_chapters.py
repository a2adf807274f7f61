"""Every chapter of the book executes without error (a failing cell fails the tests)."""
import pathlib

import jupytext
import nbclient
import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]


def toc_files():
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]]
    for part in toc.get("parts", []):
        files += [c["file"] for c in part["chapters"]]
    files += [c["file"] for c in toc.get("chapters", [])]
    return files


def notebook_chapters():
    out = []
    for f in toc_files():
        path = ROOT / f"{f}.md"
        assert path.exists(), f"{f} listed in _toc.yml but missing"
        if "kernelspec:" in path.read_text().split("---", 2)[1 if path.read_text().startswith("---") else 0]:
            out.append(path)
    return out


def test_toc_has_chapters():
    assert len(toc_files()) >= 3


@pytest.mark.parametrize("path", notebook_chapters(), ids=lambda p: p.stem)
def test_chapter_executes(path):
    nb = jupytext.read(path)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors
