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
* Initialisation: sklearn GaussianMixture (EM) on [x; xdot]; each EM regression matrix
  A_k = Sigma^{xdot x} (Sigma^x)^{-1} is projected onto the feasible set (symmetric part's
  eigenvalues clipped to <= -(eps + 0.05), skew part kept).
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

import time

import numpy as np
from scipy.optimize import minimize
from scipy.special import logsumexp
from sklearn.base import BaseEstimator

from workbench.learn._checks import check_choice, check_float, check_int, check_random_state
from workbench.learn.gaussian import cholesky, log_gaussian, log_gaussian_residuals, log_normalize, log_priors
from workbench.learn.persist import JsonModel

_OBJECTIVES = ("mse", "likelihood")


def _tril_idx(d: int, strict: bool = False):
    return np.tril_indices(d, -1 if strict else 0)


class SEDS(JsonModel, BaseEstimator):
    """SEDS dynamical system learner (see the module docstring): xdot = f(x), globally
    asymptotically stable at the target x*.

    Parameters
    ----------
    n_components : int, default=3
        Number of Gaussians K.
    objective : {"mse", "likelihood"}, default="mse"
    random_state : int, RandomState instance or None, default=None
        Seed of the EM initialisation.
    max_iter : int, default=300
        Maximum L-BFGS-B iterations.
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
                 max_iter: int = 300, tol: float = 1e-7, eps: float = 0.1,
                 min_std: float = 1e-2, em_max_iter: int = 100, reg_covar: float = 1e-4,
                 reg_A: float = 1e-3):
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

    # ------------------------------------------------------------------ input checking
    @staticmethod
    def _as_list(name, arrays):
        if arrays is None:
            return None
        if isinstance(arrays, np.ndarray) and arrays.ndim == 2:
            arrays = [arrays]
        try:
            out = [np.asarray(a, float) for a in arrays]
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name}: expected a list of (T, d) float arrays ({exc})") from exc
        if not out:
            raise ValueError(f"{name}: expected a non-empty list of (T, d) arrays")
        for i, a in enumerate(out):
            if a.ndim != 2 or a.shape[0] < 1 or a.shape[1] < 1:
                raise ValueError(f"{name}[{i}]: expected a (T, d) array, got shape {a.shape}")
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{name}[{i}]: contains non-finite values")
        return out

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

    # ------------------------------------------------------------------ fit
    def fit(self, trajectories, velocities=None, dt=None, target=None) -> "SEDS":
        """Fit the stable dynamical system to demonstrations.

        Parameters
        ----------
        trajectories : list of ndarray of shape (n_steps_i, n_dims)
            Positions per demonstration (a single ndarray of shape (n_steps, n_dims) is one
            demonstration).
        velocities : list of ndarray of shape (n_steps_i, n_dims), optional
            Velocities at the same points; None -> finite differences with ``dt``.
        dt : float, optional
            Time step of the trajectories, required when ``velocities`` is None.
        target : ndarray of shape (n_dims,), optional
            The attractor x*; None -> the mean of the demonstrations' last points.

        Returns
        -------
        self : SEDS

        Raises
        ------
        ValueError
            A hyper-parameter or an input is invalid (the message starts with its name).
        """
        self._check_params()
        t0 = time.perf_counter()
        trajs = self._as_list("trajectories", trajectories)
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
            vels = self._as_list("velocities", velocities)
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

        X = np.concatenate(trajs) - target
        V = np.concatenate(vels)
        K = int(self.n_components)
        if X.shape[0] < K:
            raise ValueError(f"trajectories: {X.shape[0]} points for n_components={K}")
        sx = float(np.sqrt(np.mean(X ** 2))) or 1.0
        sv = float(np.sqrt(np.mean(V ** 2))) or 1.0
        Xs, Vs = X / sx, V / sv

        self.d_, self.K_ = d, K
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
        self.fit_time_ = time.perf_counter() - t0
        return self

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

    def _project_A(self, A):
        """Feasible (M, S) closest in spirit to an unconstrained A (symmetric part clipped)."""
        d = self.d_
        sym = 0.5 * (A + A.T)
        skew = 0.5 * (A - A.T)
        lam, U = np.linalg.eigh(-sym - self.eps * np.eye(d))
        lam = np.maximum(lam, 0.05)  # keep the initial system clearly contracting
        M = np.linalg.cholesky(U @ np.diag(lam) @ U.T)
        S = np.tril(skew, -1)
        return M, S

    def _init_params(self, Xs, Vs):
        from sklearn.mixture import GaussianMixture

        d, K = self.d_, self.K_
        Z = np.hstack([Xs, Vs])
        gm = GaussianMixture(K, covariance_type="full", reg_covar=self.reg_covar,
                             max_iter=self.em_max_iter, random_state=self.random_state).fit(Z)
        lay, n = self._layout()
        theta = np.zeros(n)
        theta[lay["w"]] = np.log(np.maximum(gm.weights_, 1e-12))
        theta[lay["mu"]] = gm.means_[:, :d].reshape(-1)
        Sx = gm.covariances_[:, :d, :d]
        Lx = np.linalg.cholesky(Sx)
        Lx[:, np.arange(d), np.arange(d)] = np.maximum(Lx[:, np.arange(d), np.arange(d)],
                                                       self.min_std * 1.01)
        theta[lay["L"]] = self._chol_to(Lx)
        r, c = _tril_idx(d)
        rs, cs = _tril_idx(d, strict=True)
        Ms, Ss, As = [], [], []
        for k in range(K):
            Ak = gm.covariances_[k, d:, :d] @ np.linalg.inv(Sx[k])
            M, S = self._project_A(Ak)
            Ms.append(M[r, c])
            Ss.append(S[rs, cs])
            As.append(-(M @ M.T + self.eps * np.eye(d)) + (S - S.T))
        theta[lay["M"]] = np.concatenate(Ms)
        theta[lay["S"]] = np.concatenate(Ss) if Ss and Ss[0].size else theta[lay["S"]]
        resp = gm.predict_proba(Z)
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
        wz = np.einsum("kn,kni->ki", Ek, Z)                      # sum_n e z
        gmu = np.einsum("kji,kj->ki", Linv, wz)                  # L^-T sum e z
        ZZ = np.einsum("kn,kni,knj->kij", Ek, Z, Z)
        d = Z.shape[2]
        gL = np.einsum("kji,kjl->kil", Linv, ZZ - Ek.sum(1)[:, None, None] * np.eye(d))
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
        H = np.exp(log_normalize(lg + lw)[0])                    # (N, K)
        Y = np.einsum("kij,nj->nki", A, X)                       # (N, K, d)
        P = np.einsum("nk,nki->ni", H, Y)
        R = P - V
        f = np.sum(R ** 2) / N
        G = 2.0 * R / N                                          # dF/dP
        GA = np.einsum("nk,ni,nj->kij", H, G, X)
        Cnk = np.einsum("ni,nki->nk", G, Y)
        E = H * (Cnk - np.sum(H * Cnk, axis=1, keepdims=True))   # dF/dl_nk
        gmu, gL = self._grad_gauss(E, Z, Linv)
        return self._finish(f, GA, A, M, L, E.sum(0), gmu, gL)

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

    def responsibilities(self, X) -> np.ndarray:
        """The components' weights h_k(x).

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
        L = cholesky(self.covariances_[:, :d, :d], "covariances_")
        lg, _, _ = log_gaussian(X, self.means_[:, :d], L)
        return np.exp(log_normalize(lg + log_priors(self.priors_))[0])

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

    def is_stable(self, atol: float = 1e-9, dt: float | None = None) -> bool:
        """Whether the fitted model meets the SEDS stability conditions: every A_k + A_k^T
        negative definite and b_k = mu_k^xdot - A_k mu_k^x = -A_k x* (relative tolerance ``atol``).

        With ``dt``, also the discrete system an executor steps, x <- x + dt f(x): every
        ||I + dt A_k||_2 < 1. Then each step is a contraction towards x* (a convex combination of
        contractions with the common fixed point x*), whatever the responsibilities; the
        continuous conditions alone allow an Euler step that overshoots and diverges."""
        self._check_fitted()
        d = self.target_.shape[0]
        for k in range(self.A_.shape[0]):
            A = self.A_[k]
            if not np.all(np.linalg.eigvalsh(A + A.T) < 0):
                return False
            if dt is not None and np.linalg.norm(np.eye(d) + dt * A, 2) >= 1.0:
                return False
            b = self.means_[k, d:] - A @ self.means_[k, :d]
            scale = max(1.0, float(np.abs(A @ self.target_).max()), float(np.abs(b).max()))
            if not np.allclose(b, -A @ self.target_, atol=atol * scale, rtol=0):
                return False
        return True
