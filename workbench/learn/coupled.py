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

Covariance (eq. 12) -- design choice
------------------------------------
The paper writes the conditional covariance as

    Sigma_cp = sum_k h_k(phi) [Sigma_cp^k - Sigma_cp,m^k (Sigma_m^k)^-1 Sigma_m,cp^k],

i.e. only the responsibility-weighted *within-component* covariances C_k. That omits the spread of
the component means m_k(phi) around the mixture mean, so where two components with different
means overlap in phi (a bimodal conditional) it underestimates the uncertainty (the band can be
much narrower than the data). This module uses the full law of total covariance

    Sigma_cp = sum_k h_k (C_k + m_k m_k^T) - mu mu^T
             = sum_k h_k C_k + sum_k h_k (m_k - mu)(m_k - mu)^T,

which is what ``gmr``'s ``GMM.condition(...).to_mvn()`` returns and which reduces to the paper's
form when a single component is responsible. ``condition(..., total=False)`` gives the paper's
form for comparison.

Other choices
-------------
* EM is scikit-learn's ``GaussianMixture`` (full covariances, k-means initialisation seeded with
  ``random_state``). It runs on z-scored columns [phi, xi_cp] (each column divided by its standard
  deviation after removing its mean, so that k-means and ``reg_covar`` do not depend on the units,
  e.g. um against N); the fitted parameters are mapped back exactly (an affine map of a GMM is a
  GMM) and stored in the original units. ``reg_covar`` is therefore in standardised units.
* Responsibilities are computed in log space with log-sum-exp, so queries far from every
  component still give finite, normalised weights.
* phi must be >= 0 (it is a norm); predicting outside the demonstrated range of phi extrapolates
  with the nearest components' regression lines, as GMR always does.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from scipy.special import logsumexp
from sklearn.exceptions import NotFittedError
from sklearn.mixture import GaussianMixture

_FORMAT = "workbench.coupled_gmr/1"
_LOG_2PI = float(np.log(2.0 * np.pi))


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


def _log_resp(priors, means_in, chol_in, x):
    """log h_k(x) (n, K) from the input marginals; chol_in are Cholesky factors (K, d, d)."""
    diff = x[None, :, :] - means_in[:, None, :]                            # (K, n, d)
    z = np.linalg.solve(chol_in, np.swapaxes(diff, 1, 2))                  # (K, d, n): L^-1 diff
    maha = np.sum(z * z, axis=1).T                                         # (n, K)
    logdet = 2.0 * np.sum(np.log(np.diagonal(chol_in, axis1=1, axis2=2)), axis=1)  # (K,)
    with np.errstate(divide="ignore"):
        logp = np.log(priors)[None, :]
    logn = logp - 0.5 * (maha + logdet[None, :] + x.shape[1] * _LOG_2PI)
    return logn - logsumexp(logn, axis=1, keepdims=True)


def responsibilities(priors, means, covariances, x, in_idx):
    """h_k(x) = pi_k N(x; mu_k^in, Sigma_k^in) / sum_i (...), (n, K), computed with log-sum-exp.

    x: (n, len(in_idx)) values of the dimensions ``in_idx`` (a (n,) array if one input dimension).
    """
    priors, means, covariances = _check_gmm(priors, means, covariances)
    i = _check_idx("in_idx", in_idx, means.shape[1])
    x = _check_x(x, i.size)
    chol = _cholesky(covariances[:, i[:, None], i[None, :]], "covariances[in_idx, in_idx]")
    return np.exp(_log_resp(priors, means[:, i], chol, x))


def _cholesky(S, name):
    try:
        return np.linalg.cholesky(S)
    except np.linalg.LinAlgError as exc:
        raise ValueError(f"{name}: not positive definite ({exc})") from exc


def condition(priors, means, covariances, x, in_idx, out_idx=None, total=True):
    """Gaussian mixture regression: mean and covariance of p(y | x) for each query, vectorised.

    Parameters
    ----------
    priors, means, covariances : a full-covariance GMM over D dimensions, shapes (K,), (K, D),
        (K, D, D).
    x : (n, len(in_idx)) values of the conditioning dimensions; with one input dimension a (n,)
        array (or a scalar) is n queries.
    in_idx : indices of the conditioning dimensions.
    out_idx : indices of the output dimensions (default: all the others, in order).
    total : True (default) -> the law of total covariance
        sum_k h_k (C_k + m_k m_k^T) - mu mu^T, i.e. the covariance of the conditional mixture (what
        gmr's ``condition().to_mvn()`` gives); False -> the paper's eq. 12, sum_k h_k C_k, which
        leaves out the spread of the component means (see the module docstring).

    Returns
    -------
    mean : (n, d_out) conditional expectation sum_k h_k m_k(x) (eq. 7 / the GMR of eq. 5).
    cov : (n, d_out, d_out) conditional covariance.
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

    S_ii = covariances[:, i[:, None], i[None, :]]                          # (K, di, di)
    S_oi = covariances[:, o[:, None], i[None, :]]                          # (K, do, di)
    S_oo = covariances[:, o[:, None], o[None, :]]                          # (K, do, do)
    chol = _cholesky(S_ii, "covariances[in_idx, in_idx]")
    # regression matrices A_k = S_oi S_ii^-1 (solve S_ii A^T = S_io) and conditional covariances
    A = np.swapaxes(np.linalg.solve(S_ii, np.swapaxes(S_oi, 1, 2)), 1, 2)  # (K, do, di)
    C = S_oo - A @ np.swapaxes(S_oi, 1, 2)                                 # (K, do, do)
    C = 0.5 * (C + np.swapaxes(C, 1, 2))

    h = np.exp(_log_resp(priors, means[:, i], chol, x))                    # (n, K)
    diff = x[:, None, :] - means[None, :, i]                               # (n, K, di)
    m = means[None, :, o] + np.einsum("koi,nki->nko", A, diff)             # (n, K, do)
    mean = np.einsum("nk,nko->no", h, m)
    cov = np.einsum("nk,kab->nab", h, C)
    if total:
        dm = m - mean[:, None, :]
        cov = cov + np.einsum("nk,nka,nkb->nab", h, dm, dm)
    return mean, cov


# ---------------------------------------------------------------------- estimator
class CoupledGMR:
    """p(xi_cp, phi(xi)) as a GMM (EM), with phi(xi) = ||xi - target||; GMR gives E[xi_cp | phi]
    (eq. 7) and the conditional covariance (eq. 12, law-of-total-covariance form, see the module
    docstring), so a k-sigma band comes out.

    Parameters
    ----------
    n_components : number of Gaussians K.
    reg_covar : added to the covariance diagonals during EM, in standardised units (default 1e-6).
    random_state : seed of the EM's k-means initialisation (int for reproducible fits).
    max_iter : maximum EM iterations per initialisation (default 500).
    n_init : number of EM initialisations, the best likelihood is kept (default 1).

    Fitted attributes
    -----------------
    priors_ (K,), means_ (K, 1 + d_cp), covariances_ (K, 1 + d_cp, 1 + d_cp) -- column 0 is phi,
    columns 1: are xi_cp, original units; target_ (d,); n_features_in_ = d (state dimension);
    n_outputs_ = d_cp; progress_range_ (min, max) of the training phi; converged_, n_iter_ (EM).
    """

    def __init__(self, n_components=3, reg_covar=1e-6, random_state=None, max_iter=500, n_init=1):
        self.n_components = n_components
        self.reg_covar = reg_covar
        self.random_state = random_state
        self.max_iter = max_iter
        self.n_init = n_init

    # ------------------------------------------------------------------ input checking
    @staticmethod
    def _as_list(name, arrays):
        if isinstance(arrays, np.ndarray) and arrays.ndim in (1, 2):
            arrays = [arrays]  # one demonstration
        if arrays is None or isinstance(arrays, (str, bytes)):
            raise ValueError(f"{name}: expected a list of (T_n, d) arrays, got "
                             f"{type(arrays).__name__}")
        try:
            out = [np.asarray(a, float) for a in arrays]
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name}: expected a list of (T_n, d) float arrays ({exc})") from exc
        if not out:
            raise ValueError(f"{name}: expected a non-empty list of (T_n, d) arrays")
        for n, a in enumerate(out):
            if a.ndim == 1:
                out[n] = a = a.reshape(-1, 1)  # a (T_n,) array is a scalar signal
            if a.ndim != 2 or a.shape[0] < 1 or a.shape[1] < 1:
                raise ValueError(f"{name}[{n}]: expected a (T_n, d) array, got shape {a.shape}")
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{name}[{n}]: contains non-finite values")
            if a.shape[1] != out[0].shape[1]:
                raise ValueError(f"{name}[{n}]: dimension {a.shape[1]} differs from {name}[0]'s "
                                 f"{out[0].shape[1]}")
        return out

    def _check_params(self):
        K = self.n_components
        if isinstance(K, bool) or not isinstance(K, (int, np.integer)) or K < 1:
            raise ValueError(f"n_components: expected a positive integer, got {K!r}")
        if not (np.isfinite(self.reg_covar) and self.reg_covar >= 0):
            raise ValueError(f"reg_covar: expected a non-negative float, got {self.reg_covar!r}")
        for p in ("max_iter", "n_init"):
            v = getattr(self, p)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"{p}: expected a positive integer, got {v!r}")

    def _check_fitted(self):
        if not hasattr(self, "priors_"):
            raise NotFittedError("CoupledGMR: not fitted, call fit() or load() first")

    # ------------------------------------------------------------------ fit
    def fit(self, states, coupled, target=None) -> "CoupledGMR":
        """Fit the joint GMM of [phi, xi_cp].

        states : list of (T_n, d) arrays, the dynamical system's state per demonstration (in its
            reference frame); a single (T, d) array is one demonstration.
        coupled : list of (T_n, d_cp) arrays, the coupled state at the same time steps.
        target : (d,) target xi*; None -> mean of the demonstrations' final states (eq. 8).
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
        """E[xi_cp | phi] for progress phi (n,) -> mean (n, d_cp) [, cov (n, d_cp, d_cp)]."""
        self._check_fitted()
        p = self._progress(progress)
        mean, cov = condition(self.priors_, self.means_, self.covariances_, p[:, None], [0])
        return (mean, cov) if return_cov else mean

    def progress(self, state):
        """phi = ||state - target_|| for (n, d) states -> (n,); a (d,) state -> (1,)."""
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

        state (n, d) -> as predict, mean (n, d_cp) [, cov (n, d_cp, d_cp)]; a single state (d,)
        -> mean (d_cp,) [, cov (d_cp, d_cp)] (convenient inside a control loop).
        """
        single = np.ndim(state) == 1
        out = self.predict(self.progress(state), return_cov=return_cov)
        if not single:
            return out
        return (out[0][0], out[1][0]) if return_cov else out[0]

    def band(self, progress, k=3.0):
        """Allowed band (lower, upper) = mean -/+ k sqrt(diag(cov)), each (n, d_cp)."""
        if not (np.isfinite(k) and k >= 0):
            raise ValueError(f"k: expected a non-negative number of standard deviations, got {k!r}")
        mean, cov = self.predict(progress, return_cov=True)
        sd = np.sqrt(np.clip(np.diagonal(cov, axis1=1, axis2=2), 0.0, None))
        return mean - k * sd, mean + k * sd

    # ------------------------------------------------------------------ persistence (JSON)
    _PARAMS = ("n_components", "reg_covar", "max_iter", "n_init")
    _FITTED = ("priors_", "means_", "covariances_", "target_")

    def save(self, path) -> None:
        """Write parameters and fitted model as JSON (floats as lists; repr floats round-trip
        exactly)."""
        self._check_fitted()
        rs = self.random_state
        if rs is not None and not isinstance(rs, (int, np.integer)):
            rs = None  # a RandomState / Generator cannot be serialised; the fitted model is kept
        doc = {"format": _FORMAT,
               "params": {p: (float(v) if p == "reg_covar" else int(v))
                          for p in self._PARAMS for v in [getattr(self, p)]},
               "random_state": None if rs is None else int(rs),
               "fitted": {a: np.asarray(getattr(self, a)).tolist() for a in self._FITTED},
               "n_features_in_": int(self.n_features_in_),
               "n_outputs_": int(self.n_outputs_),
               "progress_range_": list(self.progress_range_),
               "converged_": bool(self.converged_),
               "n_iter_": int(self.n_iter_)}
        Path(path).write_text(json.dumps(doc))

    @classmethod
    def load(cls, path) -> "CoupledGMR":
        try:
            doc = json.loads(Path(path).read_text())
        except json.JSONDecodeError as exc:
            raise ValueError(f"path: {path} is not JSON ({exc})") from exc
        if not isinstance(doc, dict) or doc.get("format") != _FORMAT:
            raise ValueError(f"path: {path} is not a saved CoupledGMR model (format {_FORMAT})")
        m = cls(random_state=doc["random_state"], **doc["params"])
        for a in cls._FITTED:
            setattr(m, a, np.asarray(doc["fitted"][a], float))
        _check_gmm(m.priors_, m.means_, m.covariances_)
        m.n_features_in_ = int(doc["n_features_in_"])
        m.n_outputs_ = int(doc["n_outputs_"])
        m.progress_range_ = tuple(float(v) for v in doc["progress_range_"])
        m.converged_ = bool(doc["converged_"])
        m.n_iter_ = int(doc["n_iter_"])
        return m
