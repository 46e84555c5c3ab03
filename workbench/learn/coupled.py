"""GMM based coupled state inference (seed paper 001, sections IV.C, IV.D and VI.B).

An action's state is split into the dynamical system's state xi (driven by the learnt DS) and a
coupled state xi_cp that is not integrated but inferred from the action's progress

    phi(xi) = ||xi - xi*||                     (distance to the action's target xi*, eq. 8),

from a Gaussian mixture over the joint [phi, xi_cp] fitted by EM:

    xi_cp = E[xi_cp | phi]                                                       (eq. 7)
          = sum_k h_k(phi) m_k(phi),
    m_k(phi) = mu_cp,k + Sigma_cp,m^k (Sigma_m^k)^-1 (phi - mu_m,k),
    h_k(phi) = pi_k N(phi; mu_m,k, Sigma_m^k) / sum_i pi_i N(phi; mu_m,i, Sigma_m^i),

and the conditional covariance gives the allowed band mean -/+ 3 sigma of section VI.B.

Covariance (eq. 12) -- two forms, ``covariance=``
------------------------------------------------
``"paper"`` (the default) is eq. 12 as seed 001 prints it, with squared weights as in Calinon's GMR
(the covariance of the weighted sum of the components' estimates, taken as independent):

    Sigma_cp = sum_k h_k(phi)^2 [Sigma_cp^k - Sigma_cp,m^k (Sigma_m^k)^-1 Sigma_m,cp^k]
             = sum_k h_k^2 C_k.

``"total"`` is the law of total covariance, the covariance of the conditional mixture itself

    Sigma_cp = sum_k h_k (C_k + m_k m_k^T) - mu mu^T
             = sum_k h_k C_k + sum_k h_k (m_k - mu)(m_k - mu)^T,

which is what ``gmr``'s ``GMM.condition(...).to_mvn()`` returns. Where one component is responsible
the two agree; where components overlap the paper's form is narrower (h_k^2 <= h_k, and it leaves
out the spread of the component means), so its band, and the eq. 14 stiffness modulation that reads
it, are tighter.

Other choices
-------------
* EM is scikit-learn's ``GaussianMixture`` (full covariances, k-means initialisation seeded with
  ``random_state``). It runs on z-scored columns [phi, xi_cp] (each column divided by its standard
  deviation after removing its mean, so that k-means and ``reg_covar`` do not depend on the units,
  e.g. um against N); the fitted parameters are mapped back exactly (an affine map of a GMM is a
  GMM) and stored in the original units. ``reg_covar`` is therefore in standardised units.
* Responsibilities are computed in log space with log-sum-exp (``workbench.learn.gaussian``,
  shared with SEDS), so queries far from every component still give finite, normalised weights.
  Each component's conditional Gaussian (regression mean and conditional covariance) is gmr's
  ``MVN.predict``; ``condition`` mixes them with those weights, vectorised over the queries.
* Estimator contract: scikit-learn's (``get_params`` / ``set_params`` / ``clone``; hyper-parameters
  are checked in ``fit``; ``NotFittedError`` before it); JSON persistence by
  ``workbench.learn.persist`` (format tag ``workbench.CoupledGMR/2``).
* phi must be >= 0 (it is a norm); predicting outside the demonstrated range of phi extrapolates
  with the nearest components' regression lines, as GMR always does.
"""

from __future__ import annotations

import numpy as np
from gmr import MVN
from sklearn.base import BaseEstimator
from sklearn.mixture import GaussianMixture

from workbench.learn import gaussian
from workbench.learn._checks import check_arrays, check_float, check_int, check_random_state
from workbench.learn.persist import JsonModel

_IN = np.array([0])  # the estimator conditions on column 0, phi


# ---------------------------------------------------------------------- GMR (module level)
def _check_gmm(priors, means, covariances):
    priors = np.asarray(priors, float)
    means = np.asarray(means, float)
    covariances = np.asarray(covariances, float)
    if priors.ndim != 1 or priors.size < 1:
        raise ValueError(f"priors: expected a (K,) array, got shape {priors.shape}")
    K = priors.shape[0]
    if means.ndim != 2 or means.shape[0] != K:
        raise ValueError(f"means: expected a ({K}, D) array, got shape {means.shape}")
    D = means.shape[1]
    if covariances.shape != (K, D, D):
        raise ValueError(f"covariances: expected shape ({K}, {D}, {D}), got {covariances.shape}")
    return priors, means, covariances


def _check_idx(name, idx, D):
    idx = np.atleast_1d(np.asarray(idx))
    if idx.ndim != 1 or idx.size < 1 or not np.issubdtype(idx.dtype, np.integer):
        raise ValueError(f"{name}: expected a non-empty list of integer indices, got {idx!r}")
    if idx.min() < 0 or idx.max() >= D:
        raise ValueError(f"{name}: indices must lie in [0, {D}), got {idx.tolist()}")
    if np.unique(idx).size != idx.size:
        raise ValueError(f"{name}: repeated indices {idx.tolist()}")
    return idx.astype(int)


def _check_x(x, d_in):
    x = np.asarray(x, float)
    if x.ndim == 0 or (x.ndim == 1 and d_in == 1):
        x = x.reshape(-1, 1)
    elif x.ndim == 1 and x.shape[0] == d_in:
        x = x.reshape(1, -1)
    if x.ndim != 2 or x.shape[1] != d_in:
        raise ValueError(f"x: expected an (n, {d_in}) array of conditioning values, got shape "
                         f"{np.shape(x)}")
    if not np.all(np.isfinite(x)):
        raise ValueError("x: contains non-finite values")
    return x


def responsibilities(priors, means, covariances, x, in_idx):
    """h_k(x) = pi_k N(x; mu_k^in, Sigma_k^in) / sum_i (...), computed with log-sum-exp.

    Parameters
    ----------
    priors : ndarray of shape (n_components,)
    means : ndarray of shape (n_components, n_dims)
    covariances : ndarray of shape (n_components, n_dims, n_dims)
    x : ndarray of shape (n_samples, len(in_idx))
        Values of the dimensions ``in_idx`` (an (n_samples,) array if there is one).
    in_idx : sequence of int

    Returns
    -------
    resp : ndarray of shape (n_samples, n_components)
    """
    priors, means, covariances = _check_gmm(priors, means, covariances)
    i = _check_idx("in_idx", in_idx, means.shape[1])
    x = _check_x(x, i.size)
    chol = gaussian.cholesky(covariances[:, i[:, None], i[None, :]], "covariances[in_idx, in_idx]")
    return gaussian.responsibilities(x, priors, means[:, i], chol)


COVARIANCES = ("paper", "total")  # eq. 12's forms (module docstring)


def condition(priors, means, covariances, x, in_idx, out_idx=None, covariance="paper"):
    """Gaussian mixture regression: mean and covariance of p(y | x) for each query, vectorised.

    Parameters
    ----------
    priors : ndarray of shape (n_components,)
    means : ndarray of shape (n_components, n_dims)
    covariances : ndarray of shape (n_components, n_dims, n_dims)
        A full-covariance GMM over n_dims dimensions.
    x : ndarray of shape (n_samples, len(in_idx))
        Values of the conditioning dimensions; with one input dimension an (n_samples,) array
        (or a scalar) is n_samples queries.
    in_idx : sequence of int
        Indices of the conditioning dimensions.
    out_idx : sequence of int, optional
        Indices of the output dimensions (default: all the others, in order).
    covariance : {"paper", "total"}, default="paper"
        "paper" -> eq. 12 as printed, sum_k h_k^2 C_k; "total" -> the law of total covariance
        sum_k h_k (C_k + m_k m_k^T) - mu mu^T, the covariance of the conditional mixture (what
        gmr's ``condition().to_mvn()`` gives); see the module docstring.

    Returns
    -------
    mean : ndarray of shape (n_samples, len(out_idx))
        Conditional expectation sum_k h_k m_k(x) (eq. 7 / the GMR of eq. 5).
    cov : ndarray of shape (n_samples, len(out_idx), len(out_idx))
        Conditional covariance.
    """
    priors, means, covariances = _check_gmm(priors, means, covariances)
    D = means.shape[1]
    i = _check_idx("in_idx", in_idx, D)
    if out_idx is None:
        o = np.setdiff1d(np.arange(D), i)
        if o.size == 0:
            raise ValueError("out_idx: in_idx covers every dimension, nothing left to predict")
    else:
        o = _check_idx("out_idx", out_idx, D)
        if np.intersect1d(i, o).size:
            raise ValueError(f"out_idx: overlaps in_idx at {np.intersect1d(i, o).tolist()}")
    x = _check_x(x, i.size)
    return _mix(priors, means, _conditionals(means, covariances, i, o), x, i, o, _check_covariance(covariance))


def _check_covariance(covariance: str) -> str:
    if covariance not in COVARIANCES:
        raise ValueError(f"covariance: got {covariance!r}, expected one of {', '.join(COVARIANCES)} (eq. 12's forms)")
    return covariance


def _conditionals(means, covariances, i, o):
    """What the queries do not change, per component: the Cholesky factors of the input
    marginals (K, di, di) and, by gmr, the regression matrices A_k = S_oi S_ii^-1 (K, do, di) and
    the conditional covariances C_k = S_oo - A_k S_io (K, do, do)."""
    from gmr.mvn import regression_coefficients

    chol = gaussian.cholesky(covariances[:, i[:, None], i[None, :]], "covariances[in_idx, in_idx]")
    rest = np.setdiff1d(np.arange(means.shape[1]), i)  # gmr's outputs: the other dimensions, ascending
    pos = np.searchsorted(rest, o)
    K = means.shape[0]
    A = np.empty((K, o.size, i.size))
    C = np.empty((K, o.size, o.size))
    for k in range(K):
        A[k] = regression_coefficients(covariances[k], rest, i)[pos]
        _, Ck = MVN(mean=means[k], covariance=covariances[k]).predict(i, means[k, i][None])
        C[k] = Ck[np.ix_(pos, pos)]
    return chol, A, 0.5 * (C + np.swapaxes(C, 1, 2))


def _mix(priors, means, conditionals, x, i, o, covariance):
    """Mean (n, do) and covariance (n, do, do) of the conditional mixture at queries x (n, di),
    the covariance in eq. 12's ``covariance`` form."""
    chol, A, C = conditionals
    h = gaussian.responsibilities(x, priors, means[:, i], chol)            # (n, K)
    diff = x[:, None, :] - means[None, :, i]                               # (n, K, di)
    m = means[None, :, o] + np.einsum("koi,nki->nko", A, diff)             # (n, K, do)
    mean = np.einsum("nk,nko->no", h, m)
    if covariance == "paper":
        return mean, np.einsum("nk,kab->nab", h * h, C)
    dm = m - mean[:, None, :]
    return mean, np.einsum("nk,kab->nab", h, C) + np.einsum("nk,nka,nkb->nab", h, dm, dm)


# ---------------------------------------------------------------------- estimator
class CoupledGMR(JsonModel, BaseEstimator):
    """p(xi_cp, phi(xi)) as a GMM (EM), with phi(xi) = ||xi - target||; GMR gives E[xi_cp | phi]
    (eq. 7) and the conditional covariance (eq. 12 in its ``covariance`` form, see the module
    docstring), so a k-sigma band comes out.

    Parameters
    ----------
    n_components : int, default=3
        Number of Gaussians K.
    reg_covar : float, default=1e-6
        Added to the covariance diagonals during EM, in standardised units.
    random_state : int, RandomState instance or None, default=None
        Seed of the EM's k-means initialisation (int for reproducible fits).
    max_iter : int, default=500
        Maximum EM iterations per initialisation.
    n_init : int, default=1
        Number of EM initialisations, the best likelihood is kept.
    covariance : {"paper", "total"}, default="paper"
        Eq. 12's form: the paper's squared weights, or the law of total covariance.

    Attributes
    ----------
    priors_ : ndarray of shape (n_components,)
    means_ : ndarray of shape (n_components, 1 + n_outputs)
        Column 0 is phi, columns 1: are xi_cp, original units.
    covariances_ : ndarray of shape (n_components, 1 + n_outputs, 1 + n_outputs)
    target_ : ndarray of shape (n_dims,)
        xi* of phi = ||xi - xi*||.
    n_features_in_ : int
        n_dims, the state dimension.
    n_outputs_ : int
        n_outputs, the coupled state's dimension.
    progress_range_ : tuple of float
        (min, max) of the training phi.
    converged_, n_iter_ : bool, int
        The EM run.
    """

    _fitted_attributes = ("priors_", "means_", "covariances_", "target_")
    _format_version = 2  # 2: the covariance hyper-parameter (files of 1 held the total covariance's fits)

    def __init__(self, n_components=3, reg_covar=1e-6, random_state=None, max_iter=500, n_init=1,
                 covariance="paper"):
        self.n_components = n_components
        self.reg_covar = reg_covar
        self.random_state = random_state
        self.max_iter = max_iter
        self.n_init = n_init
        self.covariance = covariance

    # ------------------------------------------------------------------ input checking
    @staticmethod
    def _as_list(name, arrays):
        return check_arrays(name, arrays, column_vectors=True, same_width=True)

    def _check_params(self):
        check_int("n_components", self.n_components)
        check_float("reg_covar", self.reg_covar)
        check_random_state("random_state", self.random_state)
        check_int("max_iter", self.max_iter)
        check_int("n_init", self.n_init)
        _check_covariance(self.covariance)

    def _check_loaded(self):
        _check_gmm(self.priors_, self.means_, self.covariances_)

    # ------------------------------------------------------------------ fit
    def fit(self, states, coupled, target=None) -> "CoupledGMR":
        """Fit the joint GMM of [phi, xi_cp].

        Parameters
        ----------
        states : list of ndarray of shape (n_steps_i, n_dims)
            The dynamical system's state per demonstration (in its reference frame); a single
            ndarray of shape (n_steps, n_dims) is one demonstration.
        coupled : list of ndarray of shape (n_steps_i, n_outputs)
            The coupled state at the same time steps (an (n_steps_i,) array is a scalar signal).
        target : ndarray of shape (n_dims,), optional
            The target xi*; None -> the mean of the demonstrations' final states (eq. 8).

        Returns
        -------
        self : CoupledGMR

        Raises
        ------
        ValueError
            A hyper-parameter or an input is invalid (the message starts with its name).
        """
        self._check_params()
        S = self._as_list("states", states)
        Y = self._as_list("coupled", coupled)
        if len(S) != len(Y):
            raise ValueError(f"coupled: {len(Y)} demonstrations for {len(S)} in states")
        for n, (s, y) in enumerate(zip(S, Y)):
            if s.shape[0] != y.shape[0]:
                raise ValueError(f"coupled[{n}]: {y.shape[0]} time steps, expected T_n = "
                                 f"{s.shape[0]} as in states[{n}]")
        d, d_cp = S[0].shape[1], Y[0].shape[1]
        if target is None:
            target = np.mean([s[-1] for s in S], axis=0)
        target = np.asarray(target, float)
        if target.shape != (d,):
            raise ValueError(f"target: expected shape ({d},) like the states, got {target.shape}")
        if not np.all(np.isfinite(target)):
            raise ValueError("target: contains non-finite values")

        phi = np.linalg.norm(np.concatenate(S) - target, axis=1)
        X = np.column_stack([phi, np.concatenate(Y)])
        K = int(self.n_components)
        if X.shape[0] < K:
            raise ValueError(f"states: {X.shape[0]} samples in total, need at least "
                             f"n_components={K}")

        loc = X.mean(axis=0)
        scale = X.std(axis=0)
        scale[scale == 0] = 1.0
        gm = GaussianMixture(n_components=K, covariance_type="full",
                             reg_covar=float(self.reg_covar), max_iter=int(self.max_iter),
                             n_init=int(self.n_init), random_state=self.random_state)
        gm.fit((X - loc) / scale)

        self.priors_ = np.asarray(gm.weights_, float).copy()
        self.means_ = gm.means_ * scale + loc
        self.covariances_ = gm.covariances_ * scale[None, :, None] * scale[None, None, :]
        self.target_ = target.copy()
        self.n_features_in_ = d
        self.n_outputs_ = d_cp
        self.progress_range_ = (float(phi.min()), float(phi.max()))
        self.converged_ = bool(gm.converged_)
        self.n_iter_ = int(gm.n_iter_)
        return self

    # ------------------------------------------------------------------ inference
    def _progress(self, progress):
        p = np.asarray(progress, float)
        if p.ndim == 2 and p.shape[1] == 1:
            p = p[:, 0]
        p = np.atleast_1d(p)
        if p.ndim != 1:
            raise ValueError(f"progress: expected an (n,) array of norms ||xi - target||, got "
                             f"shape {np.shape(progress)}")
        if not np.all(np.isfinite(p)):
            raise ValueError("progress: contains non-finite values")
        if np.any(p < 0):
            raise ValueError(f"progress: norms must be >= 0, got min {p.min()}")
        return p

    def predict(self, progress, return_cov=False):
        """E[xi_cp | phi] and optionally the conditional covariance.

        Parameters
        ----------
        progress : ndarray of shape (n_samples,)
            phi = ||xi - target_|| (>= 0); an (n_samples, 1) array or a scalar is accepted.
        return_cov : bool, default=False

        Returns
        -------
        mean : ndarray of shape (n_samples, n_outputs)
        cov : ndarray of shape (n_samples, n_outputs, n_outputs)
            Only with ``return_cov``.
        """
        self._check_fitted()
        p = self._progress(progress)
        out = np.arange(1, self.means_.shape[1])  # columns 1: are xi_cp, given column 0 (phi)
        mean, cov = _mix(self.priors_, self.means_, self._conditionals(), p[:, None], _IN, out, _check_covariance(self.covariance))
        return (mean, cov) if return_cov else mean

    def _conditionals(self):
        """_conditionals of the fitted GMM given phi, computed once per fitted (or loaded) model
        (the cache holds the arrays it was computed from: assigning new ones recomputes it)."""
        arrays = (self.priors_, self.means_, self.covariances_)
        cache = getattr(self, "_cache", None)
        if cache is None or any(a is not b for a, b in zip(cache[0], arrays)):
            priors, means, covariances = _check_gmm(*arrays)
            out = np.arange(1, means.shape[1])
            cache = self._cache = (arrays, _conditionals(means, covariances, _IN, out))  # not saved
        return cache[1]

    def progress(self, state):
        """phi = ||state - target_||.

        Parameters
        ----------
        state : ndarray of shape (n_samples, n_dims) or (n_dims,)

        Returns
        -------
        phi : ndarray of shape (n_samples,)
            (1,) for a single (n_dims,) state.
        """
        self._check_fitted()
        d = self.n_features_in_
        s = np.asarray(state, float)
        if s.ndim == 1 and s.shape[0] == d:
            s = s[None, :]
        if s.ndim != 2 or s.shape[1] != d:
            raise ValueError(f"state: expected an (n, {d}) array or a ({d},) state, got shape "
                             f"{s.shape}")
        if not np.all(np.isfinite(s)):
            raise ValueError("state: contains non-finite values")
        return np.linalg.norm(s - self.target_, axis=1)

    def infer(self, state, return_cov=False):
        """Coupled state inference from the DS state: predict(||state - target_||).

        Parameters
        ----------
        state : ndarray of shape (n_samples, n_dims) or (n_dims,)
        return_cov : bool, default=False

        Returns
        -------
        mean : ndarray of shape (n_samples, n_outputs), or (n_outputs,) for one (n_dims,) state
            (convenient inside a control loop).
        cov : ndarray of shape (n_samples, n_outputs, n_outputs) or (n_outputs, n_outputs)
            Only with ``return_cov``.
        """
        single = np.ndim(state) == 1
        out = self.predict(self.progress(state), return_cov=return_cov)
        if not single:
            return out
        return (out[0][0], out[1][0]) if return_cov else out[0]

    def band(self, progress, k=3.0):
        """Allowed band mean -/+ k sqrt(diag(cov)) (section VI.B).

        Parameters
        ----------
        progress : ndarray of shape (n_samples,)
            phi values, as for ``predict``.
        k : float, default=3.0
            Number of standard deviations.

        Returns
        -------
        lower, upper : ndarray of shape (n_samples, n_outputs)
        """
        self._check_fitted()
        if not (np.isfinite(k) and k >= 0):
            raise ValueError(f"k: expected a non-negative number of standard deviations, got {k!r}")
        mean, cov = self.predict(progress, return_cov=True)
        sd = np.sqrt(np.clip(np.diagonal(cov, axis1=1, axis2=2), 0.0, None))
        return mean - k * sd, mean + k * sd
