"""The design report (#32): the datasheet format, the report's reproducibility and truth, its files."""

import json
import math
import os

import numpy as np
import pytest

from gravalign.cli import main
from gravalign.report import DesignReport, datasheet_case, design_report, load_datasheet, parse_quantity, write_report
from gravalign.units import ARCSEC

SHEET = """
[datasheet]
name = "test IMU"
[gyro]
bias_instability = "0.001 deg/h"
arw = "0.0005 deg/rth"
scale_factor = "0.05 ppm"
[accelerometer]
bias_instability = "0.10197 ug"
[gnss]
position_sigma = "10 cm"
[reference]
mount = "5 arcsec"
[prior]
attitude = "20 arcsec"
"""


@pytest.mark.parametrize(
    "kind,text,si",
    [
        ("rate", "0.003 deg/h", 0.003 * math.pi / 180 / 3600),
        ("arw", "0.002 deg/rth", 0.002 * math.pi / 180 / 60),
        ("accel", "10 ug", 10e-6 * 9.80665),
        ("accel", "0.1 mGal", 1e-6),
        ("angle", "5 arcsec", 5 * math.pi / 648000),
        ("time", "27.8 h", 27.8 * 3600),
        ("ratio", "3 ppm", 3e-6),
        ("length", "10 cm", 0.1),
    ],
)
def test_units_against_their_definitions(kind, text, si):
    assert parse_quantity("x", kind, text, 0.0, 1e12) == pytest.approx(si, rel=1e-15)


@pytest.mark.parametrize(
    "text,needle",
    [
        ("[gyros]\nbias_instability = '1 deg/h'", "section"),
        ("[gyro]\nbias = '1 deg/h'\n[accelerometer]\nbias_instability = '1 ug'", "gyro.bias"),
        ("[gyro]\nbias_instability = '1'\n[accelerometer]\nbias_instability = '1 ug'", "needs a unit"),
        ("[gyro]\nbias_instability = '1 m'\n[accelerometer]\nbias_instability = '1 ug'", "unit 'm'"),
        ("[gyro]\nbias_instability = '1e9 deg/h'\n[accelerometer]\nbias_instability = '1 ug'", "must lie in"),
        ("[gyro]\nbias_instability = '1 deg/h'\n[accelerometer]\nbias_instability = '1 ug'\nvrw = '0.01'", "vrw"),
        ("[gyro]\nbias_instability = '1 deg/h'", "required"),
        ("[gyro\n", "TOML"),
        ("[gyro]\nbias_instability = true\n[accelerometer]\nbias_instability = '1 ug'", "gyro.bias_instability"),
        ("[prior]\ninit = 'maybe'\n[gyro]\nbias_instability = '1 deg/h'", "prior.init"),
    ],
)
def test_bad_datasheets_are_refused_naming_the_field(text, needle):
    with pytest.raises(ValueError, match=needle):
        load_datasheet("# sheet\n" + text)


def test_the_case_carries_every_field():
    ds = load_datasheet(SHEET)
    c = datasheet_case(ds, 30.0, 100.0, 2.0, 60.0)
    assert c.exp.site.latitude == 30.0 and c.exp.sensors.sig_v[0] == pytest.approx(0.001 * math.pi / 180 / 3600)
    assert c.exp.sensors.sig_f[0] == pytest.approx(1e-6, rel=1e-3) and c.exp.gnss.sigma_q == (0.1,) * 3
    assert c.reference.mount == pytest.approx(5 * ARCSEC) and c.prior.beta == pytest.approx(20 * ARCSEC)
    assert c.imu.gyro_scale == pytest.approx(5e-8) and c.imu.arw > 0 and c.exp.h == 60.0


@pytest.fixture(scope="module")
def report():
    return design_report(SHEET, latitude=45.0, hours=2.0, h=60.0, margin=0.1, schedules=("z180x180:30min",), seeds=0)


def test_the_report_regenerates_byte_for_byte(report):
    again = design_report(SHEET, latitude=45.0, hours=2.0, h=60.0, margin=0.1, schedules=("z180x180:30min",), seeds=0)
    assert report.json() == again.json() and report.html() == again.html() and report.markdown() == again.markdown()
    doc = json.loads(report.json())  # strict JSON: no NaN
    assert doc["inputs"]["datasheet"]["sha256"] == load_datasheet(SHEET).sha256


def test_the_answer_is_true_through_the_filter_entry_point(report, capsys):
    """The stated sigma x0.99 meets the target with every stated error x1.1, x1.01 of the root misses:
    runs through the `filter` command, not the solver."""
    d = report.designs["z180x180:30min"]["solution"]
    assert d["reachable"]
    sf = 1.1
    base = [
        "filter", "--variant", "derived-gradient", "--h", "60", "--hours", "2", "--rotation", "z180x180:30min",
        "--sig-v", repr(0.001 * math.pi / 180 / 3600 * sf), "--sig-f", repr(0.10197e-6 * 9.80665 * sf),
        "--sigma-q", repr(0.1 * sf), "--arw", f"{0.0005 * sf!r}deg/rth", "--scale-factor", f"gyro={0.05 * sf!r}ppm",
        "--sigma0", f"beta={20 * ARCSEC!r}", "--json",
    ]  # fmt: skip
    for f, meets in ((0.99, True), (1.01, False)):
        s = d["attitude_sigma_rad"] * f
        rc = main(base + ["--aid", f"attitude:{s!r}rad:mount={5 * sf!r}arcsec"])
        out = json.loads(capsys.readouterr().out)
        assert rc == 0
        names = out["state_names"]
        g = np.array([out["sigma"][-1][names.index(n)] for n in ("g1", "g2", "g3")])
        assert bool(g.max() <= 1e-6) is meets


def test_words_state_the_smallest_headroom(report):
    d = report.designs["z180x180:30min"]
    room = {k: v for k, v in d["solution"]["headroom"].items() if k != "reference"}
    k = min(room, key=room.get)
    assert d["solution"]["limiting_source"] == k and f"its limit is {k}" in d["sentence"]


def test_files_are_written_whole_and_a_foreign_folder_is_refused(report, tmp_path):
    old = os.umask(0o022)
    try:
        files = write_report(report, tmp_path / "r")
    finally:
        os.umask(old)
    assert sorted(os.path.basename(f) for f in files) == ["report.html", "report.json", "report.md"]
    assert all((os.stat(f).st_mode & 0o777) == 0o644 for f in files)
    assert "<svg" in open(files[-1], encoding="utf-8").read()
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    with pytest.raises(ValueError, match="did not write"):
        write_report(report, tmp_path / "mine")
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep"


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--site", "abc"], "--site"),
        (["--site", "95"], "latitude"),
        (["--target", "1 furlong"], "--target"),
        (["--seeds", "1"], "seeds"),
        (["--schedules", "z7"], "schedules"),
    ],
)
def test_report_command_refuses_in_one_line(tmp_path, capsys, args, needle):
    sheet = tmp_path / "s.toml"
    sheet.write_text(SHEET)
    argv = ["report", "--imu", str(sheet), "--site", "45", "--out", str(tmp_path / "o"), "--hours", "1", "--h", "60"]
    rc = main(argv + args)
    err = capsys.readouterr().err
    assert rc == 2 and needle in err and "Traceback" not in err


def test_the_stored_example_regenerates_byte_for_byte_from_its_command(monkeypatch):
    """The book's example report is what its recorded command gives now (100 seeds, 24 h, on the
    process pool): a change of the library that changes any of its numbers or words shows here."""
    from gravalign.report import example_report

    stored = example_report()
    assert stored.confirmed and stored.command.startswith("python -m gravalign report --imu ")
    root = __import__("pathlib").Path(__file__).resolve().parents[1]
    monkeypatch.chdir(root)
    inp = stored.inputs
    fresh = design_report(
        inp["datasheet"]["path"],
        inp["site"]["latitude_deg"],
        inp["site"]["longitude_deg"],
        inp["site"]["height_m"],
        inp["target_mgal"] * 1e-5,
        inp["hours"],
        inp["margin"],
        tuple(inp["schedules"]),
        inp["seeds"],
        inp["h_s"],
        executor="processes",
    )
    assert fresh.json() == stored.json()
    assert DesignReport.from_json(fresh.json()).markdown() == fresh.markdown()


def test_the_chapters_stored_confirmation_regenerates_byte_for_byte():
    """The real-INS chapter's Monte Carlo of its robust design (two priors, 100 seeds, 24 h) is what
    the library gives now."""
    from importlib import resources

    import gravalign as ga
    from gravalign.case import Case
    from gravalign.lessons.real_ins import CONFIRMATION, confirmation_json
    from gravalign.realins import robust_design

    rb = robust_design(
        Case(exp=ga.Experiment.paper(), rotation="z180x180:30min", aids=("attitude:1arcsec:mount=5arcsec",))
    )
    stored = (resources.files("gravalign.report") / "examples" / CONFIRMATION).read_text("utf-8")
    assert confirmation_json(rb, executor="processes") == stored
