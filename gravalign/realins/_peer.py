"""An independent strapdown mechanisation (``inu``, PyPI; a test-only peer) on a stationary IMU,
against the linear predictions of the model variants.

``inu`` integrates latitude, longitude, height, NED velocity and attitude on the WGS-84 ellipsoid
with Somigliana gravity evaluated at its own computed position -- the ``computed`` mechanisation
of :mod:`gravalign.simulation`.  The IMU's ideal outputs at rest come from inu's inverse
mechanisation; one error at a time is then injected and inu's position and velocity errors are
compared with ``H expm(F t) x0`` of each variant.  inu's error is the perturbed run minus the
error-free run on the same samples (its inverse mechanisation is not exact to the last bit, and the
unstable vertical channel would amplify that over hours).

Mapping of states (inu: NED, body = NED at rest; this model: ox = ENU, ``T`` = NED -> ENU):

* accelerometer bias b (body, m/s^2): measured minus true specific force -> ``f = T b``;
* gyro bias b (body, rad/s): measured minus true rate -> ``v = T b``;
* initial attitude error: inu starts from rpy0 while the truth is level and north; the computed
  frame is C = T Ĉ^n_b T^T (Ĉ^n_b = rpy_to_dcm(rpy0)^T), so ``beta0 = rotvec(C)``.  inu starts
  with its position and velocity right, so this model's dq0, dp0 (errors in the *computed* axes)
  are those that make J^q(0) = J^p(0) = 0: ``dq0 = Q beta0``, ``dp0 = -c W beta0`` (c the variant's
  sign of W beta in J^p);
* position error (E, N, U) = (dlon (N_e + h) cos(lat), dlat (M_e + h), dh) <-> J^q = q^ - q;
* velocity error T vne <-> J^p - w x J^q (ground velocity p - w x q).

The spherical model is matched to inu's site: radius sqrt(M_e N_e), GM = g_Somigliana R^2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from gravalign._frames import STATE_NAMES_3D, fixed_base_vectors, skew
from gravalign._model import continuous_model
from gravalign._optional import optional_import
from gravalign._params import Experiment
from gravalign._variants import VARIANTS
from gravalign.budget import check_budget, steps_for_hours
from gravalign.gravity import normal_field
from gravalign.simulation import SensorErrors, simulate
from gravalign.table import Table
from gravalign.validation import RANGES, check_choices, check_count, check_flag, check_positive, check_range

T_NED_ENU = np.array([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]])
#: case -> (kind, value in inu's body axes NED); the component compared
PEER_CASES = {
    "tilt": ("rpy", (2e-5, 0.0, 0.0)),
    "accelerometer bias": ("f", (1e-5, 0.0, 0.0)),
    "gyro bias": ("w", (0.0, 5e-9, 0.0)),
}


def _radii(lat):
    inu = optional_import("inu", "the inu peer (gravalign.realins)")
    s2 = np.sin(lat) ** 2
    M = inu.A_E * (1 - inu.E2) / (1 - inu.E2 * s2) ** 1.5
    N = inu.A_E / np.sqrt(1 - inu.E2 * s2)
    return M, N


def _peer_checks(hours, latitude, dt, every, cases, runs):
    """The peer runs' common arguments checked (USAGE.md's ranges), their step count within the
    budget: ~30 us a step of inu's mechanisation, ``runs`` runs a case, ~40 doubles a step.
    """
    latitude = check_range("latitude", latitude, *RANGES["latitude"])
    dt = check_range("dt", dt, *RANGES["h"])
    hours = check_positive("hours", hours)
    cases = check_choices("cases", cases, tuple(PEER_CASES))
    steps = steps_for_hours(hours, dt)
    every = check_count("every", every, minimum=1, maximum=max(1, steps))
    check_budget(
        f"hours = {hours:g} at dt = {dt:g} s ({steps} steps, {len(cases)} cases)",
        30e-6 * steps * (1 + runs * len(cases)),
        8.0 * 40 * (steps + 1),
        "ask for fewer hours or a longer dt",
    )
    return hours, latitude, dt, every, cases, steps


def matched_experiment(latitude: float = 45.0) -> Experiment:
    """The spherical model matched to inu's ellipsoid at a latitude (deg).

    Parameters
    ----------
    latitude : float
        deg.

    Returns
    -------
    Experiment
        The paper's experiment with radius sqrt(M N) (m), inu's Earth rate (rad/s) and GM
        (m^3/s^2) giving inu's Somigliana gravity there.
    """
    inu = optional_import("inu", "the inu peer (gravalign.realins)")
    latitude = check_range("latitude", latitude, *RANGES["latitude"])
    lat = np.radians(latitude)
    M, N = _radii(lat)
    R = float(np.sqrt(M * N))
    g = float(np.linalg.norm(inu.somigliana(np.array([lat, 0.0, 0.0]))))
    return Experiment.paper(latitude=latitude, radius=R, earth_rate=float(inu.W_EI), gm=g * R**2)


@dataclass(frozen=True)
class PeerComparison:
    """inu's errors and the linear predictions (ENU, SI).

    Attributes
    ----------
    t : (K,) array
        Times, s.
    cases : tuple of str
        Keys of ``PEER_CASES``.
    peer_dq, peer_dv : dict
        Case -> (K, 3) inu position / velocity errors, m, m/s.
    linear_dq, linear_dv : dict
        Case -> {variant: (K, 3)}, m, m/s.
    rel_error : dict
        Case -> {variant: max ``|linear - inu|`` / max ``|inu|``} (horizontal position).
    rel_error_v : dict
        The same for the horizontal velocity.
    component : dict
        Case -> index of the horizontal component driven most.
    x0 : dict
        Case -> the 18-vector of the mapped error, SI.
    """

    t: np.ndarray
    cases: tuple
    peer_dq: dict
    peer_dv: dict
    linear_dq: dict
    linear_dv: dict
    rel_error: dict
    rel_error_v: dict
    component: dict
    x0: dict

    def table(self) -> Table:
        """Largest horizontal position / velocity error relative to inu's, per case and variant.

        Returns
        -------
        Table
            Per variant, one column for δq and one for δv (one number per cell).
        """
        vs = list(next(iter(self.rel_error.values())))
        head = ("error injected",) + tuple(h for v in vs for h in (f"`{v}` δq", f"`{v}` δv"))
        rows = [
            (c,) + tuple(x for v in vs for x in (f"{self.rel_error[c][v]:.2g}", f"{self.rel_error_v[c][v]:.2g}"))
            for c in self.cases
        ]
        return Table(head, rows)

    def markdown(self) -> str:
        """:meth:`table` as Markdown.

        Returns
        -------
        str
            A Markdown table.
        """
        return self.table().markdown()


def inu_comparison(
    hours: float = 2.0,
    latitude: float = 45.0,
    dt: float = 1.0,
    every: int = 60,
    variants=("derived", "derived-gradient", "derived-tilt"),
    cases=tuple(PEER_CASES),
    height_aided: bool = False,
) -> PeerComparison:
    """Run inu with each single error for ``hours`` and compare (see the module docstring).

    ``height_aided`` gives inu the true height (its ``hae_t`` override) and compares with the 2D
    models (dq3, dp3, g3, f3 deleted: a vertical channel held by an external height); otherwise the
    3D models, whose unstable vertical channel (e^(sqrt(2) w_s t)) amplifies every difference of
    the vertical forcing, e.g. the latitude dependence of inu's normal gravity that the central
    field of this model lacks.

    Parameters
    ----------
    hours : float
        Horizon, h.
    latitude : float
        deg.
    dt : float
        inu's step, s.
    every : int
        Keep every ``every``-th sample.
    variants : sequence of str
        Linear model variants compared.
    cases : sequence of str
        Keys of ``PEER_CASES`` (the single errors injected).
    height_aided : bool
        True height given to inu, 2D models.

    Returns
    -------
    PeerComparison
        (K, 3) errors per case, K = samples kept.
    """
    inu = optional_import("inu", "the inu peer (gravalign.realins)")
    r3f = optional_import("r3f", "the inu peer (gravalign.realins)")
    from scipy.spatial.transform import Rotation

    hours, latitude, dt, every, cases, steps = _peer_checks(hours, latitude, dt, every, cases, 2)
    variants = check_choices("variants", variants, tuple(VARIANTS))
    height_aided = check_flag("height_aided", height_aided)
    lat = np.radians(latitude)
    K = steps + 1
    llh = np.tile([lat, 0.0, 0.0], (K, 1))
    rpy = np.zeros((K, 3))
    fb, wb = inu.mech_inv(llh, rpy, dt)
    exp = matched_experiment(latitude)
    M, N = _radii(lat)
    w = fixed_base_vectors(exp)[0]
    dims = 2 if height_aided else 3
    models = {v: continuous_model(exp, variant=v, dims=dims) for v in variants}
    hae = np.zeros(K) if height_aided else None
    q, p = fixed_base_vectors(exp)[1:]
    Q, W = skew(q), skew(skew(q) @ w)
    base_llh, base_vne, _ = inu.mech(fb, wb, llh[0], np.zeros(3), np.zeros(3), dt, hae_t=hae, show_progress=False)
    idx = np.arange(0, K, every)
    t = idx * dt
    out = {k: {} for k in ("pdq", "pdv", "ldq", "ldv", "rel", "relv", "comp", "x0")}
    for case in cases:
        kind, val = PEER_CASES[case]
        val = np.array(val, dtype=float)
        x0 = np.zeros(18)
        f, wv, rpy0 = fb.copy(), wb.copy(), np.zeros(3)
        if kind == "f":
            f = f + val
            x0[15:18] = T_NED_ENU @ val
        elif kind == "w":
            wv = wv + val
            x0[12:15] = T_NED_ENU @ val
        else:
            rpy0 = val
            Cn = r3f.rpy_to_dcm(rpy0).T  # computed body -> NED
            x0[6:9] = Rotation.from_matrix(T_NED_ENU @ Cn @ T_NED_ENU.T).as_rotvec()
        llh_t, vne_t, _ = inu.mech(f, wv, llh[0], np.zeros(3), rpy0, dt, hae_t=hae, show_progress=False)
        d = llh_t[idx] - base_llh[idx]
        pdq = np.column_stack([d[:, 1] * N * np.cos(lat), d[:, 0] * M, d[:, 2]])
        pdv = (vne_t[idx] - base_vne[idx]) @ T_NED_ENU.T
        ldq, ldv, rel, relv = {}, {}, {}, {}
        for v, m in models.items():
            xv = x0.copy()
            if kind == "rpy":
                xv[0:3] = Q @ x0[6:9]
                xv[3:6] = -m.variant.jp_beta_sign * (W @ x0[6:9])
            keep = [i for i, nm in enumerate(STATE_NAMES_3D) if nm in m.state_names]
            J = np.array([m.H @ scipy.linalg.expm(m.F * tt) @ xv[keep] for tt in t])
            if dims == 2:  # (Jq1, Jq2, Jp1, Jp2) -> 3-vectors, up = 0
                z = np.zeros((len(t), 1))
                J = np.hstack([J[:, :2], z, J[:, 2:4], z])
            ldq[v] = J[:, :3]
            ldv[v] = J[:, 3:] - J[:, :3] @ skew(w).T
            rel[v] = float(np.abs(ldq[v][:, :2] - pdq[:, :2]).max() / np.abs(pdq[:, :2]).max())
            relv[v] = float(np.abs(ldv[v][:, :2] - pdv[:, :2]).max() / np.abs(pdv[:, :2]).max())
        out["pdq"][case], out["pdv"][case], out["ldq"][case], out["ldv"][case] = pdq, pdv, ldq, ldv
        out["rel"][case], out["relv"][case] = rel, relv
        out["comp"][case] = int(np.argmax(np.abs(pdq[:, :2]).max(axis=0)))
        out["x0"][case] = x0
    return PeerComparison(
        t=t,
        cases=tuple(cases),
        peer_dq=out["pdq"],
        peer_dv=out["pdv"],
        linear_dq=out["ldq"],
        linear_dv=out["ldv"],
        rel_error=out["rel"],
        rel_error_v=out["relv"],
        component=out["comp"],
        x0=out["x0"],
    )


@dataclass(frozen=True)
class SimulatorDivergence:
    """inu against the nonlinear simulator (``gravity="computed"``), free-inertial 3D, per field.

    Attributes
    ----------
    t : (K,) array
        Times, s.
    peer_dq : dict
        Case -> (K, 3) inu position errors (ENU), m.
    sim_dq : dict
        Case -> {field: (K, 3)} simulator J^q (ox = ENU), m.
    divergence : dict
        Case -> {field: (K,) running max ``|sim - inu|`` / running max ``|inu|`` over the 3 components}.
    hours_within : dict
        Case -> {field: first time (h) after 10 min where the divergence exceeds ``tol``, or the
        horizon}.
    tol : float
        The threshold of ``hours_within``.
    """

    t: np.ndarray
    peer_dq: dict
    sim_dq: dict
    divergence: dict
    hours_within: dict
    tol: float


def inu_simulator_divergence(
    hours: float = 4.0,
    latitude: float = 45.0,
    dt: float = 1.0,
    every: int = 60,
    cases=tuple(PEER_CASES),
    fields=("central", "normal"),
    tol: float = 0.02,
) -> SimulatorDivergence:
    """How long the nonlinear simulator follows free-inertial inu in 3D, with the central field of the
    matched sphere and with the WGS-84 normal gravitation (:mod:`gravalign.gravity`).

    Both mechanisations evaluate gravity at their own computed position; the errors are injected
    one at a time as in :func:`inu_comparison` (constant sensor biases; a tilt with position and
    velocity right at t = 0, i.e. dq0 = -(C - I) q, dp0 = -(C - I) p, exact).

    Parameters
    ----------
    hours : float
        Horizon, h.
    latitude : float
        Geodetic latitude, deg.
    dt : float
        inu's step, s.
    every : int
        Keep every ``every``-th inu sample (the simulator's output step is ``every * dt``).
    cases : sequence of str
        Keys of :data:`PEER_CASES`.
    fields : sequence of str
        Simulator fields (``"central"``, ``"normal"``).
    tol : float
        Threshold of ``hours_within``.

    Returns
    -------
    SimulatorDivergence
    """
    inu = optional_import("inu", "the inu peer (gravalign.realins)")
    r3f = optional_import("r3f", "the inu peer (gravalign.realins)")
    from scipy.spatial.transform import Rotation

    fields = check_choices("fields", fields, ("central", "normal"))
    hours, latitude, dt, every, cases, _ = _peer_checks(hours, latitude, dt, every, cases, 1 + 2 * len(fields))
    tol = check_positive("tol", tol, maximum=1.0)
    lat = np.radians(latitude)
    K = int(round(hours * 3600 / dt)) + 1
    llh = np.tile([lat, 0.0, 0.0], (K, 1))
    fb, wb = inu.mech_inv(llh, np.zeros((K, 3)), dt)
    exp = matched_experiment(latitude)
    Mr, Nr = _radii(lat)
    base_llh, _, _ = inu.mech(fb, wb, llh[0], np.zeros(3), np.zeros(3), dt, show_progress=False)
    idx = np.arange(0, K, every)
    t = idx * dt
    h_out = every * dt
    w = fixed_base_vectors(exp)[0]
    pdq_all, sdq_all, div_all, within = {}, {}, {}, {}
    for case in cases:
        kind, val = PEER_CASES[case]
        val = np.array(val, dtype=float)
        f, wv, rpy0 = fb.copy(), wb.copy(), np.zeros(3)
        v0, f0, beta0 = np.zeros(3), np.zeros(3), np.zeros(3)
        if kind == "f":
            f = f + val
            f0 = T_NED_ENU @ val
        elif kind == "w":
            wv = wv + val
            v0 = T_NED_ENU @ val
        else:
            rpy0 = val
            Cn = r3f.rpy_to_dcm(rpy0).T
            beta0 = Rotation.from_matrix(T_NED_ENU @ Cn @ T_NED_ENU.T).as_rotvec()
        llh_t, _, _ = inu.mech(f, wv, llh[0], np.zeros(3), rpy0, dt, show_progress=False)
        d = llh_t[idx] - base_llh[idx]
        pdq = np.column_stack([d[:, 1] * Nr * np.cos(lat), d[:, 0] * Mr, d[:, 2]])
        sens = SensorErrors(v=lambda s, v0=v0: v0, f=lambda s, f0=f0: f0)
        C0 = Rotation.from_rotvec(beta0).as_matrix()
        sdq, div, wi = {}, {}, {}
        for fld in fields:
            q = normal_field(latitude, 0.0).q if fld == "normal" else fixed_base_vectors(exp)[1]
            p = np.cross(w, q)
            sim = simulate(
                exp,
                t[-1],
                h=h_out,
                dq0=-(C0 - np.eye(3)) @ q,
                dp0=-(C0 - np.eye(3)) @ p,
                beta0=beta0,
                sensors=sens,
                gravity="computed",
                gnss_noise=False,
                field=fld,
            )
            sd = sim.J_clean[: len(t), :3]
            err = np.maximum.accumulate(np.abs(sd - pdq).max(axis=1))
            ref = np.maximum.accumulate(np.abs(pdq).max(axis=1))
            r = np.where(ref > 0, err / np.where(ref > 0, ref, 1.0), 0.0)
            sdq[fld], div[fld] = sd, r
            bad = np.nonzero((r > tol) & (t >= 600.0))[0]  # the first minutes: inu's inverse mechanisation
            wi[fld] = float(t[bad[0]] / 3600) if len(bad) else float(t[-1] / 3600)  # is not exact

        pdq_all[case], sdq_all[case], div_all[case], within[case] = pdq, sdq, div, wi
    return SimulatorDivergence(t=t, peer_dq=pdq_all, sim_dq=sdq_all, divergence=div_all, hours_within=within, tol=tol)
