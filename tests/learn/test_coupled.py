"""GMM based coupled state inference (workbench.learn.coupled): eq. 7 mean and eq. 12 covariance."""

from __future__ import annotations

import json

import numpy as np
import pytest
from gmr import GMM

from workbench.learn.coupled import CoupledGMR, condition, responsibilities

TARGET = np.array([1.0, -2.0])
K = 5


def g(p):
    """Two direction features (deg) converging to 90 deg at the target, like the paper's Fig. 8c."""
    p = np.asarray(p, float)
    return np.column_stack([90.0 - 30.0 * (1.0 - np.exp(-p)), 90.0 + 8.0 * p])


def noise_sd(p):
    return 0.1 + 0.8 * np.asarray(p, float)  # shrinks as ||xi|| -> 0


def _demos(n_demos=6, T=200, seed=0):
    """2-D states spiralling exponentially into TARGET; coupled = g(||xi - target||) + noise."""
    rng = np.random.default_rng(seed)
    S, Y = [], []
    t = np.linspace(0.0, 1.0, T)
    for _ in range(n_demos):
        r = rng.uniform(2.5, 3.5) * np.exp(-5.0 * t)
        ang = rng.uniform(0.0, 2.0 * np.pi) + t
        s = TARGET + np.column_stack([r * np.cos(ang), r * np.sin(ang)])
        p = np.linalg.norm(s - TARGET, axis=1)
        S.append(s)
        Y.append(g(p) + rng.standard_normal((T, 2)) * noise_sd(p)[:, None])
    return S, Y


@pytest.fixture(scope="module")
def data():
    return _demos()


@pytest.fixture(scope="module")
def model(data):
    S, Y = data
    return CoupledGMR(n_components=K, random_state=0).fit(S, Y, target=TARGET)


# ---------------------------------------------------------------------- (1) synthetic Fig. 8c-like
def test_mean_follows_g_and_band_narrows_towards_target(model, data):
    q = np.linspace(0.05, 2.5, 30)
    mean, cov = model.predict(q, return_cov=True)
    assert mean.shape == (30, 2) and cov.shape == (30, 2, 2)
    np.testing.assert_allclose(mean, g(q), atol=1.0)  # max error measured ~0.47 deg
    np.testing.assert_allclose(model.predict([0.0])[0], [90.0, 90.0], atol=0.5)

    lo, hi = model.band(q)  # 3 sigma
    width = hi - lo
    assert np.all(width[0] < 0.25 * width[-1])  # narrow near the target, wide far from it
    # true 6 sigma widths are 0.84 (phi=0.05) and 12.6 (phi=2.5); the estimate is in that range
    assert np.all((width[0] > 0.4) & (width[0] < 2.5))
    assert np.all((width[-1] > 8.0) & (width[-1] < 18.0))
    # the 3 sigma band holds (almost) all the demonstrated coupled states
    S, Y = data
    p = np.linalg.norm(np.concatenate(S) - TARGET, axis=1)
    y = np.concatenate(Y)
    lo, hi = model.band(p)
    assert np.mean((y >= lo) & (y <= hi)) > 0.98
    # the band is symmetric about the mean and k scales it
    lo1, hi1 = model.band(q, k=1.0)
    np.testing.assert_allclose(hi1 - lo1, width / 3.0, rtol=1e-12)
    np.testing.assert_allclose(0.5 * (lo1 + hi1), mean, rtol=1e-12)


def test_infer_is_predict_of_the_norm(model, data):
    S, _ = data
    s = S[0][::20]
    mean, cov = model.infer(s, return_cov=True)
    m2, c2 = model.predict(np.linalg.norm(s - TARGET, axis=1), return_cov=True)
    np.testing.assert_array_equal(mean, m2)
    np.testing.assert_array_equal(cov, c2)
    one, one_cov = model.infer(s[3], return_cov=True)  # a single (d,) state
    assert one.shape == (2,) and one_cov.shape == (2, 2)
    np.testing.assert_array_equal(one, m2[3])
    assert model.infer(s[3]).shape == (2,)


def test_default_target_is_mean_of_final_states(data):
    S, Y = data
    m = CoupledGMR(n_components=2, random_state=0).fit(S, Y)
    np.testing.assert_allclose(m.target_, np.mean([s[-1] for s in S], axis=0))
    assert m.n_features_in_ == 2 and m.n_outputs_ == 2
    assert m.priors_.shape == (2,) and m.means_.shape == (2, 3)
    assert m.covariances_.shape == (2, 3, 3)


def test_fit_is_unit_invariant(model, data):
    """EM runs on z-scored columns, so rescaling the coupled state rescales the prediction."""
    S, Y = data
    m = CoupledGMR(n_components=K, random_state=0).fit(S, [1000.0 * y for y in Y], target=TARGET)
    q = np.linspace(0.0, 3.0, 7)
    mean, cov = model.predict(q, return_cov=True)
    m2, c2 = m.predict(q, return_cov=True)
    np.testing.assert_allclose(m2, 1000.0 * mean, rtol=1e-6)
    np.testing.assert_allclose(c2, 1e6 * cov, rtol=1e-5, atol=1e-6 * np.abs(c2).max())


# ---------------------------------------------------------------------- (2) against gmr
def test_matches_gmr_condition_to_mvn(model):
    gmm = GMM(n_components=K, priors=model.priors_, means=model.means_,
              covariances=model.covariances_)
    q = np.array([0.0, 0.02, 0.3, 1.0, 2.2, 3.4, 6.0, 20.0])
    mean, cov = model.set_params(covariance="total").predict(q, return_cov=True)  # gmr's form
    for i, x in enumerate(q):
        mvn = gmm.condition([0], [x]).to_mvn()
        np.testing.assert_allclose(mean[i], mvn.mean, rtol=0, atol=1e-8)
        np.testing.assert_allclose(cov[i], mvn.covariance, rtol=0, atol=1e-8)


def test_condition_matches_gmr_with_several_inputs():
    rng = np.random.default_rng(3)
    Kc, D = 4, 5
    priors = rng.dirichlet(np.ones(Kc))
    means = rng.normal(size=(Kc, D)) * 2.0
    A = rng.normal(size=(Kc, D, D))
    covs = A @ np.swapaxes(A, 1, 2) + 0.3 * np.eye(D)
    in_idx, out_idx = [3, 0], [1, 4, 2]
    x = rng.normal(size=(6, 2)) * 2.0
    mean, cov = condition(priors, means, covs, x, in_idx, out_idx, covariance="total")
    h = responsibilities(priors, means, covs, x, in_idx)
    np.testing.assert_allclose(h.sum(axis=1), 1.0, rtol=1e-12)
    gmm = GMM(n_components=Kc, priors=priors, means=means, covariances=covs)
    for i in range(x.shape[0]):
        c = gmm.condition(in_idx, x[i])
        np.testing.assert_allclose(h[i], c.priors, rtol=0, atol=1e-10)
        # gmr orders the outputs as the remaining indices ascending
        mvn = c.to_mvn()
        order = np.argsort(out_idx)
        np.testing.assert_allclose(mean[i][order], mvn.mean, rtol=0, atol=1e-8)
        np.testing.assert_allclose(cov[i][np.ix_(order, order)], mvn.covariance, rtol=0, atol=1e-8)


def test_responsibilities_stable_far_away(model):
    """log-sum-exp: far outside every component the weights stay finite and normalised."""
    h = responsibilities(model.priors_, model.means_, model.covariances_, [1e4, 1e6], [0])
    assert np.all(np.isfinite(h))
    np.testing.assert_allclose(h.sum(axis=1), 1.0, rtol=1e-12)
    mean, cov = model.predict([1e4], return_cov=True)
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(cov))


# ---------------------------------------------------------------------- law of total covariance
def test_total_covariance_includes_spread_of_component_means():
    """Two components at the same phi with xi_cp means -1 and +1: Var = 1 + within variance."""
    priors = np.array([0.5, 0.5])
    means = np.array([[1.0, -1.0], [1.0, 1.0]])
    covs = np.array([np.diag([0.25, 0.01])] * 2)
    mean, cov = condition(priors, means, covs, [1.0], [0], covariance="total")
    np.testing.assert_allclose(mean, [[0.0]], atol=1e-15)
    np.testing.assert_allclose(cov, [[[1.01]]], rtol=1e-12)
    _, cov_paper = condition(priors, means, covs, [1.0], [0])  # eq. 12 as printed: sum_k h_k^2 C_k
    np.testing.assert_allclose(cov_paper, [[[2 * 0.5 ** 2 * 0.01]]], rtol=1e-12)
    with pytest.raises(ValueError, match="covariance: got 'within'"):
        condition(priors, means, covs, [1.0], [0], covariance="within")
    mvn = GMM(2, priors=priors, means=means, covariances=covs).condition([0], [1.0]).to_mvn()
    np.testing.assert_allclose(cov[0], mvn.covariance, rtol=1e-12)


def test_bimodal_fit_band_covers_both_branches():
    rng = np.random.default_rng(1)
    S, Y = [], []
    for n in range(8):  # half the demos approach with xi_cp = +1, half with -1
        s = np.linspace(2.0, 0.0, 150)[:, None] + rng.normal(0, 0.01, (150, 1))
        S.append(s)
        Y.append(np.full((150, 1), 1.0 if n % 2 else -1.0) + rng.normal(0, 0.05, (150, 1)))
    m = CoupledGMR(n_components=2, random_state=0, covariance="total").fit(S, Y, target=[0.0])
    q = np.array([0.5, 1.0, 1.5])
    mean, cov = m.predict(q, return_cov=True)
    np.testing.assert_allclose(mean[:, 0], 0.0, atol=0.15)
    np.testing.assert_allclose(cov[:, 0, 0], 1.0, atol=0.15)  # spread of the branches, ~1.0025
    lo, hi = m.band(q)
    assert np.all(lo < -1.0) and np.all(hi > 1.0)
    paper = m.set_params(covariance="paper")  # the same fit: only the query changes
    _, narrow = paper.predict(q, return_cov=True)
    assert np.all(narrow[:, 0, 0] < 0.01)  # the paper's form: ~h² of the within variance 0.0025


# ---------------------------------------------------------------------- (3) persistence
def test_save_load_round_trip(model, tmp_path):
    path = tmp_path / "coupled.json"
    model.save(path)
    doc = json.loads(path.read_text())
    assert doc["format"] == "workbench.CoupledGMR/2"
    assert isinstance(doc["fitted"]["means_"]["__ndarray__"], list)  # nested lists, no pickle
    m2 = CoupledGMR.load(path)
    for a in ("priors_", "means_", "covariances_", "target_"):
        np.testing.assert_array_equal(getattr(m2, a), getattr(model, a))
    assert m2.n_features_in_ == model.n_features_in_ and m2.n_outputs_ == model.n_outputs_
    assert m2.progress_range_ == model.progress_range_ and isinstance(m2.progress_range_, tuple)
    assert m2.n_components == model.n_components and m2.random_state == 0
    q = np.linspace(0.0, 4.0, 50)
    for a, b in zip(model.predict(q, return_cov=True), m2.predict(q, return_cov=True)):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(model.band(q)[0], m2.band(q)[0])
    bad = tmp_path / "other.json"
    bad.write_text(json.dumps({"format": "something else"}))
    with pytest.raises(ValueError, match="not a saved CoupledGMR"):
        CoupledGMR.load(bad)


# ---------------------------------------------------------------------- (4) determinism
def test_deterministic_for_a_given_random_state(data):
    S, Y = data
    a = CoupledGMR(n_components=4, random_state=7, n_init=2).fit(S, Y)
    b = CoupledGMR(n_components=4, random_state=7, n_init=2).fit(S, Y)
    for attr in ("priors_", "means_", "covariances_", "target_"):
        np.testing.assert_array_equal(getattr(a, attr), getattr(b, attr))
    q = np.linspace(0.0, 3.0, 11)
    np.testing.assert_array_equal(a.predict(q), b.predict(q))


# ---------------------------------------------------------------------- (5) bad input
def test_unfitted_raises():
    m = CoupledGMR()
    for call in (lambda: m.predict([0.1]), lambda: m.infer([0.0, 0.0]), lambda: m.band([0.1]),
                 lambda: m.save("/tmp/never-written.json")):
        with pytest.raises(ValueError, match="not fitted"):
            call()


@pytest.mark.parametrize("kwargs, match", [
    ({"n_components": 0}, "n_components: expected a positive integer"),
    ({"n_components": 2.5}, "n_components: expected a positive integer"),
    ({"reg_covar": -1.0}, "reg_covar: expected a non-negative"),
    ({"max_iter": 0}, "max_iter: expected a positive integer"),
    ({"n_init": 0}, "n_init: expected a positive integer"),
])
def test_bad_params(data, kwargs, match):
    S, Y = data
    with pytest.raises(ValueError, match=match):
        CoupledGMR(**kwargs).fit(S, Y)


def test_bad_fit_input(data):
    S, Y = data
    with pytest.raises(ValueError, match=r"coupled: 5 demonstrations for 6 in states"):
        CoupledGMR().fit(S, Y[:5])
    with pytest.raises(ValueError, match=r"coupled\[2\]: 199 time steps, expected T_n = 200"):
        CoupledGMR().fit(S, [y if i != 2 else y[1:] for i, y in enumerate(Y)])
    with pytest.raises(ValueError, match=r"states\[1\]: dimension 3 differs from states\[0\]'s 2"):
        CoupledGMR().fit([S[0], np.zeros((200, 3))], Y[:2])
    with pytest.raises(ValueError, match=r"states\[0\]: expected a \(T_n, d\) array"):
        CoupledGMR().fit([np.zeros((2, 3, 4))], [np.zeros((2, 1))])
    with pytest.raises(ValueError, match=r"states: expected a non-empty list"):
        CoupledGMR().fit([], [])
    with pytest.raises(ValueError, match=r"coupled\[0\]: contains non-finite"):
        CoupledGMR().fit(S[:1], [np.full_like(Y[0], np.nan)])
    with pytest.raises(ValueError, match=r"target: expected shape \(2,\)"):
        CoupledGMR().fit(S, Y, target=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"states: 4 samples in total, need at least "
                                         r"n_components=5"):
        CoupledGMR(n_components=5).fit([np.zeros((4, 2))], [np.zeros((4, 1))])


def test_bad_query_input(model):
    with pytest.raises(ValueError, match=r"progress: expected an \(n,\) array of norms"):
        model.predict(np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"progress: norms must be >= 0"):
        model.predict([0.5, -0.1])
    with pytest.raises(ValueError, match=r"progress: contains non-finite"):
        model.predict([np.inf])
    with pytest.raises(ValueError, match=r"state: expected an \(n, 2\) array or a \(2,\) state"):
        model.infer(np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"k: expected a non-negative"):
        model.band([0.1], k=-1.0)
    p, mu, cov = model.priors_, model.means_, model.covariances_
    with pytest.raises(ValueError, match=r"out_idx: overlaps in_idx at \[0\]"):
        condition(p, mu, cov, [0.1], [0], [0, 1])
    with pytest.raises(ValueError, match=r"in_idx: indices must lie in \[0, 3\)"):
        condition(p, mu, cov, [0.1], [3])
    with pytest.raises(ValueError, match=r"x: expected an \(n, 2\) array"):
        condition(p, mu, cov, np.zeros((4, 3)), [0, 1])
    with pytest.raises(ValueError, match=r"covariances: expected shape \(5, 3, 3\)"):
        condition(p, mu, cov[:, :2, :2], [0.1], [0])
