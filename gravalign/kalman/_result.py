"""The result of a covariance run of eq. (8): sigmas, and gains and covariances when kept."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gravalign._frames import sigma_by_name


def _run_memory(n: int, m: int, steps: int, keep: bool) -> float:
    """Peak bytes of a covariance run of ``steps`` cycles with ``n`` states and ``m`` residuals.

    sigma, (K+1, n) doubles, and the schedule index, 16 bytes a cycle; with ``keep`` two (n, n)
    covariances and an (n, m) gain per cycle (doubles, each array with its 112-byte header).
    Every form's cost (:attr:`~gravalign.kalman.Form.cost`) counts its memory so.
    """
    b = 8.0 * (steps + 1) * n + 16.0 * steps
    if keep:
        b += steps * (8.0 * (2 * n * n + n * m) + 3 * 112)
    return b


@dataclass(frozen=True)
class FilterRun:
    """Result of a covariance run of eq. (8).

    Attributes
    ----------
    t : (K+1,) array
        Times t_k = k h, s.
    sigma : (K+1, n) array
        Standard deviations of the state estimates, SI.
    state_names : tuple of str
    form : str
    gains : tuple of (n, m) arrays
        K_k for k = 1..K (``keep=True`` only).
    P_prior, P_post : tuple of (n, n) arrays
        P-(k) and P+(k), k = 1..K (``keep=True`` only; the smoother and NEES need them).
    failed_at : int or None
        Cycle at which a float64 form broke down (``on_failure="stop"``).
    asym_steps, indef_steps : int
        Steps where the scaled P lost symmetry beyond 1e-12, or had an eigenvalue < -1e-12
        (``health=True``).
    """

    t: np.ndarray
    sigma: np.ndarray
    state_names: tuple
    form: str
    gains: tuple = ()
    P_prior: tuple = ()
    P_post: tuple = ()
    failed_at: int | None = None
    asym_steps: int = 0
    indef_steps: int = 0

    def sigma_of(self, *names: str, at=None):
        """sigma of the named states, at the step nearest to each time ``at``.

        Parameters
        ----------
        *names : str
            State names (e.g. ``"g1", "g2"``), in the order wanted.
        at : float or sequence of float, optional
            Times, s (the nearest step is taken); default the last step.

        Returns
        -------
        float or array
            SI.  One name and one time: a float; else an array of shape (len(names),) for one
            time, (len(at), len(names)) for several.
        """
        return sigma_by_name(self.t, self.sigma, self.state_names, names, at)

    def at_hours(self, hours) -> np.ndarray:
        """sigma at the steps nearest to the given times (h), shape (len(hours), n)."""
        idx = [int(np.argmin(np.abs(self.t - 3600.0 * h))) for h in hours]
        return self.sigma[idx]

    def as_dict(self) -> dict:
        """t, sigma, state names, form and health counters (JSON-ready lists)."""
        return {
            "t": self.t.tolist(),
            "sigma": self.sigma.tolist(),
            "state_names": list(self.state_names),
            "form": self.form,
            "failed_at": self.failed_at,
            "asym_steps": self.asym_steps,
            "indef_steps": self.indef_steps,
        }
