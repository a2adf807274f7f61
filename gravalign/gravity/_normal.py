"""Normal gravitation of the WGS-84 ellipsoid at a fixed base, in ox, from boule.

G0 is the normal *gravitation* (the attraction of the level ellipsoid, without the centrifugal
term: the model's frame ox rotates with the Earth and eq. (1) carries the rotation through w), g the
anomaly relative to it.  boule (the field's package, closed-form ellipsoidal-harmonic expressions)
gives the potential V of any point and ``|gamma|``, the normal gravity on the ellipsoid.

:class:`NormalField` holds, at a site of geodetic latitude phi and height H (longitude 0, axes ox =
east, north, up of the ellipsoidal normal, origin the Earth's centre):

* ``q``     the site's geocentric position in ox (it is not along ox3: the geodetic normal misses the
            centre by N e^2 sin(phi) cos(phi) along north);
* ``G0``    the gravitation there, = -``|gamma|`` e3 - omega^2 r_perp (boule's ``|gamma|`` along the normal,
            minus the centrifugal acceleration);
* ``Gamma`` the gravitation gradient dG/dr (3 x 3, symmetric, trace 0: V is harmonic), by central
            differences of boule's V (step 1 km);
* ``gravitation(r)`` = -GM r / ``|r|``^3 + the second-order expansion about q of the rest (the
            flattening's part, ~1e-3 of G: its gradient ``Gamma_rest`` and third derivatives
            ``Tens``, step 5 km, by differences of boule's V minus GM/``|r|``).  The central part is
            exact at any distance, the rest to ~60 J2 G (d/R)^3 (measured against differences of
            boule's V: <= 7e-8 m/s^2 within 20 km, the check's own noise; 3e-7 m/s^2 at 60 km,
            where a free-inertial vertical channel is after 3 h).

The expansion is what the simulator evaluates at every RK4 stage (a boule call costs ~1 ms; the
polynomial ~10 us).  boule is imported inside :func:`normal_field` only (it takes seconds to import).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from gravalign._params import Experiment
from gravalign.validation import check_range


@dataclass(frozen=True)
class NormalField:
    """Second-order expansion of the WGS-84 normal gravitation about a site (ox, SI).

    Attributes
    ----------
    latitude, height : float
        Geodetic latitude, deg; ellipsoidal height, m.
    q : (3,) array
        Geocentric position of the site in ox, m.
    G0 : (3,) array
        Gravitation at q, m/s^2.
    Gamma : (3, 3) array
        Its gradient, 1/s^2.
    Gamma_rest : (3, 3) array
        The gradient of the non-central part, 1/s^2.
    G0_rest : (3,) array
        The non-central part of G0, m/s^2.
    Tens : (3, 3, 3) array
        Second derivatives of the non-central part's gravitation, 1/(m s^2).
    gamma : float
        ``|normal gravity|`` at the site (boule), m/s^2.
    omega : float
        WGS-84 angular velocity, rad/s.
    gm : float
        WGS-84 GM, m^3/s^2.
    R_enu : (3, 3) array
        Rows: east, north, up in ECEF (longitude 0).
    """

    latitude: float
    height: float
    q: np.ndarray
    G0: np.ndarray
    Gamma: np.ndarray
    Gamma_rest: np.ndarray
    G0_rest: np.ndarray
    Tens: np.ndarray
    gamma: float
    omega: float
    gm: float
    R_enu: np.ndarray

    def gravitation(self, r) -> np.ndarray:
        """G0(r) from the expansion, m/s^2, for r (3,) in ox, m."""
        r = np.asarray(r, dtype=float)
        d = r - self.q
        rest = self.G0_rest + self.Gamma_rest @ d + 0.5 * (self.Tens @ d) @ d
        return -self.gm * r / np.linalg.norm(r) ** 3 + rest


def _potential(E, R_enu, pts):
    """boule's normal gravitational potential at points (k, 3) given in ox, m^2/s^2."""
    import warnings

    X = pts @ R_enu  # ox -> ECEF (rows of R_enu are the ox axes)
    rad = np.linalg.norm(X, axis=1)
    lon = np.degrees(np.arctan2(X[:, 1], X[:, 0]))
    lat_s = np.degrees(np.arcsin(X[:, 2] / rad))
    lon_g, lat_g, h = E.spherical_to_geodetic((lon, lat_s, rad))
    with warnings.catch_warnings():  # stencil points below the surface: the
        warnings.simplefilter("ignore", UserWarning)  # closed form continues harmonically there
        return np.asarray(E.normal_gravitational_potential((lon_g, lat_g, h)), dtype=float)


@lru_cache(maxsize=16)
def normal_field(latitude: float = 45.0, height: float = 0.0) -> NormalField:
    """The WGS-84 normal gravitation about a fixed base, from boule.

    Parameters
    ----------
    latitude : float
        Geodetic latitude, deg, in [-90, 90] (at the poles the axes are those of longitude 0: east = +y of ECEF).
    height : float
        Ellipsoidal height, m, in [-1e4, 1e5].

    Returns
    -------
    NormalField
    """
    latitude = check_range("latitude", latitude, -90.0, 90.0)
    height = check_range("height", height, -1e4, 1e5)
    from gravalign._optional import optional_import

    boule = optional_import("boule", "the WGS-84 normal field (gravalign.gravity)")
    E = boule.WGS84
    phi = np.radians(latitude)
    sp, cp = np.sin(phi), np.cos(phi)
    R_enu = np.array([[0.0, 1.0, 0.0], [-sp, 0.0, cp], [cp, 0.0, sp]])  # east, north, up in ECEF (lon 0)
    X = np.array(E.geodetic_to_cartesian((0.0, latitude, height)), dtype=float).ravel()
    q = R_enu @ X
    gamma = float(E.normal_gravity((0.0, latitude, height), si_units=True))
    om = float(E.angular_velocity)
    rperp = np.array([X[0], X[1], 0.0])  # from the axis, ECEF
    G0 = -gamma * np.array([0.0, 0.0, 1.0]) - om**2 * (R_enu @ rperp)
    # second derivatives: central differences, step s2 (truncation (s2/R)^2 ~ 2e-8; boule's V carries
    # ~1e-14 relative round-off, 6e-7 m^2/s^2, i.e. 6e-13 1/s^2 in Gamma)
    s2, s3 = 1000.0, 5000.0
    I = np.eye(3)
    pts, idx = [q], {}

    def add(key, p):
        idx[key] = len(pts)
        pts.append(p)

    for i in range(3):
        for a in (-1, 1):
            add(("2", i, a), q + a * s2 * I[i])
        for j in range(i + 1, 3):
            for a in (-1, 1):
                for b in (-1, 1):
                    add(("2x", i, j, a, b), q + s2 * (a * I[i] + b * I[j]))
    # third derivatives: second differences of first differences on a cube of side 2 s3
    grid = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)]
    for g in grid:
        add(("3", g), q + s3 * np.array(g, dtype=float))
    gm = float(E.geocentric_grav_const)
    P = np.array(pts)
    V = _potential(E, R_enu, P) - gm / np.linalg.norm(P, axis=1)  # the non-central part
    V0 = V[0]
    Gam = np.zeros((3, 3))
    for i in range(3):
        Gam[i, i] = (V[idx[("2", i, 1)]] - 2 * V0 + V[idx[("2", i, -1)]]) / s2**2
        for j in range(i + 1, 3):
            v = {(a, b): V[idx[("2x", i, j, a, b)]] for a in (-1, 1) for b in (-1, 1)}
            Gam[i, j] = Gam[j, i] = (v[1, 1] - v[1, -1] - v[-1, 1] + v[-1, -1]) / (4 * s2**2)
    Vg = {g: V[idx[("3", g)]] for g in grid}

    def Vat(e):
        return Vg[tuple(int(x) for x in e)]

    T = np.zeros((3, 3, 3))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                T[i, j, k] = _third(Vat, I[i], I[j], I[k]) / s3**3
    for k in range(3):  # V harmonic: sum_i T_iik = 0
        T[k, k, k] = -sum(T[i, i, k] for i in range(3) if i != k)
    rq = np.linalg.norm(q)
    e = q / rq
    G0c = -gm * q / rq**3
    Gamc = gm / rq**3 * (3 * np.outer(e, e) - np.eye(3))
    return NormalField(
        latitude=latitude,
        height=height,
        q=q,
        G0=G0,
        Gamma=Gamc + Gam,
        Gamma_rest=Gam,
        G0_rest=G0 - G0c,
        Tens=T,
        gamma=gamma,
        omega=om,
        gm=gm,
        R_enu=R_enu,
    )


def _third(Vat, ei, ej, ek):
    """Nested central difference d_i d_j d_k V on the unit grid {-1, 0, 1}^3 (times s^3); NaN for
    i = j = k (that needs points 2 steps out: the caller takes it from Laplace's equation).
    """
    same = [tuple(ei), tuple(ej), tuple(ek)]
    if len(set(same)) == 1:
        return np.nan  # filled from Laplace by the caller
    # d_a d_a d_b (a repeated, b different) or d_a d_b d_c (all different)
    if len(set(same)) == 2:
        a = np.array(max(set(same), key=same.count))
        b = np.array([s for s in set(same) if same.count(s) == 1][0])
        # d_b of the second difference in a: [(f(a+b) - 2 f(b) + f(-a+b)) - (f(a-b) - 2 f(-b) + f(-a-b))] / 2
        return ((Vat(a + b) - 2 * Vat(b) + Vat(-a + b)) - (Vat(a - b) - 2 * Vat(-b) + Vat(-a - b))) / 2
    a, b, c = (np.array(s) for s in same)
    tot = 0.0
    for sa in (-1, 1):
        for sb in (-1, 1):
            for sc in (-1, 1):
                tot += sa * sb * sc * Vat(sa * a + sb * b + sc * c)
    return tot / 8


def normal_experiment(latitude: float = 45.0, height: float = 0.0, **changes):
    """The paper's experiment with the WGS-84 site: radius ``|q|``, GM and the Earth rate of WGS-84.

    Parameters
    ----------
    latitude : float
        Geodetic latitude, deg.
    height : float
        m.
    **changes
        Further :meth:`gravalign.Experiment.replace` fields.

    Returns
    -------
    Experiment
    """
    nf = normal_field(latitude, height)
    return Experiment.paper(
        latitude=latitude, radius=float(np.linalg.norm(nf.q)), earth_rate=nf.omega, gm=nf.gm, **changes
    )
