"""The README is true: its Python examples run as written (and those of USAGE.md), its table of the
paper's claims is the report page's, its commands are the ones CI runs, it stays a front page."""

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _blocks(name: str, lang: str) -> list:
    return re.findall(rf"```{lang}\n(.*?)```", (ROOT / name).read_text(encoding="utf-8"), flags=re.S)


def test_readme_and_usage_python_blocks_run(capsys):
    for name, needle in (("README.md", "g estimate after 6 h"), ("USAGE.md", "g estimate after 1 h")):
        blocks = _blocks(name, "python")
        assert blocks, name
        for code in blocks:
            exec(compile(code, name, "exec"), {})
        assert needle in capsys.readouterr().out, name


def test_the_verdict_table_is_the_report_pages():
    import gravalign as ga
    from gravalign.lessons.report import claims, readme_table

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    m = re.search(r"<!-- verdicts:start -->\n(.*?)\n<!-- verdicts:end -->", text, flags=re.S)
    assert m, "the README's verdict table has lost its markers"
    assert m.group(1).strip() == readme_table(claims(ga.Experiment.paper())).strip()


def test_the_readme_is_a_front_page_and_its_test_command_is_cis():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.encode()) <= 8 * 1024
    bash = _blocks("README.md", "bash")
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert bash[1].strip() in ci  # the test command, verbatim
    assert "rm -rf _build" in bash[0] and "-W" in bash[0]
