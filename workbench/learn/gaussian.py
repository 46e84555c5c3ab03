"""Gaussian mixture math shared by the learners (SEDS, the coupled GMR): log-densities through
Cholesky factors and responsibilities by log-sum-exp.

Conventions: K components, n points, d dimensions; a covariance Sigma_k is given by its lower
Cholesky factor L_k (Sigma_k = L_k L_k^T), shape (K, d, d).
"""

from __future__ import annotations

import numpy as np

LOG_2PI = float(np.log(2.0 * np.pi))


def cholesky(covariances, name: str = "covariances") -> np.ndarray:
    """Lower Cholesky factors of covariances (K, d, d) -> (K, d, d).

    Raises
    ------
    ValueError
        A covariance is not positive definite (the message starts with ``name``).
    """
    try:
        return np.linalg.cholesky(np.asarray(covariances, float))
    except np.linalg.LinAlgError as exc:
        raise ValueError(f"{name}: not positive definite ({exc})") from exc


def log_gaussian_residuals(residuals, chol):
    """log N(u; 0, L_k L_k^T) of residuals per component.

    Parameters
    ----------
    residuals : ndarray of shape (K, n, d)
        u_kn, e.g. x_n - mu_k.
    chol : ndarray of shape (K, d, d)
        Lower Cholesky factors L_k.

    Returns
    -------
    log_density : ndarray of shape (n, K)
    whitened : ndarray of shape (K, n, d)
        z_kn = L_k^-1 u_kn (so that the Mahalanobis distance is |z_kn|^2).
    chol_inv : ndarray of shape (K, d, d)
        L_k^-1 (lower triangular).
    """
    U = np.asarray(residuals, float)
    d = U.shape[2]
    chol_inv = np.linalg.inv(chol)
    Z = U @ np.swapaxes(chol_inv, 1, 2)                    # (K, n, d): L_k^-1 u_kn
    logdet = np.sum(np.log(np.diagonal(chol, axis1=1, axis2=2)), axis=1)   # log |L_k|
    ll = -0.5 * np.sum(Z ** 2, axis=2) - logdet[:, None] - 0.5 * d * LOG_2PI
    return ll.T, Z, chol_inv


def log_gaussian(X, means, chol):
    """log N(x_n; mu_k, L_k L_k^T).

    Parameters
    ----------
    X : ndarray of shape (n, d)
    means : ndarray of shape (K, d)
    chol : ndarray of shape (K, d, d)
        Lower Cholesky factors of the covariances.

    Returns
    -------
    log_density : ndarray of shape (n, K)
    whitened : ndarray of shape (K, n, d)
        L_k^-1 (x_n - mu_k).
    chol_inv : ndarray of shape (K, d, d)
    """
    X = np.asarray(X, float)
    return log_gaussian_residuals(X[None, :, :] - np.asarray(means, float)[:, None, :], chol)


def logsumexp(a, axis=None, keepdims: bool = False):
    """log(sum(exp(a))) along ``axis``, shifted by the maximum (-inf where every term is -inf);
    numpy only (scipy's version costs ~0.3 ms a call on the learners' small arrays)."""
    a = np.asarray(a, float)
    m = np.max(a, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    with np.errstate(divide="ignore"):
        out = m + np.log(np.sum(np.exp(a - m), axis=axis, keepdims=True))
    return out if keepdims else (np.squeeze(out, axis=axis) if axis is not None else out.reshape(()))


def log_normalize(log_joint):
    """Responsibilities in log space from log(pi_k N_k(x_n)).

    Parameters
    ----------
    log_joint : ndarray of shape (n, K)

    Returns
    -------
    log_resp : ndarray of shape (n, K)
        log h_k(x_n) = log_joint - logsumexp_k(log_joint); rows sum to 1 after exp, finite even
        far from every component.
    log_marginal : ndarray of shape (n, 1)
        log sum_k pi_k N_k(x_n), the mixture's log-density.
    """
    lse = logsumexp(log_joint, axis=1, keepdims=True)
    return log_joint - lse, lse


def log_priors(priors) -> np.ndarray:
    """log pi_k (K,), -inf for a zero prior (without a warning)."""
    with np.errstate(divide="ignore"):
        return np.log(np.asarray(priors, float))


def responsibilities(X, priors, means, chol) -> np.ndarray:
    """h_k(x_n) = pi_k N(x_n; mu_k, Sigma_k) / sum_i pi_i N(x_n; mu_i, Sigma_i).

    Parameters
    ----------
    X : ndarray of shape (n, d)
    priors : ndarray of shape (K,)
    means : ndarray of shape (K, d)
    chol : ndarray of shape (K, d, d)
        Lower Cholesky factors of the covariances.

    Returns
    -------
    resp : ndarray of shape (n, K)
        Rows sum to 1 (computed with log-sum-exp).
    """
    ll, _, _ = log_gaussian(X, means, chol)
    return np.exp(log_normalize(ll + log_priors(priors))[0])
