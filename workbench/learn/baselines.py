"""Sequence baselines of seed 000 (section VI.B): regress the motion number on the step index.

``GMRSequence``: a Gaussian mixture over (step, motion) points of all demonstrations, conditioned
on the step (Gaussian mixture regression, `gmr`); ``LWRSequence``: locally weighted linear
regression with a Gaussian kernel. Both round the regressed value to the nearest valid motion
number, as the paper's sequences are integers.

Both follow scikit-learn's estimator contract (``get_params`` / ``clone``; hyper-parameters are
checked in ``fit``; ``NotFittedError`` before it) and save as JSON by ``workbench.learn.persist``
(format tags ``workbench.GMRSequence/2``, ``workbench.LWRSequence/2``; version 1 was the layout
before the shared format).
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator

from workbench.learn._checks import check_float, check_int, check_random_state
from workbench.learn.persist import JsonModel


def _points(sequences) -> np.ndarray:
    if isinstance(sequences, (str, bytes)) or not hasattr(sequences, "__iter__"):
        raise ValueError(f"fit: expected a list of sequences of motion numbers, got {type(sequences).__name__}")
    pts = [(t, m) for s in sequences for t, m in enumerate(s)]
    if not pts:
        raise ValueError("fit: expected a non-empty list of non-empty sequences")
    pts = np.asarray(pts, float)
    if not np.all(np.isfinite(pts)):
        raise ValueError("fit: sequences contain non-finite values")
    return pts


def _steps(steps) -> np.ndarray:
    s = np.atleast_1d(np.asarray(steps, float))
    if s.ndim != 1:
        raise ValueError(f"steps: expected an (n_steps,) array of step indices, got shape {s.shape}")
    return s


def _symbols(values: np.ndarray, n_symbols: int) -> list[int]:
    return [int(v) for v in np.clip(np.rint(values), 1, n_symbols)]


class SequenceRegression(JsonModel, BaseEstimator):
    """What both baselines share: ``predict(steps)`` regresses the motion at each step, and
    ``generate(n)`` rounds the first n to valid motion numbers."""

    def generate(self, n: int) -> list[int]:
        """The first n steps' regressed motions, rounded to valid motion numbers.

        Parameters
        ----------
        n : int

        Returns
        -------
        motions : list of int, length n
        """
        self._check_fitted()
        return _symbols(self.predict(np.arange(check_int("n", n, minimum=0))), int(self.n_symbols))


class GMRSequence(SequenceRegression):
    """Gaussian mixture regression of the motion number on the step index (gmr).

    Parameters
    ----------
    n_components : int, default=10
        Number of Gaussians (capped by the number of distinct (step, motion) points).
    n_symbols : int, default=12
        Motion numbers are 1..n_symbols.
    random_state : int, RandomState instance or None, default=None
        Seed of gmr's EM and of the jitter added to the points.

    Attributes
    ----------
    n_components_ : int
        Components used.
    priors_ : ndarray of shape (n_components_,)
    means_ : ndarray of shape (n_components_, 2)
        Columns step, motion.
    covariances_ : ndarray of shape (n_components_, 2, 2)
    """

    _format_version = 2
    _fitted_attributes = ("n_components_", "priors_", "means_", "covariances_")

    def __init__(self, n_components: int = 10, n_symbols: int = 12, random_state: int | None = None):
        self.n_components = n_components
        self.n_symbols = n_symbols
        self.random_state = random_state

    def fit(self, sequences) -> "GMRSequence":
        """Fit the mixture over the (step, motion) points of all demonstrations.

        Parameters
        ----------
        sequences : list of array-like of int, each of shape (n_steps_i,)
            Motion numbers per demonstration.

        Returns
        -------
        self : GMRSequence
        """
        from gmr import GMM

        n_components = check_int("n_components", self.n_components)
        check_int("n_symbols", self.n_symbols)
        check_random_state("random_state", self.random_state)
        pts = _points(sequences)
        # capped by the data: no more components than distinct (step, motion) points
        self.n_components_ = int(max(1, min(n_components, len(np.unique(pts, axis=0)))))
        rng = (self.random_state if isinstance(self.random_state, np.random.RandomState)
               else np.random.RandomState(self.random_state))
        gmm = GMM(n_components=self.n_components_, random_state=rng)
        with np.errstate(under="ignore", over="ignore"):  # a point far from a narrow component: density 0
            gmm.from_samples(pts + rng.normal(0, 1e-3, pts.shape), n_iter=100)  # jitter: no singular covariances
        self.priors_, self.means_, self.covariances_ = gmm.priors, gmm.means, gmm.covariances
        return self

    def _gmm(self):
        from gmr import GMM

        return GMM(n_components=self.n_components_, priors=self.priors_, means=self.means_,
                   covariances=self.covariances_)

    def predict(self, steps) -> np.ndarray:
        """E[motion | step].

        Parameters
        ----------
        steps : ndarray of shape (n_steps,)
            Step indices (0 is a sequence's first step).

        Returns
        -------
        motion : ndarray of shape (n_steps,)
            Regressed (real-valued) motion numbers.
        """
        self._check_fitted()
        with np.errstate(under="ignore", over="ignore"):  # far from every component: weights underflow
            return self._gmm().predict(np.array([0]), _steps(steps)[:, None]).ravel()

    def _check_loaded(self):
        K = int(self.n_components_)
        if self.priors_.shape != (K,) or self.means_.shape != (K, 2) or self.covariances_.shape != (K, 2, 2):
            raise ValueError(f"shapes of priors_ {self.priors_.shape}, means_ {self.means_.shape} and "
                             f"covariances_ {self.covariances_.shape} do not fit n_components_ = {K}")


class LWRSequence(SequenceRegression):
    """Locally weighted linear regression of the motion number on the step index.

    Parameters
    ----------
    bandwidth : float, default=1.0
        Standard deviation (in steps) of the Gaussian kernel.
    n_symbols : int, default=12
        Motion numbers are 1..n_symbols.

    Attributes
    ----------
    points_ : ndarray of shape (n_points, 2)
        The (step, motion) points of all demonstrations.
    """

    _format_version = 2
    _fitted_attributes = ("points_",)

    def __init__(self, bandwidth: float = 1.0, n_symbols: int = 12):
        self.bandwidth = bandwidth
        self.n_symbols = n_symbols

    def fit(self, sequences) -> "LWRSequence":
        """Keep the (step, motion) points of all demonstrations.

        Parameters
        ----------
        sequences : list of array-like of int, each of shape (n_steps_i,)

        Returns
        -------
        self : LWRSequence
        """
        check_float("bandwidth", self.bandwidth, strict=True)
        check_int("n_symbols", self.n_symbols)
        self.points_ = _points(sequences)
        return self

    def predict(self, steps) -> np.ndarray:
        """The local line's value at each step.

        Parameters
        ----------
        steps : ndarray of shape (n_steps,)

        Returns
        -------
        motion : ndarray of shape (n_steps,)
        """
        self._check_fitted()
        t, m = self.points_[:, 0], self.points_[:, 1]
        out = []
        for q in _steps(steps):
            w = np.exp(-0.5 * ((t - q) / self.bandwidth) ** 2) + 1e-12
            X = np.c_[np.ones_like(t), t - q]
            beta = np.linalg.lstsq(X.T @ (w[:, None] * X), X.T @ (w * m), rcond=None)[0]
            out.append(beta[0])  # the local line's value at q
        return np.asarray(out)

    def _check_loaded(self):
        if self.points_.ndim != 2 or self.points_.shape[1] != 2:
            raise ValueError(f"points_: expected shape (n_points, 2), got {self.points_.shape}")
