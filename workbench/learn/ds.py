"""What the stable dynamical system learners (SEDS, LPV-DS) share.

Both learn a mixture of linear systems around the attractor x*,

    xdot = f(x) = sum_k h_k(x) A_k (x - x*),    A_k + A_k^T negative definite,

so V(x) = |x - x*|^2 is a Lyapunov function whatever the weights h_k(x) >= 0 (sum 1). This module
holds their common parts: reading demonstrations (``demonstrations``), the scalar scaling of
positions and velocities (``rms_scale``), the Euclidean projection onto the contracting gains
(``project_contracting``), and the mixin ``MixtureDS`` (predict, certified Euler stepping,
rollouts, the gains' stability conditions) on top of a learner's ``responsibilities``.
"""

from __future__ import annotations

import time

import numpy as np

from workbench.learn._checks import check_arrays, check_int
from workbench.learn.gaussian import cholesky, log_gaussian, log_normalize, log_priors


def as_arrays(name: str, arrays) -> list[np.ndarray] | None:
    """A list of finite (T, d) float arrays (one ndarray of shape (T, d) is a list of one); None stays None."""
    return None if arrays is None else check_arrays(name, arrays)


def demonstrations(trajectories, velocities=None, dt=None, target=None):
    """Stack demonstrations for a DS learner's ``fit``.

    Parameters
    ----------
    trajectories : list of ndarray of shape (n_steps_i, n_dims)
        Positions per demonstration (one ndarray of shape (n_steps, n_dims) is one demonstration).
    velocities : list of ndarray of shape (n_steps_i, n_dims), optional
        Velocities at the same points; None -> finite differences (``np.gradient``) with ``dt``.
    dt : float, optional
        Time step of the trajectories, required when ``velocities`` is None.
    target : ndarray of shape (n_dims,), optional
        The attractor x*; None -> the mean of the demonstrations' last points.

    Returns
    -------
    X : ndarray of shape (n_points, n_dims)
        Positions relative to the target, x - x*.
    V : ndarray of shape (n_points, n_dims)
    target : ndarray of shape (n_dims,)

    Raises
    ------
    ValueError
        An input is invalid (the message starts with its name).
    """
    trajs = as_arrays("trajectories", trajectories)
    d = trajs[0].shape[1]
    for i, a in enumerate(trajs):
        if a.shape[1] != d:
            raise ValueError(f"trajectories[{i}]: dimension {a.shape[1]} differs from "
                             f"trajectories[0]'s {d}")
    if velocities is None:
        if dt is None:
            raise ValueError("dt: required when velocities is None (velocities are computed "
                             "by finite differences)")
        dt = float(dt)
        if not dt > 0:
            raise ValueError(f"dt: expected a positive time step, got {dt}")
        vels = []
        for i, a in enumerate(trajs):
            if a.shape[0] < 2:
                raise ValueError(f"trajectories[{i}]: need >= 2 points for finite differences")
            vels.append(np.gradient(a, dt, axis=0))
    else:
        vels = as_arrays("velocities", velocities)
        if len(vels) != len(trajs):
            raise ValueError(f"velocities: {len(vels)} arrays for {len(trajs)} trajectories")
        for i, (a, v) in enumerate(zip(trajs, vels)):
            if v.shape != a.shape:
                raise ValueError(f"velocities[{i}]: shape {v.shape} differs from "
                                 f"trajectories[{i}]'s {a.shape}")
    if target is None:
        target = np.mean([a[-1] for a in trajs], axis=0)
    target = np.asarray(target, float).reshape(-1)
    if target.shape != (d,):
        raise ValueError(f"target: expected shape ({d},), got {target.shape}")
    return np.concatenate(trajs) - target, np.concatenate(vels), target


def rms_scale(X: np.ndarray) -> float:
    """The overall RMS of X (1 for all zeros): positions and velocities are divided by one scalar
    each before fitting, which keeps A_k + A_k^T negative definite in either units."""
    return float(np.sqrt(np.mean(X ** 2))) or 1.0


def project_contracting(A: np.ndarray, eps: float) -> np.ndarray:
    """The nearest (Frobenius) gains with A + A^T <= -2 eps I: the symmetric part's eigenvalues
    clipped to <= -eps, the skew-symmetric part kept (exact, since the two parts are orthogonal).

    Parameters
    ----------
    A : ndarray of shape (..., d, d)
    eps : float

    Returns
    -------
    A_proj : ndarray of shape (..., d, d)
    """
    At = np.swapaxes(A, -1, -2)
    S, W = 0.5 * (A + At), 0.5 * (A - At)
    lam, U = np.linalg.eigh(S)
    return (U * np.minimum(lam, -eps)[..., None, :]) @ np.swapaxes(U, -1, -2) + W


class MixtureDS:
    """Mixin of the DS learners: ``f(x) = sum_k h_k(x) A_k (x - x*)`` from a learner's fitted
    ``A_`` (K, d, d), ``target_`` (d,) and position mixture (``_position_mixture()``: priors (K,),
    means (K, d), covariances (K, d, d)); Euler rollouts and the certified ``step`` an executor
    takes. A learner's ``fit`` is this one: it implements ``_fit_scaled``."""

    def fit(self, trajectories, velocities=None, dt=None, target=None):
        """Fit the stable dynamical system to demonstrations.

        Parameters
        ----------
        trajectories, velocities, dt, target
            The demonstrations as ``demonstrations`` reads them: positions per demonstration
            (n_steps_i, n_dims); their velocities, or ``dt`` for finite differences; the
            attractor x* (default: the mean of the last points).

        Returns
        -------
        self

        Raises
        ------
        ValueError
            A hyper-parameter or an input is invalid (the message starts with its name).
        """
        self._check_params()
        t0 = time.perf_counter()
        X, V, target = demonstrations(trajectories, velocities, dt, target)
        K = int(self.n_components)
        if X.shape[0] < K:
            raise ValueError(f"trajectories: {X.shape[0]} points for n_components={K}")
        sx, sv = rms_scale(X), rms_scale(V)
        self._fit_scaled(X / sx, V / sv, sx, sv, target)
        self.target_ = target
        self.n_features_in_ = X.shape[1]
        self.fit_time_ = time.perf_counter() - t0
        return self

    def _fit_scaled(self, Xs, Vs, sx: float, sv: float, target) -> None:
        """Fit to positions relative to x* divided by sx and velocities divided by sv; set the
        learned attributes in the original units."""
        raise NotImplementedError

    def responsibilities(self, X) -> np.ndarray:
        """The components' weights h_k(x) = pi_k N(x; mu_k, Sigma_k) / sum_i pi_i N(x; mu_i, Sigma_i).

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_dims)

        Returns
        -------
        resp : ndarray of shape (n_samples, n_components)
            Rows sum to 1.
        """
        self._check_fitted()
        X = np.atleast_2d(np.asarray(X, float))
        d = self.target_.shape[0]
        if X.shape[1] != d:
            raise ValueError(f"X: expected {d} columns, got {X.shape[1]}")
        priors, means, covs = self._position_mixture()
        lg, _, _ = log_gaussian(X, means, cholesky(covs, "covariances_"))
        return np.exp(log_normalize(lg + log_priors(priors))[0])

    def predict(self, X) -> np.ndarray:
        """Velocities xdot = sum_k h_k(x) A_k (x - x*).

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_dims)
            Positions (a (n_dims,) array is one position).

        Returns
        -------
        xdot : ndarray of shape (n_samples, n_dims)
        """
        self._check_fitted()
        X = np.atleast_2d(np.asarray(X, float))
        H = self.responsibilities(X)
        Y = np.einsum("kij,nj->nki", self.A_, X - self.target_)
        return np.einsum("nk,nki->ni", H, Y)

    def rollout(self, x0, dt: float, n_steps: int, certified: bool = False) -> np.ndarray:
        """Integrate xdot = f(x) by explicit Euler (``certified``: each step by ``step``, as an
        executor takes it).

        Parameters
        ----------
        x0 : ndarray of shape (n_dims,) or (n_starts, n_dims)
            Start position(s).
        dt : float
            Time step.
        n_steps : int
            Number of Euler steps.
        certified : bool, default=False
            Each step in ``substeps(dt)`` certified substeps (``step``).

        Returns
        -------
        path : ndarray of shape (n_steps + 1, n_dims) or (n_steps + 1, n_starts, n_dims)
            The start followed by the n_steps positions (the shape follows ``x0``).
        """
        self._check_fitted()
        n_steps = check_int("n_steps", n_steps, minimum=0)
        x0 = np.asarray(x0, float)
        single = x0.ndim == 1
        x = np.atleast_2d(x0).copy()
        out = np.empty((int(n_steps) + 1,) + x.shape)
        out[0] = x
        n = self.substeps(dt) if certified else 1
        for i in range(int(n_steps)):
            x = self._euler(x, dt, n)
            out[i + 1] = x
        return out[:, 0] if single else out

    def substeps(self, dt: float = 1.0) -> int:
        """The fewest Euler substeps n for which ``is_stable(dt=dt / n)``: what ``step`` takes."""
        self._check_fitted()
        for n in range(1, 10_001):
            if self.is_stable(dt=dt / n):
                return n
        raise ValueError(f"no Euler substep of dt = {dt} up to dt / 10000 is a contraction: the model is not stable")

    def step(self, X, dt: float = 1.0) -> np.ndarray:
        """The positions after ``dt`` of the learned flow, by ``substeps(dt)`` Euler substeps: each
        one certified contracting (``is_stable(dt=...)``), so the step an executor takes is one of
        the stable system it learned (with dt = 1: the demonstrations' sampling step).

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_dims)
            Positions (a (n_dims,) array is one position).
        dt : float, default=1.0

        Returns
        -------
        X_next : ndarray of shape (n_samples, n_dims)
        """
        return self._euler(np.atleast_2d(np.asarray(X, float)), dt, self.substeps(dt))

    def _euler(self, x: np.ndarray, dt: float, n: int) -> np.ndarray:
        """``n`` Euler substeps of dt / n from positions x (n_samples, n_dims)."""
        for _ in range(n):
            x = x + (dt / n) * self.predict(x)
        return x

    def _gains_contract(self, dt: float | None) -> bool:
        """Every A_k + A_k^T negative definite; with ``dt`` also every ||I + dt A_k||_2 < 1, so that
        each Euler step x <- x + dt f(x) is a contraction towards x* (a convex combination of
        contractions with the common fixed point x*), whatever the responsibilities."""
        A = self.A_
        if not np.all(np.linalg.eigvalsh(A + np.swapaxes(A, 1, 2)) < 0):
            return False
        if dt is not None:
            d = A.shape[1]
            if not np.all(np.linalg.norm(np.eye(d) + dt * A, 2, axis=(1, 2)) < 1.0):
                return False
        return True
