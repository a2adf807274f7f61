"""Every number-bearing sentence of the real-INS chapter and the report page, and where its value
comes from (#32): a number the prose states is either glued from the computation that makes it
(the lesson function named below, found in the source) or a literal of a declared kind -- an input
of a case (a target, a horizon, a sensor sigma), a citation (a year, a DOI, a published constant),
or a count that the code shows -- never a typed result."""

import ast
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
CHAPTERS = ("book/real_ins.md", "book/report.md")
GLUE = re.compile(r"\{glue:(?:text|md)\}`(?:([\w.]+)::)?([\w-]+)(?::[^`]*)?`")
NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?\s*(?:%|″|°|mGal|ppm|arcsec|min\b|h\b|m\b|s\b)?")

#: literal numbers the prose may state, by kind (what decides each is its kind's source)
INPUT = "an input of the case it describes (target, horizon, sensors, aid, schedule, prior)"
CITED = "a citation: a year, a DOI, a section, a published value with its source in the sentence"
COUNT = "a count or tolerance the code beside it uses (seeds, start dates, steps, checks)"
LITERALS = {
    **dict.fromkeys(
        [
            "0.1 mGal",
            "24 h",
            "2 h",
            "3 h",
            "1 h",
            "1″",
            "0.1″",
            "5″",
            "3″",
            "10″",
            "20″",
            "30″",
            "1 ppm",
            "45°",
            "0°",
            "180°",
            "0.1 m",
            "100 m",
            "1 m",
            "10",
            "30 min",
            "5 min",
            "300 s",
            "30min",
            "0.3",
            "10 arcsec",
            "10 %",
            "2",
            "1",
            "3",
            "5",
            "6",
            "7",
            "30",
            "20",
            "0.99",
            "1.01",
            "99 %",
            "50 %",
            "0.5 %",
            "4320",
        ],
        INPUT,
    ),
    **dict.fromkeys(
        [
            "1999",
            "2018",
            "2021",
            "1975",
            "2001",
            "2007",
            "2006",
            "1981",
            "2010",
            "6.2",
            "7.1",
            "1.136",
            "1.156",
            "0.736",
            "0.693",
            "8 mGal",
            "3 mGal",
            "1.8 mGal",
            "1.83",
            "1.80 mGal",
            "10.1029",
            "10.3390",
            "3533",
            "3536",
            "4432",
            "26",
            "23",
            "18",
            "12",
            "11",
            "70",
            "03",
            "01",
            "84",
        ],
        CITED,
    ),
    **dict.fromkeys(["40", "52", "2020", "1.4", "2 %", "4", "100", "24"], COUNT),
}


def prose(path: pathlib.Path) -> str:
    """The Markdown text outside code cells, maths and inline code (front matter dropped)."""
    s = path.read_text(encoding="utf-8").split("---", 2)[2]
    s = re.sub(r"```.*?```", "", s, flags=re.S)
    s = re.sub(r"\$\$.*?\$\$", "", s, flags=re.S)
    s = re.sub(r"\$[^$]*\$", "MATH", s)
    return s


def sentences(path):
    s = prose(path)
    return [x for x in re.split(r"(?<=[.!?])\s+", s) if x.strip()]


def glued_keys() -> dict:
    """Glue key (or f-string prefix + '*') -> the lesson function (module.function) that glues it."""
    homes = {}
    for path in sorted((ROOT / "gravalign" / "lessons").glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for fn in [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)]:
            for call in [n for n in ast.walk(fn) if isinstance(n, ast.Call)]:
                name = getattr(call.func, "id", getattr(call.func, "attr", ""))
                if name not in ("values", "value", "figure"):
                    continue
                args = list(call.args)
                keys = []
                if name == "values" and args and isinstance(args[0], (ast.Dict, ast.DictComp)):
                    d = args[0]
                    keys = d.keys if isinstance(d, ast.Dict) else [d.key]
                elif args:
                    keys = [args[0]]
                for k in keys:
                    if isinstance(k, ast.Constant) and isinstance(k.value, str):
                        homes.setdefault(k.value, f"{path.stem}.{fn.name}")
                    elif isinstance(k, ast.JoinedStr) and k.values and isinstance(k.values[0], ast.Constant):
                        homes.setdefault(k.values[0].value + "*", f"{path.stem}.{fn.name}")
    return homes


def home_of(key: str, homes: dict, chapter_text: str):
    if key in homes:
        return homes[key]
    for k, v in homes.items():
        if k.endswith("*") and key.startswith(k[:-1]):
            return v
    if re.search(rf"value\(\s*['\"]{re.escape(key)}['\"]", chapter_text):
        return "a code cell of the chapter"
    return None


def number_sentences():
    """(chapter, sentence, glue keys with their homes, literal numbers with their kinds)."""
    homes = glued_keys()
    out = []
    for ch in CHAPTERS:
        path = ROOT / ch
        for s in sentences(path):
            keys = [(m.group(1) or ch.split("/")[1], m.group(2)) for m in GLUE.finditer(s)]
            rest = GLUE.sub("GLUE", s)
            rest = re.sub(r"\{[\w:]+\}`[^`]*`", "REF", rest)
            rest = re.sub(r"`[^`]*`", "CODE", rest)
            nums = [m.group().strip() for m in NUMBER.finditer(rest)]
            if keys or nums:
                srcs = {}
                for doc, k in keys:
                    other = (ROOT / "book" / doc).read_text(encoding="utf-8")
                    srcs[k] = home_of(k, homes, other)
                out.append((ch, s.strip()[:100], srcs, {n: LITERALS.get(n) for n in nums}))
    return out


ROWS = number_sentences()


def test_the_list_is_not_empty_and_covers_both_pages():
    assert len(ROWS) > 60 and {r[0] for r in ROWS} == set(CHAPTERS)


@pytest.mark.parametrize("row", ROWS, ids=lambda r: f"{r[0]}:{r[1][:40]}")
def test_every_number_has_a_source(row):
    ch, sentence, glued, literal = row
    missing = [k for k, v in glued.items() if v is None]
    assert not missing, f"{ch}: glue keys {missing} are glued by no lesson function ({sentence!r})"
    typed = [n for n, kind in literal.items() if kind is None]
    assert not typed, (
        f"{ch}: literal numbers {typed} have no declared kind: glue them from the computation ({sentence!r})"
    )


def test_the_check_sees_a_typed_result():
    """A sentence with a typed result and an unknown glue key is caught."""
    s = "The flip needs 1.37″ and {glue:text}`no_such_key:.3g` mGal."
    rest = GLUE.sub("GLUE", s)
    assert [n for n in (m.group().strip() for m in NUMBER.finditer(rest)) if n not in LITERALS] == ["1.37″"]
    assert home_of("no_such_key", glued_keys(), "") is None
