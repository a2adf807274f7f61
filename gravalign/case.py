"""One filter case: everything a covariance run of eq. (8) needs, in one frozen object.

A :class:`Case` holds the experiment (site, sensors of eq. (6), GNSS of eq. (4), step h), the
model variant, the indexing schedule, the aids (every field of each: white sigma, frame tie,
mount bias, Gauss-Markov error), the errors of a real IMU and GNSS
(:class:`~gravalign.imu_errors.ImuErrors`), the prior of eq. (3), the horizon and the filter
form.  Every entry point that runs the filter builds its run here -- the command line's
``filter`` and ``design``, the design solver, the sensitivity study, the aid tables, the
budget -- so an error source given to any of them reaches the filter: nothing is rebuilt by
hand elsewhere.

The error sources of a case (:meth:`Case.sources`) are named, so that a study can scale one
(:meth:`Case.scaled`: the margin of a robust design, the headroom of one source) or remove it
(the attribution of a floor to the source that sets it):

=================  ==========================================================  ==========
name               what                                                        unit
=================  ==========================================================  ==========
``gyro``           sigma^v of the gyro errors v, eq. (6)                       rad/s
``accelerometer``  sigma^f of the accelerometer errors f, eq. (6)              m/s^2
``gnss``           sigma^q of the white GNSS position errors, eq. (4)          m
``reference``      white sigma of the attitude reference (``attitude:``)       rad
``tie``            its frame tie, fixed in ox                                  rad
``mount``          its mount bias, in instrument axes                          rad
``markov``         its Gauss-Markov error sigma (correlation time kept)        rad
``azimuth``        white sigma of the azimuth reference (``azimuth:``)         rad
``azimuth_tie``    its frame tie                                               rad
``accel_scale``    accelerometer scale factors (random constants)              --
``gyro_scale``     gyro scale factors (Earth rate; turns too unless below)     --
``turn_scale``     gyro scale factors at turn rates (the turn jumps)           --
``arw``            gyro angle random walk                                      rad/sqrt(s)
``gnss_markov``    Gauss-Markov GNSS position error sigma (tau kept)           m
``gnss_velocity``  white GNSS velocity noise on J^p                            m/s
=================  ==========================================================  ==========

Examples
--------
>>> c = Case(aids=("attitude:1arcsec:mount=5arcsec",), rotation="z180:30min", hours=1.0)
>>> sorted(c.sources())[:4]
['accelerometer', 'gnss', 'gyro', 'mount']
>>> c.with_reference(2e-6).reference.mount == c.reference.mount
True
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass, field, fields, replace

import numpy as np

from gravalign._params import Experiment, Gnss, Sensors, check_experiment
from gravalign._prior import Prior
from gravalign._variants import get_variant
from gravalign.aids import Aid, aided_prior, check_aids
from gravalign.imu_errors import ImuErrors
from gravalign.rotation import model_schedule, parse_rotation
from gravalign.units import ARCSEC, MGAL
from gravalign.validation import check_flag, check_instance, check_positive

__all__ = ["Case", "CaseRun", "ERROR_SOURCES", "G_NAMES", "REMOVED", "design_runs", "source_value_text"]

G_NAMES = ("g1", "g2", "g3")  #: the gravity states of eq. (3)
REMOVED = 1e-3  #: factor on a source's sigma that stands for "removed" (variance x1e-6)

#: name -> (what, unit) of every error source a case can carry (module docstring)
ERROR_SOURCES = {
    "gyro": ("gyro errors sigma^v, eq. (6)", "rad/s"),
    "accelerometer": ("accelerometer errors sigma^f, eq. (6)", "m/s^2"),
    "gnss": ("white GNSS position errors sigma^q, eq. (4)", "m"),
    "reference": ("attitude reference, white sigma per sample", "rad"),
    "tie": ("attitude reference frame tie (fixed in ox)", "rad"),
    "mount": ("attitude reference mount bias (instrument axes)", "rad"),
    "markov": ("attitude reference Gauss-Markov error sigma", "rad"),
    "azimuth": ("azimuth reference, white sigma per sample", "rad"),
    "azimuth_tie": ("azimuth reference frame tie", "rad"),
    "accel_scale": ("accelerometer scale factors", "1"),
    "gyro_scale": ("gyro scale factors (at the Earth rate; at turn rates too unless turn_scale)", "1"),
    "turn_scale": ("gyro scale factors at turn rates (the turn jumps)", "1"),
    "arw": ("gyro angle random walk", "rad/sqrt(s)"),
    "gnss_markov": ("Gauss-Markov GNSS position error sigma", "m"),
    "gnss_velocity": ("white GNSS velocity noise on J^p", "m/s"),
}
#: source -> (aid kind, Aid field) for the sources that live in an aid
_AID_FIELDS = {
    "reference": ("attitude", "sigma"),
    "tie": ("attitude", "bias"),
    "mount": ("attitude", "mount"),
    "markov": ("attitude", "markov"),
    "azimuth": ("azimuth", "sigma"),
    "azimuth_tie": ("azimuth", "bias"),
}
#: source -> ImuErrors field
_IMU_FIELDS = {
    "accel_scale": "accel_scale",
    "gyro_scale": "gyro_scale",
    "turn_scale": "turn_scale",
    "arw": "arw",
    "gnss_markov": "gnss_sigma",
    "gnss_velocity": "gnss_velocity",
}
#: the largest value each source's field accepts (a scaled source is clipped there)
_UPPER = {
    "gyro": 1e-2,
    "accelerometer": 1.0,
    "gnss": 1e3,
    "reference": 1.0,
    "tie": 1.0,
    "mount": 1.0,
    "markov": 1.0,
    "azimuth": 1.0,
    "azimuth_tie": 1.0,
    "accel_scale": 1e-2,
    "gyro_scale": 1e-2,
    "turn_scale": 1e-2,
    "arw": 1e-3,
    "gnss_markov": 1e3,
    "gnss_velocity": 1e3,
}
_LOWER = {"reference": 1e-12, "azimuth": 1e-12}  # white aid sigmas stay > 0
#: the latest covariance runs of cases (keep=False), by case: a solver's bracket, its margin check
#: and its headroom search meet the same case more than once (robust_design: 110 runs of 89
#: cases); a run is a pure function of its frozen case, and its sigmas are read-only
_RUNS: OrderedDict = OrderedDict()
_RUNS_KEPT = 64
_RUNS_LOCK = threading.Lock()  # a thread pool may run cases of one process at once


@dataclass(frozen=True)
class CaseRun:
    """A covariance run of a :class:`Case`.

    Attributes
    ----------
    case : Case
        What was run.
    model : DiscreteModel or ModelSchedule
        The (possibly turning, aided, extended) model of eq. (8).
    P0 : (n, n) array
        Prior covariance, SI^2.
    run : FilterRun
        The run (:func:`gravalign.kalman.covariance_run`).
    """

    case: Case
    model: object
    P0: np.ndarray
    run: object

    @property
    def sigma_g(self) -> np.ndarray:
        """(3,) sigma(g1), sigma(g2), sigma(g3) at the horizon, m/s^2."""
        return self.final(G_NAMES)

    def final(self, names) -> np.ndarray:
        """Final sigmas of the named states, SI (in the order given)."""
        return np.atleast_1d(self.run.sigma_of(*names))

    def sigma_of(self, *names: str, at=None):
        """sigma of the named states at the steps nearest to ``at`` (s; default the horizon):
        as :meth:`gravalign.kalman.FilterRun.sigma_of`.
        """
        return self.run.sigma_of(*names, at=at)


@dataclass(frozen=True)
class Case:
    """One filter case (module docstring).

    Parameters
    ----------
    exp : Experiment
        Site, sensors of eq. (6), white GNSS of eq. (4), step h (default :meth:`gravalign.Experiment.paper`).
    variant : str
        Model variant (default ``"derived-gradient"``, the realisable model; ``exp.variant`` is
        not used).
    rotation : str, RotationSchedule or None
        Indexing schedule (None: a fixed IMU).
    aids : sequence of Aid or str
        Attitude / azimuth references, every field kept (:func:`gravalign.aids.parse_aid`).
    imu : ImuErrors
        Errors of a real IMU and GNSS beyond eq. (6) (default none).
    prior : Prior
        Prior of the states of eq. (3) (default ``Prior()``, the independent prior).
    hours : float
        Horizon T, h, > 0 (rounded up to whole steps h).
    form : str
        Covariance-run form (``"sqrt"`` default; :data:`gravalign.kalman.FORMS`).
    """

    exp: Experiment = field(default_factory=Experiment)
    variant: str = "derived-gradient"
    rotation: object = None
    aids: tuple = ()
    imu: ImuErrors = field(default_factory=ImuErrors)
    prior: Prior = field(default_factory=Prior)
    hours: float = 24.0
    form: str = "sqrt"

    def __post_init__(self) -> None:
        from gravalign.kalman import parse_form

        check_experiment(self.exp)
        if not isinstance(self.variant, str):
            raise ValueError(f"variant must be a variant name (a str), got {self.variant!r:.40}")
        get_variant(self.variant)
        object.__setattr__(self, "rotation", parse_rotation(self.rotation, "rotation"))
        object.__setattr__(self, "aids", check_aids(self.aids, "aids"))
        check_instance("imu", self.imu, ImuErrors, "an ImuErrors (gravalign.imu_errors)")
        check_instance("prior", self.prior, Prior, "a Prior (gravalign.Prior)")
        object.__setattr__(self, "hours", check_positive("hours", self.hours))
        if not isinstance(self.form, str):
            raise ValueError(f"form must be a form name (a str), got {self.form!r:.40}")
        parse_form(self.form)

    # ------------------------------------------------------------------ what it is
    @property
    def steps(self) -> int:
        """Measurement cycles K covering the horizon (rounded up, :func:`gravalign.budget.steps_for_hours`)."""
        from gravalign.budget import steps_for_hours

        return steps_for_hours(self.hours, self.exp.h)

    @property
    def reference(self) -> Aid | None:
        """The attitude reference, or None."""
        return self.aid("attitude")

    def aid(self, kind: str) -> Aid | None:
        """The aid of ``kind`` (``"attitude"``, ``"azimuth"``), or None."""
        return next((a for a in self.aids if a.kind == kind), None)

    @property
    def n_states(self) -> int:
        """Number of states of its model."""
        return (
            (18 if self.exp.dims == 3 else 14) + len(self.imu.state_names) + sum(len(a.bias_names) for a in self.aids)
        )

    def replace(self, **changes) -> Case:
        """A copy with fields changed (checked as the constructor checks them)."""
        allowed = [f.name for f in fields(self)]
        unknown = sorted(set(changes) - set(allowed))
        if unknown:
            raise ValueError(f"unknown case field(s) {', '.join(unknown)}; allowed: {', '.join(allowed)}")
        return replace(self, **changes)

    def with_reference(self, sigma: float) -> Case:
        """The same case with the attitude reference's white sigma set to ``sigma`` (rad) and every
        other field of the reference (tie, mount, Gauss-Markov error) kept; an unbiased reference is
        added when the case has none.
        """
        ref = self.reference
        new = Aid("attitude", sigma) if ref is None else replace(ref, sigma=sigma)
        others = tuple(a for a in self.aids if a.kind != "attitude")
        return self.replace(aids=(new,) + others)

    # ------------------------------------------------------------------ error sources
    def sources(self) -> dict:
        """Name -> sigma of every error source the case carries with a nonzero sigma (SI; the
        largest axis for per-axis values); names and units in :data:`ERROR_SOURCES`.
        """
        out = {
            "gyro": max(self.exp.sensors.sig_v),
            "accelerometer": max(self.exp.sensors.sig_f),
            "gnss": max(self.exp.gnss.sigma_q),
        }
        for name, (kind, attr) in _AID_FIELDS.items():
            a = self.aid(kind)
            if a is not None:
                out[name] = getattr(a, attr)
        for name, attr in _IMU_FIELDS.items():
            out[name] = getattr(self.imu, attr)
        return {k: float(v) for k, v in out.items() if v}

    def scaled(self, factors: dict) -> Case:
        """The case with each named source's sigma multiplied by its factor (clipped to the range
        its field accepts; a white aid sigma stays > 0).

        Parameters
        ----------
        factors : mapping
            Source name (:data:`ERROR_SOURCES`) -> factor >= 0.

        Returns
        -------
        Case
        """
        if not hasattr(factors, "items"):
            raise ValueError(f"factors must map source names to factors, got {factors!r:.60}")
        for k, f in factors.items():
            if k not in ERROR_SOURCES:
                raise ValueError(f"factors: source must be one of {', '.join(ERROR_SOURCES)}, got {k!r:.40}")
            if (
                isinstance(f, (bool, np.bool_))
                or not isinstance(f, (int, float, np.floating, np.integer))
                or not np.isfinite(f)
                or f < 0
            ):
                raise ValueError(f"factors[{k!r}] must be a finite number >= 0, got {f!r:.40}")

        def sc(name, x):
            if name not in factors:
                return x
            v = min(float(x) * float(factors[name]), _UPPER[name])
            return max(v, _LOWER.get(name, 0.0))

        sens, gnss = self.exp.sensors, self.exp.gnss
        exp = self.exp
        if "gyro" in factors or "accelerometer" in factors:
            exp = exp.replace(
                sensors=Sensors(
                    lam_v=sens.lam_v,
                    sig_v=tuple(sc("gyro", s) for s in sens.sig_v),
                    lam_f=sens.lam_f,
                    sig_f=tuple(sc("accelerometer", s) for s in sens.sig_f),
                )
            )
        if "gnss" in factors:
            exp = exp.replace(gnss=Gnss(tuple(sc("gnss", s) for s in gnss.sigma_q)))
        aids = []
        for a in self.aids:
            ch = {
                attr: sc(name, getattr(a, attr))
                for name, (kind, attr) in _AID_FIELDS.items()
                if kind == a.kind and name in factors
            }
            aids.append(replace(a, **ch) if ch else a)
        imu_ch = {
            attr: sc(name, getattr(self.imu, attr))
            for name, attr in _IMU_FIELDS.items()
            if name in factors and getattr(self.imu, attr) is not None
        }
        imu = replace(self.imu, **imu_ch) if imu_ch else self.imu
        return self.replace(exp=exp, aids=tuple(aids), imu=imu)

    # ------------------------------------------------------------------ running it
    def model(self, precision=None):
        """The discrete model of eq. (8) of the case (:func:`gravalign.rotation.model_schedule`)."""
        opts = {"imu": self.imu} if self.imu.any else {}
        rot = None if self.rotation.kind == "none" else self.rotation
        return model_schedule(self.exp, rot, self.aids, precision, variant=self.variant, **opts)

    def covariance(self, names, prior: Prior | None = None) -> np.ndarray:
        """P0 for the state ``names`` of its model: the prior (or ``prior``), the aids' bias and
        Gauss-Markov sigmas, the IMU errors' sigmas (:func:`gravalign.aids.aided_prior`).
        """
        imu = self.imu if self.imu.any else None
        return aided_prior(
            self.exp, names, self.prior if prior is None else prior, self.aids, variant=self.variant, imu=imu
        )

    def check_budget(self, runs: int = 1, keep: bool = False, what: str = "") -> float:
        """Refuse the case before any work when ``runs`` covariance runs of it exceed the limits of
        this machine (:func:`gravalign.budget.check_budget`); the estimated seconds otherwise.
        """
        from gravalign.budget import check_budget
        from gravalign.kalman import estimate_run, parse_form

        row, _ = parse_form(self.form)
        steps = self.steps
        t, mem = estimate_run(self.n_states, 6, steps, self.form, keep and row.float64)
        label = what or (
            f"hours = {self.hours:g} ({steps if steps < 10**9 else float(steps):.4g} steps of "
            f"h = {self.exp.h:g} s) with form {self.form!r}" + (f", {runs} runs" if runs > 1 else "")
        )
        return check_budget(label, runs * t, mem, "ask for a shorter horizon or a longer step h")[0]

    def run(self, keep: bool = False, progress=None) -> CaseRun:
        """The covariance run of the case (checked against the budget first).

        Parameters
        ----------
        keep : bool
            Keep P and the gains (:func:`gravalign.kalman.filter_data`).
        progress : callable, optional
            ``progress(done, total)``, passed to the run.

        Returns
        -------
        CaseRun
        """
        from gravalign.kalman import covariance_run

        keep = check_flag("keep", keep)
        self.check_budget(keep=keep)
        again = not keep and progress is None
        if again:
            with _RUNS_LOCK:
                if self in _RUNS:
                    _RUNS.move_to_end(self)
                    return _RUNS[self]
        m = self.model()
        P0 = self.covariance(m.state_names)
        kw = {"progress": progress} if progress is not None else {}
        done = CaseRun(self, m, P0, covariance_run(m, P0, self.steps, form=self.form, keep=keep, **kw))
        if again:
            done.P0.flags.writeable = False
            done.run.sigma.flags.writeable = False
            with _RUNS_LOCK:
                _RUNS[self] = done
                while len(_RUNS) > _RUNS_KEPT:
                    _RUNS.popitem(last=False)
        return done

    def prior_marks(self, done: CaseRun | None = None, names=G_NAMES) -> dict:
        """Name -> True where that final sigma is the prior's echo (:mod:`gravalign.kalman`'s
        prior-limited mark: the same case with the initial-condition prior x sqrt(PRIOR_SCALE)).
        """
        from gravalign.kalman import PRIOR_SCALE, covariance_run, marks_from_runs

        done = self.run() if done is None else done
        Ps = self.covariance(done.model.state_names, self.prior.scaled(np.sqrt(PRIOR_SCALE)))
        s2 = covariance_run(done.model, Ps, self.steps, form=self.form)
        idx = {nm: i for i, nm in enumerate(done.run.state_names)}
        lim = marks_from_runs(list(names), done.final(names), np.array([s2.sigma[-1, idx[n]] for n in names])).limited
        return {n: bool(lim[n]) for n in names}

    # ------------------------------------------------------------------ what it says
    def setup(self) -> dict:
        """JSON-ready echo of every field (angles also in arcsec)."""
        s, g = self.exp.sensors, self.exp.gnss
        return {
            "variant": self.variant,
            "rotation": self.rotation.label,
            "rotation_kind": self.rotation.kind,
            "rotation_dwell": self.rotation.dwell,
            "aids": [a.label for a in self.aids],
            "aid_fields": [
                {k: getattr(a, k) for k in ("kind", "sigma", "bias", "mount", "markov", "markov_tau")}
                for a in self.aids
            ],
            "imu_errors": {f.name: getattr(self.imu, f.name) for f in fields(self.imu)},
            "imu_label": self.imu.label,
            "prior": {f.name: getattr(self.prior, f.name) for f in fields(self.prior)},
            "hours": self.hours,
            "steps": self.steps,
            "form": self.form,
            "latitude": self.exp.site.latitude,
            "radius": self.exp.site.radius,
            "earth_rate": self.exp.site.earth_rate,
            "gm": self.exp.site.gm,
            "h": self.exp.h,
            "dims": self.exp.dims,
            "sensors": {"lam_v": list(s.lam_v), "sig_v": list(s.sig_v), "lam_f": list(s.lam_f), "sig_f": list(s.sig_f)},
            "sigma_q": list(g.sigma_q),
        }

    @classmethod
    def from_setup(cls, setup: dict) -> Case:
        """The case whose :meth:`setup` is ``setup`` (a study file's per-point record): every
        field rebuilt and checked as the constructor checks it.

        Parameters
        ----------
        setup : dict
            As :meth:`setup` returns it (e.g. read back from JSON).

        Returns
        -------
        Case
        """
        from gravalign._params import Site

        if not isinstance(setup, dict):
            raise ValueError(f"setup must be a dict (Case.setup()), got {type(setup).__name__}")
        try:
            sn = setup["sensors"]
            exp = Experiment(
                site=Site(
                    latitude=setup["latitude"], earth_rate=setup["earth_rate"], radius=setup["radius"], gm=setup["gm"]
                ),
                sensors=Sensors(
                    lam_v=tuple(sn["lam_v"]),
                    sig_v=tuple(sn["sig_v"]),
                    lam_f=tuple(sn["lam_f"]),
                    sig_f=tuple(sn["sig_f"]),
                ),
                gnss=Gnss(tuple(setup["sigma_q"])),
                h=setup["h"],
                dims=setup["dims"],
            )
            aids = tuple(Aid(**a) for a in setup["aid_fields"])
            imu = ImuErrors(**setup["imu_errors"])
            prior = Prior(**setup["prior"])
            from gravalign.rotation import RotationSchedule

            rot = RotationSchedule(setup["rotation_kind"], setup["rotation_dwell"])
            return cls(
                exp=exp,
                variant=setup["variant"],
                rotation=rot,
                aids=aids,
                imu=imu,
                prior=prior,
                hours=setup["hours"],
                form=setup["form"],
            )
        except (KeyError, TypeError) as exc:
            raise ValueError(f"setup is not a Case.setup() record ({type(exc).__name__}: {exc})") from None

    def describe(self) -> str:
        """One line: schedule, aids, IMU errors, prior, horizon."""
        parts = [self.variant, f"rotation {self.rotation.label}"]
        parts += [a.label for a in self.aids] or ["GNSS only"]
        if self.imu.label:
            parts.append(self.imu.label)
        parts += [f"{self.prior.init} prior", f"{self.hours:g} h"]
        return ", ".join(parts)


def design_runs(n_sources: int, attribute: bool = True, headroom: bool = False) -> int:
    """Covariance runs a design solve is estimated to make: ~12 for the root and its checks, one
    per source for the removal shares and one for the knife-edge test, ~6 more per source for the
    headroom (the one estimate of a solve: the solver, the command line and the sweeps use it; here, so that
    the command line refuses a solve before the solver is imported).

    Parameters
    ----------
    n_sources : int
        Error sources of the case (the reference counted).
    attribute, headroom : bool
        As :func:`gravalign.realins.solve_attitude_sigma`.

    Returns
    -------
    int
    """
    return 12 + (2 * n_sources if attribute else 0) + (7 * n_sources if headroom else 0)


def source_value_text(name: str, value: float) -> str:
    """A source's sigma in the unit a reader thinks in (arcsec, mGal, ppm, deg/h, m)."""
    from gravalign.units import DEG_PER_HOUR, DEG_PER_RTH, PPM

    unit = ERROR_SOURCES[name][1]
    if unit == "rad":
        return f"{value / ARCSEC:.3g}″"
    if name == "accelerometer":
        return f"{value / MGAL:.3g} mGal"
    if name == "gyro":
        return f"{value / DEG_PER_HOUR:.3g}°/h"
    if unit == "1":
        return f"{value / PPM:.3g} ppm"
    if name == "arw":
        return f"{value / DEG_PER_RTH:.3g}°/√h"
    return f"{value:.3g} {unit}"
