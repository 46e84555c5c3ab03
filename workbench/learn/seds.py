"""SEDS: Stable Estimator of Dynamical Systems (Khansari-Zadeh & Billard, IEEE T-RO 2011).

A Gaussian mixture over [x; xdot] whose Gaussian mixture regression gives the autonomous system

    xdot = f(x) = sum_k h_k(x) A_k (x - x*),
    h_k(x) = pi_k N(x; mu_k^x, Sigma_k^x) / sum_i pi_i N(x; mu_i^x, Sigma_i^x),
    A_k = Sigma_k^{xdot x} (Sigma_k^x)^{-1},

with the SEDS sufficient conditions for global asymptotic stability of x* (Theorem 1 of the paper,
Lyapunov function V = |x - x*|^2): b_k = 0 in target coordinates (mu_k^xdot = A_k (mu_k^x - x*))
and A_k + A_k^T negative definite for every k.

Design choices
--------------
* Constraint handling by reparametrisation (instead of the paper's nonlinear-constraint solver):
  A_k = -(M_k M_k^T + eps I) + (S_k - S_k^T), M_k lower triangular, S_k strictly lower triangular.
  Then A_k + A_k^T = -2 (M_k M_k^T + eps I) is negative definite by construction, and every
  matrix whose symmetric part has eigenvalues <= -eps is reachable, so the constrained problem
  becomes an unconstrained one (eps > 0 is a margin, see ``eps`` below). b_k = 0 is built in by
  working in target coordinates and defining mu_k^xdot := A_k mu_k^x.
* Free parameters: prior logits w (priors = softmax(w)), mu_k^x, the Cholesky factor of Sigma_k^x
  (log-diagonal, lower bounded so covariances cannot collapse), M_k, S_k; for objective
  "likelihood" also the Cholesky factor of the conditional covariance C_k = Sigma_k^xdot -
  A_k Sigma_k^x A_k^T (so the joint covariance is positive definite by construction).
* Objectives: "mse" = mean over points of |f(x) - xdot|^2 (the paper's MSE criterion);
  "likelihood" = mean negative log-likelihood of the joint GMM with mu^xdot = A mu^x,
  Sigma^{xdot x} = A Sigma^x, which factorises as N(x; mu^x, Sigma^x) N(xdot; A x, C).
* Regularisation: a small ridge penalty on the A_k (``reg_A``), added to either objective.
* Optimiser: scipy L-BFGS-B with analytic gradients (derived by hand from the expressions above;
  bounds only on the Cholesky log-diagonals).
* Initialisation (``init``): "lpvds" (default) starts from the convex LPV-DS solution
  (``workbench.learn.lpvds``): EM on the positions alone, then the gains' constrained least squares
  for that fixed mixture (FISTA to a step tolerance of 1e-4, within ~1e-4 of the optimal objective
  on LASA; the symmetric part's projection floor is 1e-4 so that M_k has a Cholesky factor).
  SEDS's objective then starts at the LPV-DS optimum and L-BFGS-B moves the mixture and the gains
  together. "em" (the paper's): sklearn GaussianMixture (EM) on
  [x; xdot]; each EM regression matrix A_k = Sigma^{xdot x} (Sigma^x)^{-1} is projected onto the
  feasible set (symmetric part's eigenvalues clipped to <= -(eps + 0.05), skew part kept).
* Mixture term (``mixture_weight``, objective "mse", default 0 = the paper's MSE): adds
  mixture_weight times the mean negative log-likelihood of the positions under the position
  mixture, which keeps the mixture a density of the demonstrations while the MSE moves it.
* Defaults (init "lpvds", mixture_weight 0, max_iter 10) chosen on a validation split of the 30
  LASA motions disjoint from the bench's test demos (``bench/seds_lasa_select.py``: train demos
  0-2, validate on demo 3; ``bench/seds_lasa.py`` tests on demos 4-6), K = 6: the lowest mean
  the grid mixture_weight 0 / 0.1 / 0.3 x max_iter 10 / 15 / 25 gave mean validation velocity
  RMSEs of 10.07-10.43 mm/s (the convex LPV-DS 10.37); this setting tied for the lowest (10.075,
  against 10.074 for mixture_weight 0.1 with 25 iterations) and is the fastest.
  Longer runs overfit the 3-4 demonstrations of a LASA motion (300 iterations: 10.1-11.2; the EM
  start with 300 iterations: 11.6).
* Numerics: positions (relative to x*) and velocities are divided by one scalar each (their
  overall RMS) before optimisation; a scalar scaling preserves the negative definiteness of
  A_k + A_k^T. Fitted attributes are reported in the original units.
* Known limitation (of SEDS itself, not of this implementation): the constraints make
  V(x) = |x - x*|^2 a Lyapunov function, so the learnt velocity always points towards decreasing
  distance to x*; demonstrations that move away from the target for a while (LASA Angle, Sshape,
  ...) can only be approximated.
* For objective "mse" the conditional covariances Sigma^xdot - A Sigma^x A^T (not used by the
  regression) are set after the fit to the responsibility-weighted residual covariances.
* Estimator contract: scikit-learn's (``get_params`` / ``set_params`` / ``clone``; hyper-parameters
  are checked in ``fit``; ``NotFittedError`` before it); JSON persistence by
  ``workbench.learn.persist`` (format tag ``workbench.SEDS/1``); the Gaussian log-densities and
  responsibilities come from ``workbench.learn.gaussian``.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.optimize import minimize
from sklearn.base import BaseEstimator

from workbench.learn._checks import check_choice, check_float, check_int, check_random_state
from workbench.learn.ds import MixtureDS
from workbench.learn.gaussian import log_gaussian, log_gaussian_residuals, log_normalize, logsumexp
from workbench.learn.lpvds import fit_gains, fit_mixture
from workbench.learn.persist import JsonModel

_OBJECTIVES = ("mse", "likelihood")
_INITS = ("lpvds", "em")


@functools.lru_cache(maxsize=None)
def _tril_idx(d: int, strict: bool = False):
    return np.tril_indices(d, -1 if strict else 0)


class SEDS(MixtureDS, JsonModel, BaseEstimator):
    """SEDS dynamical system learner (see the module docstring): xdot = f(x), globally
    asymptotically stable at the target x*.

    Parameters
    ----------
    n_components : int, default=3
        Number of Gaussians K.
    objective : {"mse", "likelihood"}, default="mse"
    random_state : int, RandomState instance or None, default=None
        Seed of the EM initialisation.
    max_iter : int, default=10
        Maximum L-BFGS-B iterations (from the LPV-DS start few are needed, and more overfit small
        data sets, module docstring; the paper's EM start needs hundreds).
    tol : float, default=1e-7
        L-BFGS-B ``ftol`` relative tolerance on the objective.
    eps : float, default=0.1
        Margin of negative definiteness, A_k + A_k^T <= -2 eps I in scaled units (positions and
        velocities divided by their RMS). It is a guaranteed minimum contraction rate of
        |x - x*| (eps * v_rms / x_rms per second): with a tiny margin, mostly rotational
        components far from the data make the (still stable) system converge very slowly.
    min_std : float, default=1e-2
        Lower bound of the Cholesky diagonals of Sigma^x and C, in scaled units.
    em_max_iter : int, default=100
        EM iterations of the initialisation.
    reg_covar : float, default=1e-4
        sklearn GaussianMixture ``reg_covar`` in scaled units.
    reg_A : float, default=1e-3
        Weight of the ridge penalty reg_A * sum_k |A_k|_F^2 / K (scaled units) added to either
        objective; it keeps narrow components from taking extreme gains that do not generalise
        to held-out demonstrations.
    init : {"lpvds", "em"}, default="lpvds"
        The start of the optimisation (module docstring).
    mixture_weight : float, default=0.0
        Weight of the positions' mean negative log-likelihood added to objective "mse" (module
        docstring); 0 = the paper's MSE.

    Attributes
    ----------
    priors_ : ndarray of shape (n_components,)
    means_ : ndarray of shape (n_components, 2 * n_dims)
        Means of [x; xdot], original units.
    covariances_ : ndarray of shape (n_components, 2 * n_dims, 2 * n_dims)
    A_ : ndarray of shape (n_components, n_dims, n_dims)
        The components' linear systems (A_k + A_k^T negative definite).
    target_ : ndarray of shape (n_dims,)
        The attractor x*.
    n_features_in_ : int
        n_dims.
    d_, K_ : int
        n_dims and n_components.
    n_iter_, converged_, objective_value_, initial_objective_value_, fit_time_
        The L-BFGS-B run: iterations, success, final and initial objective (scaled units), wall
        clock seconds of ``fit``.
    """

    _fitted_attributes = ("priors_", "means_", "covariances_", "A_", "target_")

    def __init__(self, n_components: int = 3, objective: str = "mse", random_state=None,
                 max_iter: int = 10, tol: float = 1e-7, eps: float = 0.1,
                 min_std: float = 1e-2, em_max_iter: int = 100, reg_covar: float = 1e-4,
                 reg_A: float = 1e-3, init: str = "lpvds", mixture_weight: float = 0.0):
        self.n_components = n_components
        self.objective = objective
        self.random_state = random_state
        self.max_iter = max_iter
        self.tol = tol
        self.eps = eps
        self.min_std = min_std
        self.em_max_iter = em_max_iter
        self.reg_covar = reg_covar
        self.reg_A = reg_A
        self.init = init
        self.mixture_weight = mixture_weight

    # ------------------------------------------------------------------ input checking
    def _check_params(self):
        check_int("n_components", self.n_components)
        check_choice("objective", self.objective, _OBJECTIVES)
        check_random_state("random_state", self.random_state)
        check_int("max_iter", self.max_iter)
        check_float("tol", self.tol)
        check_float("eps", self.eps, strict=True)
        check_float("min_std", self.min_std, strict=True)
        check_int("em_max_iter", self.em_max_iter)
        check_float("reg_covar", self.reg_covar)
        check_float("reg_A", self.reg_A)
        check_choice("init", self.init, _INITS)
        check_float("mixture_weight", self.mixture_weight)

    # ------------------------------------------------------------------ fit
    def _fit_scaled(self, Xs, Vs, sx, sv, target):
        self.d_, self.K_ = Xs.shape[1], int(self.n_components)
        theta0 = self._init_params(Xs, Vs)
        bounds = self._bounds()
        fun = self._mse if self.objective == "mse" else self._nll
        res = minimize(fun, theta0, args=(Xs, Vs), jac=True, method="L-BFGS-B", bounds=bounds,
                       options={"maxiter": int(self.max_iter), "ftol": float(self.tol)})
        self.n_iter_ = int(res.nit)
        self.converged_ = bool(res.success)
        self.objective_value_ = float(res.fun)
        self.initial_objective_value_ = float(fun(theta0, Xs, Vs)[0])
        self._export(res.x, sx, sv, target, Xs, Vs)

    # ------------------------------------------------------------------ parameter vector
    def _layout(self):
        d, K = self.d_, self.K_
        nt, ns = d * (d + 1) // 2, d * (d - 1) // 2
        sizes = [("w", K), ("mu", K * d), ("L", K * nt), ("M", K * nt), ("S", K * ns)]
        if self.objective == "likelihood":
            sizes.append(("C", K * nt))
        out, o = {}, 0
        for name, n in sizes:
            out[name] = slice(o, o + n)
            o += n
        return out, o

    def _chol_from(self, vec):
        """(K*nt,) -> (K, d, d) lower triangular with exp'ed diagonal."""
        d, K = self.d_, self.K_
        r, c = _tril_idx(d)
        L = np.zeros((K, d, d))
        L[:, r, c] = vec.reshape(K, -1)
        di = np.arange(d)
        L[:, di, di] = np.exp(L[:, di, di])
        return L

    def _chol_to(self, L):
        d = self.d_
        r, c = _tril_idx(d)
        L = L.copy()
        di = np.arange(d)
        L[:, di, di] = np.log(L[:, di, di])
        return L[:, r, c].reshape(-1)

    def _chol_grad(self, L, G):
        """Gradient wrt the packed parameters of a Cholesky factor from dF/dL (full matrix)."""
        d = self.d_
        r, c = _tril_idx(d)
        G = G.copy()
        di = np.arange(d)
        G[:, di, di] *= L[:, di, di]
        return G[:, r, c].reshape(-1)

    def _unpack(self, theta):
        d, K = self.d_, self.K_
        lay, _ = self._layout()
        w = theta[lay["w"]]
        mu = theta[lay["mu"]].reshape(K, d)
        L = self._chol_from(theta[lay["L"]])
        r, c = _tril_idx(d)
        M = np.zeros((K, d, d))
        M[:, r, c] = theta[lay["M"]].reshape(K, -1)
        rs, cs = _tril_idx(d, strict=True)
        S = np.zeros((K, d, d))
        S[:, rs, cs] = theta[lay["S"]].reshape(K, -1)
        A = -(M @ M.transpose(0, 2, 1) + self.eps * np.eye(d)) + (S - S.transpose(0, 2, 1))
        C = self._chol_from(theta[lay["C"]]) if "C" in lay else None
        return w, mu, L, M, A, C

    def _bounds(self):
        d, K = self.d_, self.K_
        lay, n = self._layout()
        lo = np.full(n, -np.inf)
        r, c = _tril_idx(d)
        diag = np.tile(r == c, K)
        for name in ("L", "C"):
            if name in lay:
                seg = lo[lay[name]]
                seg[diag] = np.log(self.min_std)
                lo[lay[name]] = seg
        return [(None if np.isinf(a) else a, None) for a in lo]

    def _project_A(self, A, floor: float):
        """Feasible (M, S) of an unconstrained A: the symmetric part's eigenvalues clipped to
        <= -(eps + floor), the skew part kept (``floor`` > 0 keeps M's Cholesky factor regular)."""
        d = self.d_
        sym = 0.5 * (A + A.T)
        skew = 0.5 * (A - A.T)
        lam, U = np.linalg.eigh(-sym - self.eps * np.eye(d))
        lam = np.maximum(lam, floor)
        M = np.linalg.cholesky(U @ np.diag(lam) @ U.T)
        S = np.tril(skew, -1)
        return M, S

    def _init_mixture(self, Xs, Vs):
        """Initial priors (K,), position means (K, d) and covariances (K, d, d), responsibilities
        (n, K), gains (K, d, d) and the floor of their projection (``_project_A``)."""
        d, K = self.d_, self.K_
        if self.init == "lpvds":  # the convex LPV-DS optimum for a fixed position mixture
            priors, mu, Sx, resp = fit_mixture(Xs, K, self.random_state, self.reg_covar, int(self.em_max_iter))
            A0 = fit_gains(resp, Xs, Vs, float(self.eps), float(self.reg_A), tol=1e-4)[0]
            return priors, mu, Sx, resp, A0, 1e-4
        from sklearn.mixture import GaussianMixture

        Z = np.hstack([Xs, Vs])
        gm = GaussianMixture(K, covariance_type="full", reg_covar=self.reg_covar,
                             max_iter=self.em_max_iter, random_state=self.random_state).fit(Z)
        Sx = gm.covariances_[:, :d, :d]
        A0 = np.array([gm.covariances_[k, d:, :d] @ np.linalg.inv(Sx[k]) for k in range(K)])
        # 0.05: keep the initial system clearly contracting
        return gm.weights_, gm.means_[:, :d], Sx, gm.predict_proba(Z), A0, 0.05

    def _init_params(self, Xs, Vs):
        d, K = self.d_, self.K_
        priors, mu, Sx, resp, A0, floor = self._init_mixture(Xs, Vs)
        lay, n = self._layout()
        theta = np.zeros(n)
        theta[lay["w"]] = np.log(np.maximum(priors, 1e-12))
        theta[lay["mu"]] = mu.reshape(-1)
        Lx = np.linalg.cholesky(Sx)
        Lx[:, np.arange(d), np.arange(d)] = np.maximum(Lx[:, np.arange(d), np.arange(d)],
                                                       self.min_std * 1.01)
        theta[lay["L"]] = self._chol_to(Lx)
        r, c = _tril_idx(d)
        rs, cs = _tril_idx(d, strict=True)
        Ms, Ss, As = [], [], []
        for k in range(K):
            M, S = self._project_A(A0[k], floor)
            Ms.append(M[r, c])
            Ss.append(S[rs, cs])
            As.append(-(M @ M.T + self.eps * np.eye(d)) + (S - S.T))
        theta[lay["M"]] = np.concatenate(Ms)
        theta[lay["S"]] = np.concatenate(Ss) if Ss and Ss[0].size else theta[lay["S"]]
        Cs = []
        for k in range(K):
            R = Vs - Xs @ As[k].T
            wk = resp[:, k] / max(resp[:, k].sum(), 1e-12)
            Ck = (wk[:, None] * R).T @ R + 1e-3 * np.eye(d)
            Cs.append(np.linalg.cholesky(Ck))
        Cs = np.array(Cs)
        Cs[:, np.arange(d), np.arange(d)] = np.maximum(Cs[:, np.arange(d), np.arange(d)],
                                                       self.min_std * 1.01)
        if "C" in lay:
            theta[lay["C"]] = self._chol_to(Cs)
        return theta

    # ------------------------------------------------------------------ objectives
    @staticmethod
    def _grad_gauss(E, Z, Linv):
        """Given E (N, K) = dF/dlogN_nk, return dF/dmu (K, d) and dF/dL (K, d, d, lower)."""
        Ek = E.T                                                 # (K, N)
        EZ = Ek[:, :, None] * Z                                  # (K, N, d)
        wz = EZ.sum(1)                                           # sum_n e z
        gmu = (np.swapaxes(Linv, 1, 2) @ wz[:, :, None])[:, :, 0]  # L^-T sum e z
        ZZ = np.swapaxes(EZ, 1, 2) @ Z                           # sum_n e z z^T
        d = Z.shape[2]
        gL = np.swapaxes(Linv, 1, 2) @ (ZZ - Ek.sum(1)[:, None, None] * np.eye(d))
        return gmu, np.tril(gL)

    def _grad_A(self, GA, M):
        """dF/dA (K, d, d) -> packed gradients wrt M and S."""
        d = self.d_
        r, c = _tril_idx(d)
        rs, cs = _tril_idx(d, strict=True)
        gM = -(GA + GA.transpose(0, 2, 1)) @ M
        gS = GA - GA.transpose(0, 2, 1)
        return gM[:, r, c].reshape(-1), gS[:, rs, cs].reshape(-1)

    def _mse(self, theta, X, V):
        w, mu, L, M, A, _ = self._unpack(theta)
        N = X.shape[0]
        lg, Z, Linv = log_gaussian(X, mu, L)                    # (N, K), (K, N, d), (K, d, d)
        lw = w - logsumexp(w)
        log_h, lse = log_normalize(lg + lw)
        H = np.exp(log_h)                                        # (N, K)
        Y = X @ np.swapaxes(A, 1, 2)                             # (K, N, d): A_k x_n
        Ht = H.T[:, :, None]                                     # (K, N, 1)
        P = np.sum(Ht * Y, axis=0)
        R = P - V
        f = np.sum(R ** 2) / N
        G = 2.0 * R / N                                          # dF/dP
        GA = np.swapaxes(Ht * G, 1, 2) @ X                       # sum_n h_nk g_n x_n^T
        Cnk = np.sum(Y * G, axis=2).T
        E = H * (Cnk - np.sum(H * Cnk, axis=1, keepdims=True))   # dF/dl_nk
        if self.mixture_weight:  # + weight * mean negative log-likelihood of the positions
            f -= self.mixture_weight * float(np.mean(lse))
            E = E - (self.mixture_weight / N) * H
        gw = E.sum(0) - np.exp(lw) * E.sum()
        gmu, gL = self._grad_gauss(E, Z, Linv)
        return self._finish(f, GA, A, M, L, gw, gmu, gL)

    def _nll(self, theta, X, V):
        w, mu, L, M, A, C = self._unpack(theta)
        N = X.shape[0]
        lgx, Zx, Lxinv = log_gaussian(X, mu, L)
        AX = np.einsum("kij,nj->kni", A, X)                      # predicted means of xdot
        lgv, Zv, Cinv = log_gaussian_residuals(V[None] - AX, C)  # log N(v; A x, C)
        lw = w - logsumexp(w)
        log_resp, lse = log_normalize(lgx + lgv + lw)
        f = -float(np.mean(lse))
        Gam = np.exp(log_resp)
        E = -Gam / N
        gw = E.sum(0) - np.exp(lw) * E.sum()
        gmu, gL = self._grad_gauss(E, Zx, Lxinv)
        # log N(v; A x, C): d/dA = C^-1 (v - A x) x^T, residual u = v - A x (so d/du sign flips)
        _, gC = self._grad_gauss(E, Zv, Cinv)
        Wz = np.einsum("kji,knj->kni", Cinv, Zv)                 # C^-1 u
        GA = np.einsum("nk,kni,nj->kij", E, Wz, X)
        return self._finish(f, GA, A, M, L, gw, gmu, gL, C, gC)

    def _finish(self, f, GA, A, M, L, gw, gmu, gL, C=None, gC=None):
        """Add the ridge on the A_k to an objective and pack its gradient in parameter order."""
        if self.reg_A:
            f += self.reg_A * np.sum(A ** 2) / self.K_
            GA = GA + 2.0 * self.reg_A * A / self.K_
        gM, gS = self._grad_A(GA, M)
        lay, n = self._layout()
        g = np.zeros(n)
        g[lay["w"]] = gw
        g[lay["mu"]] = gmu.reshape(-1)
        g[lay["L"]] = self._chol_grad(L, gL)
        g[lay["M"]] = gM
        g[lay["S"]] = gS
        if C is not None:
            g[lay["C"]] = self._chol_grad(C, gC)
        return f, g

    # ------------------------------------------------------------------ export / predict
    def _export(self, theta, sx, sv, target, Xs, Vs):
        w, mu, L, M, A, C = self._unpack(theta)
        d, K = self.d_, self.K_
        if C is None:  # mse: conditional covariances are not optimised; use weighted residuals
            lg, _, _ = log_gaussian(Xs, mu, L)
            H = np.exp(log_normalize(lg + w)[0])
            Cc = []
            for k in range(K):
                R = Vs - Xs @ A[k].T
                wk = H[:, k] / max(H[:, k].sum(), 1e-12)
                Cc.append((wk[:, None] * R).T @ R + self.min_std ** 2 * np.eye(d))
            Cc = np.array(Cc)
        else:
            Cc = C @ C.transpose(0, 2, 1)
        self.priors_ = np.exp(w - logsumexp(w))
        A_o = A * (sv / sx)
        Sx = (L @ L.transpose(0, 2, 1)) * sx ** 2
        mux = mu * sx + target
        muv = np.einsum("kij,kj->ki", A_o, mu * sx)
        Sv = A_o @ Sx @ A_o.transpose(0, 2, 1) + Cc * sv ** 2
        cov = np.zeros((K, 2 * d, 2 * d))
        cov[:, :d, :d] = Sx
        cov[:, d:, :d] = A_o @ Sx
        cov[:, :d, d:] = cov[:, d:, :d].transpose(0, 2, 1)
        cov[:, d:, d:] = Sv
        self.means_ = np.hstack([mux, muv])
        self.covariances_ = cov
        self.A_ = A_o
        self.target_ = np.asarray(target, float)
        self.n_features_in_ = d

    def _check_loaded(self):
        K, d = self.A_.shape[0], self.target_.shape[0]
        if (self.A_.shape != (K, d, d) or self.priors_.shape != (K,) or self.means_.shape != (K, 2 * d)
                or self.covariances_.shape != (K, 2 * d, 2 * d)):
            raise ValueError(f"shapes of priors_ {self.priors_.shape}, means_ {self.means_.shape}, "
                             f"covariances_ {self.covariances_.shape}, A_ {self.A_.shape} and target_ "
                             f"{self.target_.shape} do not agree")

    def _position_mixture(self):
        d = self.target_.shape[0]
        return self.priors_, self.means_[:, :d], self.covariances_[:, :d, :d]

    def is_stable(self, atol: float = 1e-9, dt: float | None = None) -> bool:
        """Whether the fitted model meets the SEDS stability conditions: every A_k + A_k^T
        negative definite and b_k = mu_k^xdot - A_k mu_k^x = -A_k x* (relative tolerance ``atol``).

        With ``dt``, also the discrete system an executor steps, x <- x + dt f(x): every
        ||I + dt A_k||_2 < 1. Then each step is a contraction towards x* (a convex combination of
        contractions with the common fixed point x*), whatever the responsibilities; the
        continuous conditions alone allow an Euler step that overshoots and diverges."""
        self._check_fitted()
        if not self._gains_contract(dt):
            return False
        d = self.target_.shape[0]
        for k in range(self.A_.shape[0]):
            A = self.A_[k]
            b = self.means_[k, d:] - A @ self.means_[k, :d]
            scale = max(1.0, float(np.abs(A @ self.target_).max()), float(np.abs(b).max()))
            if not np.allclose(b, -A @ self.target_, atol=atol * scale, rtol=0):
                return False
        return True
