"""The shared Gaussian mixture math (workbench.learn.gaussian) against scipy."""

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from workbench.learn import gaussian


def _gmm(K=3, d=2, seed=0):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(K, d, d))
    return rng.dirichlet(np.ones(K)), rng.normal(size=(K, d)) * 2, A @ np.swapaxes(A, 1, 2) + 0.2 * np.eye(d)


def test_log_density_matches_scipy():
    priors, means, covs = _gmm()
    X = np.random.default_rng(1).normal(size=(7, 2)) * 3
    ll, Z, Linv = gaussian.log_gaussian(X, means, gaussian.cholesky(covs))
    assert ll.shape == (7, 3) and Z.shape == (3, 7, 2) and Linv.shape == (3, 2, 2)
    want = np.column_stack([multivariate_normal(means[k], covs[k]).logpdf(X) for k in range(3)])
    np.testing.assert_allclose(ll, want, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.sum(Z ** 2, axis=2).T,  # Mahalanobis distances
                               [[(x - m) @ np.linalg.solve(c, x - m) for m, c in zip(means, covs)] for x in X],
                               rtol=1e-10)


def test_responsibilities_normalised_and_finite_far_away():
    priors, means, covs = _gmm()
    L = gaussian.cholesky(covs)
    X = np.array([[0.0, 0.0], [1e4, -1e5], [1e8, 1e8]])
    h = gaussian.responsibilities(X, priors, means, L)
    assert np.all(np.isfinite(h))
    np.testing.assert_allclose(h.sum(axis=1), 1.0, rtol=1e-12)
    dens = np.column_stack([p * multivariate_normal(m, c).pdf(X[:1]) for p, m, c in zip(priors, means, covs)])
    np.testing.assert_allclose(h[:1], dens / dens.sum(), rtol=1e-10)
    log_resp, log_marginal = gaussian.log_normalize(gaussian.log_gaussian(X, means, L)[0] + np.log(priors))
    np.testing.assert_allclose(np.exp(log_marginal[0, 0]), dens.sum(), rtol=1e-10)
    # a zero prior: that component never responsible, no warning
    h0 = gaussian.responsibilities(X[:1], np.array([0.0, 0.5, 0.5]), means, L)
    assert h0[0, 0] == 0.0 and np.isclose(h0.sum(), 1.0)


def test_cholesky_names_what_is_not_positive_definite():
    with pytest.raises(ValueError, match="covariances_: not positive definite"):
        gaussian.cholesky(np.array([[[1.0, 2.0], [2.0, 1.0]]]), "covariances_")
