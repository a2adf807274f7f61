"""Which assumption decides the real-INS answer: the recommended design under each change, one at a time.

The recommended design is the one the design solver (:func:`gravalign.realins.solve_attitude_sigma`)
answers for: model ``derived-gradient``, the rotation ``z180x180:30min``, an attitude reference of
the solved white sigma (no bias), the paper's sensors and its independent prior, 24 h, target
0.1 mGal.  Its sigma(g_h) = max(sigma(g1), sigma(g2)) and sigma(g3) at the horizon are the baseline
(by construction the solver's check value at the root).  :func:`sensitivity` then changes one
assumption at a time (:data:`SENSITIVITY_CASES`) and runs the filter again; the unmodelled
tide is not a sigma but a bias of the estimate (:func:`gravalign.realins.tide_effect`); each sigma
also carries its prior-limited mark (the same run with the initial-condition prior x
:data:`~gravalign.kalman.PRIOR_SCALE` in variance, :func:`gravalign.kalman.marks_from_runs`).

Units: SI (m/s^2, rad) in the fields; ``as_dict`` adds mGal.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gravalign._params import Experiment, check_experiment
from gravalign._prior import Prior
from gravalign.aids import Aid
from gravalign.case import G_NAMES, Case
from gravalign.imu_errors import ImuErrors
from gravalign.realins._solver import solve_attitude_sigma
from gravalign.realins._tide_effect import tide_effect
from gravalign.table import Table
from gravalign.units import ARCSEC, DEG_PER_RTH, MGAL, PPM
from gravalign.validation import check_flag, check_positive, check_range

#: (key, label, what changes): the one-at-a-time changes of :func:`sensitivity`
SENSITIVITY_CASES = (
    ("baseline", "baseline (solved design)", {}),
    ("consistent", "prior consistent (INS set at the GNSS fix)", {"prior": Prior(init="consistent")}),
    ("dq0x10", "prior σ0(δq) ×10 (100 m)", {"prior": Prior(dq=100.0)}),
    ("accel_sf", "accelerometer scale factor 1 ppm", {"imu": ImuErrors(accel_scale=1 * PPM)}),
    ("gyro_sf", "gyro scale factor 1 ppm (turn jumps on)", {"imu": ImuErrors(gyro_scale=1 * PPM)}),
    (
        "gyro_sf_nojump",
        "gyro scale factor 1 ppm, no turn jumps",
        {"imu": ImuErrors(gyro_scale=1 * PPM, turn_jumps=False)},
    ),
    (
        "gyro_sf_turn",
        "gyro scale factor 1 ppm, its own 1 ppm at turn rates",
        {"imu": ImuErrors(gyro_scale=1 * PPM, turn_scale=1 * PPM)},
    ),
    ("mount", "reference mount bias 5″ (turns with the IMU)", {"mount": 5 * ARCSEC}),
    ("tie", "reference frame tie 0.1″ (fixed to the Earth)", {"tie": 0.1 * ARCSEC}),
    ("arw", "gyro ARW 0.001°/√h", {"imu": ImuErrors(arw=0.001 * DEG_PER_RTH)}),
    ("gnss_markov", "GNSS Gauss-Markov 0.3 m / 30 min", {"imu": ImuErrors(gnss_sigma=0.3, gnss_tau=1800.0)}),
    ("gnss_velocity", "GNSS velocity noise 0.01 m/s", {"imu": ImuErrors(gnss_velocity=0.01)}),
    ("wgs84", "WGS-84 site (radius, GM, ω of the ellipsoid)", {"wgs84": True}),
)
#: the keys of :data:`SENSITIVITY_CASES`, in order
SENSITIVITY_KEYS = tuple(k for k, _, _ in SENSITIVITY_CASES)


@dataclass(frozen=True)
class SensitivityBar:
    """One changed assumption and what it does at the horizon.

    Attributes
    ----------
    key, label : str
        Identifier and what the figure shows.
    sigma_h, sigma_v : float
        max(sigma(g1), sigma(g2)) and sigma(g3), m/s^2 (NaN for a bias-only bar).
    prior_limited_h, prior_limited_v : bool
        True where that sigma is the prior's echo, not a result.
    bias_h, bias_v : float
        Bias-only bars (the tide): max ``|error of g1, g2|`` and ``|error of g3|`` at the horizon, m/s^2
        (NaN for a sigma bar).
    """

    key: str
    label: str
    sigma_h: float
    sigma_v: float
    prior_limited_h: bool = False
    prior_limited_v: bool = False
    bias_h: float = float("nan")
    bias_v: float = float("nan")

    @property
    def is_bias(self) -> bool:
        """True for a bar that is an estimate bias, not a sigma."""
        return bool(np.isfinite(self.bias_h))

    def as_dict(self) -> dict:
        """JSON-ready fields, with mGal."""
        d = {
            k: getattr(self, k)
            for k in ("key", "label", "sigma_h", "sigma_v", "prior_limited_h", "prior_limited_v", "bias_h", "bias_v")
        }
        d.update({f"{k}_mgal": getattr(self, k) / MGAL for k in ("sigma_h", "sigma_v", "bias_h", "bias_v")})
        return d


@dataclass(frozen=True)
class Sensitivity:
    """The recommended design and each one-at-a-time change (:func:`sensitivity`).

    Attributes
    ----------
    bars : tuple of SensitivityBar
        The baseline first, then :data:`SENSITIVITY_CASES` in order, the tide last.
    attitude_sigma : float
        The design's reference white sigma, rad.
    target : float
        m/s^2.
    solver_sigma_g : (3,) tuple or None
        sigma(g1..3) the solver reported at its root (None when the sigma was given).
    setup : dict
        variant, rotation, hours, latitude, h.
    """

    bars: tuple
    attitude_sigma: float
    target: float
    solver_sigma_g: tuple | None
    setup: dict = field(default_factory=dict)

    def words(self, tol: float = 0.05) -> str:
        """What each changed assumption does, in words generated from the bars: those that leave
        both sigmas within ``tol`` of the baseline, and each other one with its factor on
        sigma(g_h) and sigma(g3), whether it still meets the target, and any prior-limited mark.

        Parameters
        ----------
        tol : float
            Relative change counted as "at the baseline", in (0, 1).

        Returns
        -------
        str
            Markdown.
        """
        base = self.bar("baseline")
        same, moved = [], []
        for b in self.bars:
            if b.key == "baseline" or b.is_bias:
                continue
            fh, fv = b.sigma_h / base.sigma_h, b.sigma_v / base.sigma_v
            marks = [n for n, m in (("σ(g_h)", b.prior_limited_h), ("σ(g3)", b.prior_limited_v)) if m]
            if abs(fh - 1) <= tol and abs(fv - 1) <= tol and not marks:
                same.append(b.label)
                continue
            meets = max(b.sigma_h, b.sigma_v) <= self.target
            txt = (
                f"{b.label}: σ(g_h) ×{fh:.3g}, σ(g3) ×{fv:.3g} "
                f"({b.sigma_h / MGAL:.3g} and {b.sigma_v / MGAL:.3g} mGal, "
                + ("still meets the target" if meets else "**misses the target**")
                + (f"; {' and '.join(marks)} prior-limited" if marks else "")
                + ")"
            )
            moved.append(txt)
        out = ""
        if same:
            out += f"Within {100 * tol:.0f} % of the baseline on both σ: {'; '.join(same)}. "
        if moved:
            out += "Beyond it: " + "; ".join(moved) + "."
        return out.strip()

    def bar(self, key: str) -> SensitivityBar:
        """The bar of ``key`` (one of :data:`SENSITIVITY_KEYS` or ``"tide"``)."""
        for b in self.bars:
            if b.key == key:
                return b
        raise ValueError(f"key must be one of {[b.key for b in self.bars]}, got {key!r}")

    def as_dict(self) -> dict:
        """JSON-ready fields (the reference sigma also in arcsec)."""
        return {
            "bars": [b.as_dict() for b in self.bars],
            "attitude_sigma_rad": self.attitude_sigma,
            "attitude_sigma_arcsec": self.attitude_sigma / ARCSEC,
            "target": self.target,
            "target_mgal": self.target / MGAL,
            "solver_sigma_g": None if self.solver_sigma_g is None else list(self.solver_sigma_g),
            "setup": self.setup,
        }

    def table(self) -> Table:
        """One row per bar: sigma (or bias) in mGal, one number per cell, '(prior)' marked."""

        def cell(x, lim):
            return "" if not np.isfinite(x) else f"{x / MGAL:.3g}" + (" (prior)" if lim else "")

        return Table(
            ("assumption changed", "σ(g_h) mGal", "σ(g3) mGal", "tide bias g_h mGal", "tide bias g3 mGal"),
            [
                (
                    b.label,
                    cell(b.sigma_h, b.prior_limited_h),
                    cell(b.sigma_v, b.prior_limited_v),
                    cell(b.bias_h, False),
                    cell(b.bias_v, False),
                )
                for b in self.bars
            ],
        )

    def markdown(self) -> str:
        """:meth:`table` as Markdown."""
        return self.table().markdown()


def case_run(
    exp: Experiment,
    key: str,
    attitude_sigma: float,
    rotation="z180x180:30min",
    variant: str = "derived-gradient",
    hours: float = 24.0,
    marks: bool = True,
):
    """sigma(g1..3) at ``hours`` of the design with one change, and their prior-limited marks.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, step h.
    key : str
        One of :data:`SENSITIVITY_KEYS`.
    attitude_sigma : float
        Reference white sigma, rad.
    rotation : str or None
        Indexing schedule.
    variant : str
        Model variant.
    hours : float
        Horizon, h.
    marks : bool
        Also run with the scaled prior (the marks; twice the time).

    Returns
    -------
    sigma_g : (3,) array
        m/s^2.
    limited : (3,) tuple of bool
        Prior-limited marks (all False without ``marks``).
    """
    check_experiment(exp)
    if not isinstance(key, str) or key not in SENSITIVITY_KEYS:
        raise ValueError(f"key must be one of {SENSITIVITY_KEYS}, got {key!r}")
    marks = check_flag("marks", marks)
    attitude_sigma = check_range("attitude_sigma", attitude_sigma, 1e-12, 1.0)
    change = next(c for k, _, c in SENSITIVITY_CASES if k == key)
    if change.get("wgs84"):
        from gravalign.gravity import normal_experiment

        exp = normal_experiment(exp.site.latitude, h=exp.h, sensors=exp.sensors, gnss=exp.gnss)
    aid = Aid("attitude", attitude_sigma, change.get("tie", 0.0), change.get("mount", 0.0))
    prior, imu = change.get("prior") or Prior(), change.get("imu") or ImuErrors()
    case = Case(exp=exp, variant=variant, rotation=rotation, aids=(aid,), imu=imu, prior=prior, hours=hours)
    done = case.run()
    s = done.sigma_g
    if not marks:
        return s, (False, False, False)
    lim = case.prior_marks(done)
    return s, tuple(lim[n] for n in G_NAMES)


def _case(args):
    return case_run(*args)


def _tide(args):
    exp, rotation, variant, hours, aid = args
    return tide_effect(exp, variant, rotation, (aid,), hours).final_error


def sensitivity(
    exp: Experiment | None = None,
    rotation="z180x180:30min",
    variant: str = "derived-gradient",
    hours: float = 24.0,
    target: float = 1e-6,
    attitude_sigma: float | None = None,
    marks: bool = True,
    tide: bool = True,
    executor=None,
) -> Sensitivity:
    """The recommended design's sigma(g_h), sigma(g3) under each assumption changed one at a time.

    Parameters
    ----------
    exp : Experiment, optional
        Default :meth:`gravalign.Experiment.paper` (its sensors, 45 deg, h = 20 s).
    rotation : str or None
        Indexing schedule of the design.
    variant : str
        Model variant.
    hours : float
        Horizon, h, > 0.
    target : float
        Target on sigma(g1..3), m/s^2, in (0, 1].
    attitude_sigma : float, optional
        The design's reference white sigma, rad; default: the design solver's root for
        ``target`` (the baseline then equals the solver's check value).
    marks : bool
        Mark each sigma prior-limited or not (a second run per bar).
    tide : bool
        Add the tide bar (the estimate's bias from an unmodelled solid-Earth tide, 45 deg
        latitude as ``exp``, longitude 0, start 2020-03-01 UTC).
    executor : concurrent.futures.Executor, optional
        Maps the runs (a process pool uses every core).

    Returns
    -------
    Sensitivity
    """
    exp = Experiment.paper() if exp is None else check_experiment(exp)
    marks, tide = check_flag("marks", marks), check_flag("tide", tide)
    hours = check_positive("hours", hours)
    target = check_range("target", target, 1e-15, 1.0)
    solver_g = None
    if attitude_sigma is None:
        sol = solve_attitude_sigma(exp, variant=variant, rotation=rotation, hours=hours, target=target, attribute=False)
        if not sol.reachable:
            raise ValueError(f"target {target / MGAL:g} mGal is out of reach for this design: {sol.note}")
        attitude_sigma, solver_g = sol.attitude_sigma, sol.sigma_g
    attitude_sigma = check_range("attitude_sigma", attitude_sigma, 1e-12, 1.0)
    mp = executor.map if executor is not None else map
    args = [(exp, k, attitude_sigma, rotation, variant, hours, marks) for k in SENSITIVITY_KEYS]
    res = list(mp(_case, args))
    # the horizontal mark is the mark of the larger of sigma(g1), sigma(g2) (the one shown)
    bars = [
        SensitivityBar(k, lab, float(max(s[0], s[1])), float(s[2]), bool(lim[int(np.argmax(s[:2]))]), bool(lim[2]))
        for (k, lab, _), (s, lim) in zip(SENSITIVITY_CASES, res)
    ]
    if tide:
        err = list(mp(_tide, [(exp, rotation, variant, hours, Aid("attitude", attitude_sigma))]))[0]
        bars.append(
            SensitivityBar(
                "tide",
                "unmodelled solid-Earth tide (estimate bias)",
                float("nan"),
                float("nan"),
                bias_h=float(max(abs(err[0]), abs(err[1]))),
                bias_v=float(abs(err[2])),
            )
        )
    rot = rotation if rotation is None or isinstance(rotation, str) else rotation.label
    setup = {"variant": variant, "rotation": rot, "hours": hours, "latitude": exp.site.latitude, "h": exp.h}
    return Sensitivity(
        bars=tuple(bars),
        attitude_sigma=float(attitude_sigma),
        target=float(target),
        solver_sigma_g=solver_g,
        setup=setup,
    )


__all__ = ["SENSITIVITY_CASES", "SENSITIVITY_KEYS", "Sensitivity", "SensitivityBar", "case_run", "sensitivity"]
