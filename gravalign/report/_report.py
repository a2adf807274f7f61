"""The design report: a datasheet and a site in, per schedule the design solver's answer, its limit
and knife edges, and its nonlinear Monte Carlo confirmation out -- as JSON, Markdown and HTML of
the same content, every sentence generated from the number it states.
"""

from __future__ import annotations

import html
import json
import math
from dataclasses import dataclass, field

from gravalign.units import ARCSEC, MGAL

DEFAULT_SCHEDULES = ("z180x180:30min", "z180:30min", "none")
FORMAT = "gravalign-design-report/1"


@dataclass(frozen=True)
class DesignReport:
    """A design report (:func:`design_report`).

    Attributes
    ----------
    inputs : dict
        The datasheet (as written and in SI), its sha256, the site, target, horizon, margin,
        schedules, seeds: everything the report was made from.
    designs : dict
        Schedule -> the solver's answer (:meth:`~gravalign.realins.DesignSolution.as_dict`), its
        sentence, and its Monte Carlo (:meth:`~gravalign.realins.MonteCarlo.as_dict`, or None).
    assumptions : tuple of str
        What decides the answers besides the datasheet.
    version : str
        gravalign's version.
    command : str
        The command line that regenerates the report byte for byte.
    """

    inputs: dict
    designs: dict
    assumptions: tuple
    version: str
    command: str
    headline: str = ""
    extra: dict = field(default_factory=dict)

    @classmethod
    def from_json(cls, text: str) -> DesignReport:
        """The report whose :meth:`json` is ``text`` (a stored report: parsed as JSON, never run).

        Parameters
        ----------
        text : str
            As :meth:`json` wrote it.

        Returns
        -------
        DesignReport
        """
        try:
            d = json.loads(text)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"text is not a design report's JSON ({str(exc)[:80]})") from None
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise ValueError(f"text is not a design report of format {FORMAT!r}")
        try:
            return cls(
                inputs=d["inputs"],
                designs=d["designs"],
                assumptions=tuple(d["assumptions"]),
                version=d["version"],
                command=d["command"],
                headline=d["headline"],
            )
        except (KeyError, TypeError) as exc:
            raise ValueError(f"text is not a whole design report (missing {exc})") from None

    @property
    def confirmed(self) -> bool:
        """Every reachable design's Monte Carlo confirmed it (False if one was not run)."""
        mcs = [d["monte_carlo"] for d in self.designs.values() if d["solution"]["reachable"]]
        return bool(mcs) and all(m is not None and m["confirmed"] for m in mcs)

    def as_dict(self) -> dict:
        """The report as strict JSON values (no NaN: null)."""
        return _strict(
            {
                "format": FORMAT,
                "headline": self.headline,
                "inputs": self.inputs,
                "designs": self.designs,
                "assumptions": list(self.assumptions),
                "version": self.version,
                "command": self.command,
            }
        )

    def json(self) -> str:
        """Strict JSON (``allow_nan=False``), sorted keys: the same bytes for the same inputs."""
        return json.dumps(self.as_dict(), indent=1, sort_keys=True, allow_nan=False, ensure_ascii=False) + "\n"

    def markdown(self, level: int = 1) -> str:
        """The report in Markdown, its title a heading of ``level`` (1..4; sections one below)."""
        if isinstance(level, bool) or level not in (1, 2, 3, 4):
            raise ValueError(f"level must be 1, 2, 3 or 4, got {level!r:.40}")
        return "\n".join(_lines(self, md=True, level=level)) + "\n"

    def html(self) -> str:
        """The report as one self-contained HTML page (its figure inline), fitting a phone and
        printing without cut figures.
        """
        body = "\n".join(_lines(self, md=False)).replace(
            "<figure>{svg}</figure>", f"<figure>{_figure_svg(self)}</figure>"
        )
        trades = _trade_svg(self)
        if trades:
            body = body.replace("<!--trades-->", f"<figure>{trades}</figure>")
        return _PAGE.format(title=html.escape(self.inputs["datasheet"]["name"]), body=body)


#: the stored example: the strategic-grade datasheet at 45 deg, the command's defaults (its command
#: regenerates it byte for byte; tests/test_report.py does)
EXAMPLE = "strategic-45.json"


def example_report() -> DesignReport:
    """The stored example report (:data:`EXAMPLE`, in the package): the strategic-grade datasheet at
    45 deg with the command's defaults, its 100-seed Monte Carlo included.

    Returns
    -------
    DesignReport
    """
    from importlib import resources

    return DesignReport.from_json((resources.files("gravalign.report") / "examples" / EXAMPLE).read_text("utf-8"))


def write_report(rep: DesignReport, out) -> list:
    """Write ``report.json``, ``report.md`` and ``report.html`` into the folder ``out`` (claimed by
    ``gravalign.output.claim_dir``: new, empty or written by gravalign), each file whole.

    Returns
    -------
    list of str
        The files written.
    """
    from gravalign.output import atomic_write_text, check_output_dir, claim_dir

    check_output_dir(out, "out", file_names=["report.json", "report.md", "report.html"])
    texts = {"report.json": rep.json(), "report.md": rep.markdown(), "report.html": rep.html()}
    d = claim_dir(out, "out")
    return [str(atomic_write_text(d / name, t)) for name, t in texts.items()]


def _strict(x):
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {str(k): _strict(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_strict(v) for v in x]
    return x


def _fmt_factor(v: float) -> str:
    from gravalign.realins import KNIFE_EDGE

    return f"{v:.4f}" if v < KNIFE_EDGE else f"{v:.3g}"  # x1.0030 is not x1


def _mgal(x) -> str:
    return "—" if x is None else f"{x / MGAL:.3g}"


def design_report(
    datasheet,
    latitude: float = 45.0,
    longitude: float = 0.0,
    height: float = 0.0,
    target: float = 1e-6,
    hours: float = 24.0,
    margin: float = 0.1,
    schedules=DEFAULT_SCHEDULES,
    seeds: int = 100,
    h: float = 20.0,
    executor=None,
    command: str = "",
) -> DesignReport:
    """The design report of a datasheet at a site (module docstring).

    Parameters
    ----------
    datasheet : Datasheet, str or path
        :func:`~gravalign.report.load_datasheet`'s input or result.
    latitude, longitude : float
        deg (the model on its sphere depends on the latitude only; the longitude is recorded).
    height : float
        m, added to the sphere's radius.
    target : float
        sigma target on g1, g2, g3 at the horizon, m/s^2, in [1e-15, 1].
    hours : float
        Horizon, h.
    margin : float
        F: every stated error x (1 + F) at once, in [0, 10].
    schedules : sequence of str
        Indexing schedules (``"none"``: a fixed IMU).
    seeds : int
        Monte Carlo seeds per reachable design (0: no Monte Carlo; else at least 2).
    h : float
        Measurement step, s.
    executor : None, "processes", Executor, dask Client or address
        Runs the solver's side runs and the Monte Carlo seeds (the same numbers on every engine).
    command : str
        The command line to record (default: the one that regenerates this report, its output
        folder left as ``DIR``: the content does not depend on it).

    Returns
    -------
    DesignReport
    """
    from gravalign import __version__
    from gravalign.realins import answer_sentence, solve_attitude_sigma
    from gravalign.report._confirm import confirm_design
    from gravalign.report._datasheet import Datasheet, datasheet_case, load_datasheet
    from gravalign.rotation import parse_rotation
    from gravalign.validation import check_count, check_range

    ds = datasheet if isinstance(datasheet, Datasheet) else load_datasheet(datasheet)
    target = check_range("target", target, 1e-15, 1.0)
    margin = check_range("margin", margin, 0.0, 10.0)
    hours = check_range("hours", hours, 1e-3, 1e4)
    longitude = check_range("site longitude", longitude, -180.0, 360.0)
    seeds = check_count("seeds", seeds, minimum=0, maximum=100_000)
    if seeds == 1:
        raise ValueError("seeds must be 0 (no Monte Carlo) or at least 2, got 1")
    if isinstance(schedules, str) or not schedules:
        raise ValueError(f"schedules must be a non-empty list of schedule specs, got {schedules!r:.60}")
    scheds = [parse_rotation(None if s == "none" else s, "schedules") for s in schedules]
    base = datasheet_case(ds, latitude, height, hours, h)
    from gravalign.studies import resolve_executor

    ex, _, close = resolve_executor(executor)
    designs = {}
    try:
        solved = {}
        for spec, rot in zip(schedules, scheds):
            case = base.replace(rotation=rot)
            solved[spec] = (
                case,
                solve_attitude_sigma(case=case, target=target, margin=margin, headroom=True, executor=ex),
            )
        reach = [spec for spec, (_, sol) in solved.items() if sol.reachable]
        if seeds and reach:  # the seeds of the reachable designs, checked before any is run
            from gravalign.budget import check_budget
            from gravalign.gridmap import workers
            from gravalign.realins import monte_carlo_cost

            n_w = 1 if ex is None else workers()
            est = sum(seeds * monte_carlo_cost(solved[s][0]) for s in reach) / n_w
            check_budget(
                f"the Monte Carlo of {len(reach)} designs, {seeds} seeds each",
                est,
                0.0,
                "ask for fewer seeds (--seeds), fewer schedules or a shorter horizon",
            )
        for spec, rot in zip(schedules, scheds):
            case, sol = solved[spec]
            mc = None
            if sol.reachable and seeds:
                mc = confirm_design(case.with_reference(sol.stated_sigma), seeds=seeds, target=target, executor=ex)
            label = "fixed IMU" if rot.kind == "none" else rot.label
            d = sol.as_dict()
            for k in ("seconds", "runs"):
                d.pop(k)  # machine-dependent: the report is the same bytes everywhere
            mcd = None if mc is None else mc.as_dict()
            trade = _tradeoff(case, sol, target, ex) if sol.reachable else None
            designs[spec] = {
                "label": label,
                "solution": d,
                "sentence": answer_sentence(sol, "a fixed IMU" if rot.kind == "none" else label),
                "monte_carlo": mcd,
                "monte_carlo_sentence": _mc_sentence(mcd, target) if mcd else "",
                "tradeoff": trade,
                "tradeoff_sentence": _trade_sentence(trade) if trade else "",
            }
    finally:
        close()
    inputs = {
        "datasheet": {
            "name": ds.name,
            "path": ds.path,
            "sha256": ds.sha256,
            "as_written": {f"{a}.{b}": v for (a, b), v in sorted(ds.text.items())},
            "si": {f"{a}.{b}": v for (a, b), v in sorted(ds.values.items())},
        },
        "site": {"latitude_deg": latitude, "longitude_deg": longitude, "height_m": height},
        "target_mgal": target / MGAL,
        "hours": hours,
        "margin": margin,
        "schedules": list(schedules),
        "seeds": seeds,
        "h_s": h,
        "variant": base.variant,
        "prior": base.setup()["prior"],
    }
    cmd = command or (
        f"python -m gravalign report --imu {ds.path or 'DATASHEET.toml'} --site {latitude:g},{longitude:g},{height:g} "
        f"--target {target / MGAL:g}mGal --hours {hours:g} --margin {100 * margin:g}% --seeds {seeds} --h {h:g} "
        f"--schedules {','.join(schedules)} --out DIR"
    )
    rep = DesignReport(inputs, designs, _assumptions(base), __version__, cmd)
    from dataclasses import replace

    return replace(rep, headline=_headline(rep, target))


def _tradeoff(case, sol, target: float, ex) -> dict | None:
    """The reference's white sigma against the design's limit (its tie when no source limits it):
    :func:`gravalign.realins.tradeoff` at the stated errors (no margin).
    """
    import math

    from gravalign.realins import tradeoff

    src = sol.limiting_source
    if src in (None, "none", "prior", "not attributed"):
        src = "tie"
    tr = tradeoff(case, src, fractions=(0.0, 0.5, 0.9), target=target, executor=ex)
    return {
        "source": tr.source,
        "values": list(tr.values),
        "attitude_sigma": [None if (a is None or not math.isfinite(a)) else a for a in tr.attitude_sigma],
        "largest": tr.largest,
        "target": tr.target,
    }


def _trade_sentence(t: dict) -> str:
    from gravalign.case import source_value_text

    src = t["source"]
    if not t["values"]:
        return f"Trade-off against {src}: even with {src} removed the target is missed."
    top = t["largest"]
    lim = (
        f"no value of {src} its field accepts breaks the design with a perfect reference"
        if top is None or not math.isfinite(top)
        else f"the largest {src} a perfect reference tolerates is {source_value_text(src, top)}"
    )
    pts = ", ".join(
        f"{source_value_text(src, v)} → {'out of reach' if a is None else f'{a / ARCSEC:.3g}″'}"
        for v, a in zip(t["values"], t["attitude_sigma"])
    )
    return f"Trade-off with the stated errors (no margin): {lim}; the reference's largest white σ against {src}: {pts}."


def _mc_sentence(mc: dict, target: float) -> str:
    parts = []
    for i, n in enumerate(("g1", "g2", "g3")):
        lo, hi = mc["rms_interval_99"][i]
        parts.append(
            f"{n} {mc['rms'][i] / MGAL:.3g} mGal [{lo / MGAL:.3g}, {hi / MGAL:.3g}] against a claimed "
            f"{mc['claimed_sigma'][i] / MGAL:.3g} (NEES {mc['nees'][i]:.2f})"
        )
    over = [n for i, n in enumerate(("g1", "g2", "g3")) if mc["rms_interval_99"][i][0] > target]
    txt = (
        f"Nonlinear Monte Carlo, {len(mc['seeds'])} seeds over {mc['hours']:g} h: actual RMS error (99 % interval) "
        + "; ".join(parts)
        + f". Verdict: {mc['verdict']}"
    )
    if over:
        txt += f"; the actual error of {', '.join(over)} is above the target beyond sampling noise"
    return txt + "."


def _headline(rep: DesignReport, target: float) -> str:
    ok, bad, out = [], [], []
    for d in _designs(rep):
        s = d["solution"]
        if not s["reachable"]:
            out.append(d["label"])
        elif d["monte_carlo"] is not None and not d["monte_carlo"]["confirmed"]:
            bad.append(d["label"])
        else:
            ok.append(f"{d['label']} ({s['stated_sigma_arcsec']:.3g}″)")
    parts = []
    if ok:
        word = (
            "confirmed by its Monte Carlo"
            if all(d["monte_carlo"] is not None for d in rep.designs.values() if d["solution"]["reachable"])
            else "(no Monte Carlo run)"
        )
        parts.append(
            f"meets {target / MGAL:.3g} mGal on g1, g2, g3 with an attitude reference of at most: "
            + ", ".join(ok)
            + f" — {word}"
        )
    if bad:
        parts.append("NOT CONFIRMED by the nonlinear Monte Carlo: " + ", ".join(bad))
    if out:
        parts.append("out of reach even with a perfect reference: " + ", ".join(out))
    return "; ".join(parts) + "."


def _assumptions(case) -> tuple:
    from gravalign.realins import GRAVITY_OF_VARIANT

    p = case.prior
    return (
        f"model variant {case.variant}: the INS computes gravity at its own position "
        f"(mechanisation {GRAVITY_OF_VARIANT.get(case.variant, '?')!r}), as a real INS can",
        "a fixed base; g constant over the run (a tide model subtracted: the chapter's tide tables give what "
        "is left); the central field on a sphere (the latitude decides; the longitude does not enter)",
        "gyro and accelerometer errors: eq. (6)'s first-order Gauss-Markov processes with the datasheet's "
        "bias instability as their sigma and its correlation time; scale factors as random constants; "
        "no accelerometer velocity random walk",
        f"the prior ({p.init}): position {p.dq:g} m, velocity {p.dp:g} m/s, attitude {p.beta / ARCSEC:.3g}″, "
        f"gravity {p.g / MGAL:.3g} mGal; a component marked prior-limited is the prior's echo, not a result",
        "the attitude reference's white error is designed; its tie, mount and Gauss-Markov error are the datasheet's",
        "the Monte Carlo: the nonlinear INS with every error source realised, reset by its filter each step "
        "(a closed loop), its initial errors drawn from the prior",
    )


def _designs(rep: DesignReport) -> list:
    """The designs in the order of the schedules asked for (a stored report's dict is sorted)."""
    return [rep.designs[s] for s in rep.inputs["schedules"] if s in rep.designs]


def _sources(d: dict) -> list:
    """(name, sigma) of a design's sources in the order of :data:`gravalign.case.ERROR_SOURCES`."""
    from gravalign.case import ERROR_SOURCES

    src = d["solution"]["setup"]["sources"]
    return [(k, src[k]) for k in ERROR_SOURCES if k in src]


def _lines(rep: DesignReport, md: bool, level: int = 1) -> list:
    """The report's content as Markdown lines or HTML fragments (one source for both)."""
    from gravalign.case import source_value_text

    esc = (lambda s: s) if md else html.escape
    out = []

    def h(depth, text):
        n = depth + level - 1
        out.append(("#" * n + " " + text) if md else f"<h{n}>{esc(text)}</h{n}>")

    def p(text):
        out.append(text + "\n" if md else f"<p>{esc(text)}</p>")

    def table(head, rows):
        if md:
            out.append("| " + " | ".join(h_.replace("|", "/") for h_ in head) + " |")
            out.append("|" + "---|" * len(head))
            out.extend("| " + " | ".join(str(c).replace("|", "/") for c in r) + " |" for r in rows)
            out.append("")
        else:
            out.append(
                '<div class="scroll"><table><thead><tr>'
                + "".join(f"<th>{esc(x)}</th>" for x in head)
                + "</tr></thead><tbody>"
            )
            out.extend("<tr>" + "".join(f"<td>{esc(str(c))}</td>" for c in r) + "</tr>" for r in rows)
            out.append("</tbody></table></div>")

    inp = rep.inputs
    h(1, f"Design report: {inp['datasheet']['name']}")
    p(rep.headline)
    site = inp["site"]
    p(
        f"Site {site['latitude_deg']:g}° latitude, {site['longitude_deg']:g}° longitude, {site['height_m']:g} m; "
        f"target {inp['target_mgal']:g} mGal on g1, g2, g3 after {inp['hours']:g} h (h = {inp['h_s']:g} s); "
        f"every stated error ×{1 + inp['margin']:g} at once for the answer."
    )
    rows = []
    for d in _designs(rep):
        s, mc = d["solution"], d["monte_carlo"]
        room = {k: v for k, v in s["headroom"].items() if k != "reference"}
        tight = min(room, key=room.get) if room else None
        rows.append(
            (
                d["label"],
                "out of reach" if not s["reachable"] else f"{s['stated_sigma_arcsec']:.3g}",
                s["limiting"],
                "—" if s["limiting_source"] is None else s["limiting_source"],
                "—" if tight is None else _fmt_factor(room[tight]),
                ("—" if not s["reachable"] else {None: "not evaluated", True: "yes", False: "no"}[s["knife_edge"]]),
                "—" if mc is None else mc["verdict"].split(":")[0],
            )
        )
    table(
        (
            "schedule",
            "reference σ (″, stated)",
            "limiting component",
            "limit",
            "its headroom ×",
            "knife edge",
            "Monte Carlo",
        ),
        rows,
    )
    if not md:
        out.append("<figure>{svg}</figure>")
        out.append(
            "<figcaption>Claimed σ (bars) and the actual RMS error of the nonlinear Monte Carlo with its "
            "99 % interval (points), per schedule and component; dashed: the target.</figcaption>"
        )
    for d in _designs(rep):
        s = d["solution"]
        h(2, d["label"])
        p(d["sentence"])
        if d["monte_carlo_sentence"]:
            p(d["monte_carlo_sentence"])
        if d.get("tradeoff_sentence"):
            p(d["tradeoff_sentence"])
        rows = []
        for k, v in _sources(d):
            room = s["headroom"].get(k)
            share = s["removal_share"].get(k)
            rows.append(
                (
                    k,
                    source_value_text(k, v),
                    "" if share is None else f"{share:.2g}",
                    "" if room is None else ("≥ 1000" if room >= 1e3 else _fmt_factor(room)),
                )
            )
        table(("error source", "σ at the answer", "removal share", "headroom ×"), rows)
    if not md and any(d.get("tradeoff") for d in rep.designs.values()):
        out.append("<!--trades-->")
        out.append(
            "<figcaption>The reference's largest white σ against each reachable design's limiting source, "
            "each point a root of the design solver, with the stated errors.</figcaption>"
        )
    h(2, "Assumptions that decide the answers")
    for a in rep.assumptions:
        out.append(f"- {a}" if md else f"<p class='a'>• {esc(a)}</p>")
    out.append("" if md else "")
    h(2, "Inputs and how to regenerate")
    p(f"Datasheet sha256 {inp['datasheet']['sha256']}; gravalign {rep.version}.")
    table(
        ("field", "as written", "SI"),
        [(k, v, f"{inp['datasheet']['si'][k]}") for k, v in inp["datasheet"]["as_written"].items()],
    )
    out.append(f"```\n{rep.command}\n```" if md else f"<pre>{esc(rep.command)}</pre>")
    return out


def _svg(fig) -> str:
    """A matplotlib figure as SVG text without its XML header (deterministic: no date, fixed ids)."""
    import io

    import matplotlib.pyplot as plt

    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    plt.close(fig)
    svg = buf.getvalue()
    return svg[svg.index("<svg") :]


def _trade_svg(rep: DesignReport) -> str:
    """The trade-off curves of the reachable designs (:func:`gravalign.figures.tradeoff_plot`), SVG."""
    import matplotlib

    from gravalign.figures import tradeoff_plot
    from gravalign.realins import TradeOff

    svgs = []
    with matplotlib.rc_context({"svg.hashsalt": "gravalign", "svg.fonttype": "none"}):
        for d in _designs(rep):
            t = d.get("tradeoff")
            if not t or not t["values"]:
                continue
            nan = float("nan")
            tr = TradeOff(
                t["source"],
                tuple(t["values"]),
                tuple(nan if a is None else a for a in t["attitude_sigma"]),
                nan if t["largest"] is None else t["largest"],
                t["target"],
                {"rotation": d["label"]},
            )
            svgs.append(_svg(tradeoff_plot({d["label"]: tr})))
    return "".join(svgs)


def _figure_svg(rep: DesignReport) -> str:
    """Claimed sigma against the Monte Carlo's RMS, as an inline SVG (deterministic bytes)."""
    import matplotlib
    import matplotlib.pyplot as plt

    with matplotlib.rc_context({"svg.hashsalt": "gravalign", "svg.fonttype": "none"}):
        fig, ax = plt.subplots(figsize=(6.4, 3.2))
        x = 0
        ticks, labels = [], []
        for d in _designs(rep):
            s, mc = d["solution"], d["monte_carlo"]
            for i, n in enumerate(("g1", "g2", "g3")):
                ax.bar(x, s["sigma_g"][i] / MGAL if s["reachable"] else 0, color="#9ab", width=0.8)
                if mc is not None:
                    lo, hi = mc["rms_interval_99"][i]
                    ax.errorbar(
                        x,
                        mc["rms"][i] / MGAL,
                        yerr=[[(mc["rms"][i] - lo) / MGAL], [(hi - mc["rms"][i]) / MGAL]],
                        fmt="o",
                        color="k",
                        ms=3,
                    )
                ticks.append(x)
                labels.append(f"{n}\n{d['label']}" if i == 1 else n)
                x += 1
            x += 0.6
        ax.axhline(rep.inputs["target_mgal"], ls="--", color="C3")
        ax.set_xticks(ticks, labels, fontsize=7)
        ax.set_ylabel("σ of g (mGal)")
        fig.tight_layout()
        return _svg(fig)


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 60rem; margin: 0 auto; padding: 0.8rem; line-height: 1.45; }}
.scroll {{ overflow-x: auto; }}
table {{ border-collapse: collapse; font-size: 0.9rem; }}
th, td {{ border: 1px solid #ccc; padding: 0.2rem 0.4rem; text-align: left; }}
figure svg {{ max-width: 100%; height: auto; }}
pre {{ white-space: pre-wrap; word-break: break-all; background: #f4f4f4; padding: 0.5rem; }}
p {{ overflow-wrap: anywhere; }} td {{ overflow-wrap: break-word; }}
@media print {{ figure, table, pre {{ break-inside: avoid; }} .scroll {{ overflow: visible; }} }}
</style></head>
<body>
{body}
</body></html>
"""
