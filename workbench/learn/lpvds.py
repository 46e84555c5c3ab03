"""LPV-DS: a linear parameter varying dynamical system, convex in its gains (after Figueroa &
Billard, CoRL 2018, first order, Lyapunov function V = |x - x*|^2, i.e. P = I).

    xdot = f(x) = sum_k h_k(x) A_k (x - x*),   h_k(x) = pi_k N(x; mu_k, Sigma_k) / sum_i ...,

fitted in two steps:

1. a Gaussian mixture on the positions alone (scikit-learn EM), kept fixed;
2. the gains by least squares on the velocities under the stability constraints,

       min_A  (1/N) sum_n |sum_k h_k(x_n) A_k (x_n - x*) - xdot_n|^2 + reg_A sum_k |A_k|_F^2 / K
       s.t.   A_k + A_k^T <= -2 eps I   for every k,

   a convex problem (a quadratic objective over a product of convex sets). It is solved by
   accelerated projected gradient (FISTA with adaptive restart, ``fit_gains``): the projection
   onto each set is exact (``workbench.learn.ds.project_contracting``), step 1 / L with L the
   objective's Lipschitz constant, started from the unconstrained least-squares solution
   projected. The bench (``bench/seds_lasa.py``) checks it reaches the optimum a conic solver
   (cvxpy) finds.

As in SEDS (``workbench.learn.seds``), positions (relative to x*) and velocities are divided by
their overall RMS before fitting (a scalar scaling keeps the constraints), ``eps`` is a margin in
those units and fitted attributes are in the original units. Compared with SEDS the mixture is not
adapted to the velocities (SEDS optimises priors, means and covariances with the gains, a
non-convex problem); the fit is one EM run plus one small convex solve.

Estimator contract: scikit-learn's; the same ``fit`` / ``predict`` / ``step`` / ``substeps`` /
``rollout`` / ``is_stable(dt=)`` as SEDS (``workbench.learn.ds.MixtureDS``); JSON persistence
(format tag ``workbench.LPVDS/1``).
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator

from workbench.learn._checks import check_float, check_int, check_random_state
from workbench.learn.ds import MixtureDS, project_contracting
from workbench.learn.persist import JsonModel


def fit_gains(H, X, V, eps: float, reg: float = 0.0, max_iter: int = 5000, tol: float = 1e-9):
    """The gains of ``xdot = sum_k h_k(x) A_k x`` by constrained least squares (see the module
    docstring), by FISTA with adaptive restart.

    Parameters
    ----------
    H : ndarray of shape (n, K)
        Weights h_k(x_n).
    X, V : ndarray of shape (n, d)
        Positions (relative to the target) and velocities.
    eps : float
        Margin: A_k + A_k^T <= -2 eps I.
    reg : float
        Ridge weight, reg * sum_k |A_k|_F^2 / K.
    max_iter : int
        Iterations at most.
    tol : float
        Stop when a step changes the gains by less than tol * (1 + |A|_F).

    Returns
    -------
    A : ndarray of shape (K, d, d)
    objective : float
    n_iter : int
    converged : bool
    """
    n, K = H.shape
    d = X.shape[1]
    Z = (H[:, :, None] * X[:, None, :]).reshape(n, K * d)  # prediction_i = Z @ B[i]
    G = Z.T @ Z / n + (reg / K) * np.eye(K * d)
    C = V.T @ Z / n                                          # (d, K d)
    c0 = float(np.sum(V ** 2)) / n

    def project(B):
        A = B.reshape(d, K, d).transpose(1, 0, 2)
        return project_contracting(A, eps).transpose(1, 0, 2).reshape(d, K * d)

    step = 1.0 / (2.0 * float(np.linalg.eigvalsh(G)[-1]))
    B = project(np.linalg.lstsq(G, C.T, rcond=None)[0].T)
    Y, t, converged, it = B, 1.0, False, 0
    for it in range(1, int(max_iter) + 1):
        B_new = project(Y - step * 2.0 * (Y @ G - C))
        delta = B_new - B
        if np.sum((Y - B_new) * delta) > 0:  # momentum points uphill: restart
            t = 1.0
        t_new = 0.5 * (1.0 + np.sqrt(1.0 + 4.0 * t * t))
        Y = B_new + ((t - 1.0) / t_new) * delta
        B, t = B_new, t_new
        if np.linalg.norm(delta) <= tol * (1.0 + np.linalg.norm(B)):
            converged = True
            break
    objective = float(np.sum((B @ G) * B) - 2.0 * np.sum(C * B) + c0)
    return B.reshape(d, K, d).transpose(1, 0, 2).copy(), objective, it, converged


def fit_mixture(X, n_components: int, random_state=None, reg_covar: float = 1e-4, max_iter: int = 100):
    """The position mixture of step 1: sklearn ``GaussianMixture`` (full covariances, k-means
    initialisation) on X; returns (priors, means, covariances, responsibilities of X)."""
    from sklearn.mixture import GaussianMixture

    gm = GaussianMixture(n_components, covariance_type="full", reg_covar=reg_covar, max_iter=max_iter,
                         random_state=random_state).fit(X)
    return gm.weights_, gm.means_, gm.covariances_, gm.predict_proba(X)


class LPVDS(MixtureDS, JsonModel, BaseEstimator):
    """LPV-DS learner (see the module docstring): xdot = f(x), globally asymptotically stable at
    the target x*, with a fixed position mixture and convex least-squares gains.

    Parameters
    ----------
    n_components : int, default=3
        Number of Gaussians K.
    random_state : int, RandomState instance or None, default=None
        Seed of the EM (k-means) initialisation.
    eps : float, default=0.1
        Margin, A_k + A_k^T <= -2 eps I in scaled units (as SEDS's ``eps``).
    reg_A : float, default=1e-3
        Ridge weight reg_A * sum_k |A_k|_F^2 / K in scaled units (as SEDS's ``reg_A``).
    max_iter : int, default=5000
        FISTA iterations at most.
    tol : float, default=1e-6
        FISTA's relative step tolerance (on the 30 LASA motions within 1e-6 of the optimal
        objective cvxpy finds, ``bench/seds_lasa.py``).
    em_max_iter : int, default=100
        EM iterations of the position mixture.
    reg_covar : float, default=1e-4
        sklearn GaussianMixture ``reg_covar`` in scaled units.

    Attributes
    ----------
    priors_ : ndarray of shape (n_components,)
    means_ : ndarray of shape (n_components, n_dims)
        Means of the position mixture, original units.
    covariances_ : ndarray of shape (n_components, n_dims, n_dims)
    A_ : ndarray of shape (n_components, n_dims, n_dims)
        The gains (A_k + A_k^T negative definite).
    target_ : ndarray of shape (n_dims,)
        The attractor x*.
    n_features_in_ : int
    n_iter_, converged_, objective_value_, fit_time_
        The gains' solve: FISTA iterations, whether the tolerance was met, the objective (scaled
        units) and the wall clock seconds of ``fit``.
    """

    _fitted_attributes = ("priors_", "means_", "covariances_", "A_", "target_")

    def __init__(self, n_components: int = 3, random_state=None, eps: float = 0.1, reg_A: float = 1e-3,
                 max_iter: int = 5000, tol: float = 1e-6, em_max_iter: int = 100, reg_covar: float = 1e-4):
        self.n_components = n_components
        self.random_state = random_state
        self.eps = eps
        self.reg_A = reg_A
        self.max_iter = max_iter
        self.tol = tol
        self.em_max_iter = em_max_iter
        self.reg_covar = reg_covar

    def _check_params(self):
        check_int("n_components", self.n_components)
        check_random_state("random_state", self.random_state)
        check_float("eps", self.eps, strict=True)
        check_float("reg_A", self.reg_A)
        check_int("max_iter", self.max_iter)
        check_float("tol", self.tol)
        check_int("em_max_iter", self.em_max_iter)
        check_float("reg_covar", self.reg_covar)

    def _fit_scaled(self, Xs, Vs, sx, sv, target):
        K = int(self.n_components)
        priors, means, covs, H = fit_mixture(Xs, K, self.random_state, self.reg_covar, int(self.em_max_iter))
        A, obj, it, ok = self._solve_gains(H, Xs, Vs)
        self.priors_ = np.asarray(priors, float)
        self.means_ = means * sx + target
        self.covariances_ = covs * sx ** 2
        self.A_ = A * (sv / sx)
        self.n_iter_, self.converged_, self.objective_value_ = int(it), bool(ok), float(obj)

    def _solve_gains(self, H, Xs, Vs):
        """Step 2 (scaled units) -> (A, objective, iterations, converged); a subclass may solve
        it otherwise (the bench's cvxpy check)."""
        return fit_gains(H, Xs, Vs, float(self.eps), float(self.reg_A), int(self.max_iter), float(self.tol))

    def _check_loaded(self):
        K, d = self.A_.shape[0], self.target_.shape[0]
        if (self.A_.shape != (K, d, d) or self.priors_.shape != (K,) or self.means_.shape != (K, d)
                or self.covariances_.shape != (K, d, d)):
            raise ValueError(f"shapes of priors_ {self.priors_.shape}, means_ {self.means_.shape}, "
                             f"covariances_ {self.covariances_.shape}, A_ {self.A_.shape} and target_ "
                             f"{self.target_.shape} do not agree")

    def _position_mixture(self):
        return self.priors_, self.means_, self.covariances_

    def is_stable(self, dt: float | None = None) -> bool:
        """Whether every A_k + A_k^T is negative definite (then V = |x - x*|^2 decreases along
        every trajectory: x* is globally asymptotically stable); with ``dt``, also every
        ||I + dt A_k||_2 < 1 (each Euler step x <- x + dt f(x) is a contraction towards x*)."""
        self._check_fitted()
        return self._gains_contract(dt)
