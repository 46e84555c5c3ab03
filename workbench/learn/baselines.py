"""Sequence baselines of seed 000 (section VI.B): regress the motion number on the step index.

``GMRSequence``: a Gaussian mixture over (step, motion) points of all demonstrations, conditioned
on the step (Gaussian mixture regression, `gmr`); ``LWRSequence``: locally weighted linear
regression with a Gaussian kernel. Both round the regressed value to the nearest valid motion
number, as the paper's sequences are integers.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np


def _points(sequences) -> np.ndarray:
    pts = [(t, m) for s in sequences for t, m in enumerate(s)]
    if not pts:
        raise ValueError("fit: expected a non-empty list of non-empty sequences")
    return np.asarray(pts, float)


def _write(path, fmt: str, data: dict) -> None:
    Path(path).write_text(json.dumps({"format": fmt, **data}))


def _read(path, fmt: str) -> dict:
    """A model file's fields, after checking it is a ``fmt`` file."""
    data = json.loads(Path(path).read_text())
    if data.get("format") != fmt:
        raise ValueError(f"{path}: expected a {fmt} JSON file")
    return data


def _symbols(values: np.ndarray, n_symbols: int) -> list[int]:
    return [int(v) for v in np.clip(np.rint(values), 1, n_symbols)]


class GMRSequence:
    def __init__(self, n_components: int = 10, n_symbols: int = 12, random_state: int | None = None):
        self.n_components, self.n_symbols, self.random_state = n_components, n_symbols, random_state

    def fit(self, sequences) -> "GMRSequence":
        from gmr import GMM

        pts = _points(sequences)
        # capped by the data: no more components than distinct (step, motion) points
        self.n_components_ = int(max(1, min(self.n_components, len(np.unique(pts, axis=0)))))
        rng = np.random.RandomState(self.random_state)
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
        """E[motion | step] for each step index."""
        with np.errstate(under="ignore", over="ignore"):  # far from every component: weights underflow
            return self._gmm().predict(np.array([0]), np.asarray(steps, float)[:, None]).ravel()

    def generate(self, n: int) -> list[int]:
        return _symbols(self.predict(np.arange(n)), self.n_symbols)

    def save(self, path) -> None:
        _write(path, "workbench.GMRSequence/1", {"n_components": self.n_components_, "n_symbols": self.n_symbols,
                                                  "priors": self.priors_.tolist(), "means": self.means_.tolist(),
                                                  "covariances": self.covariances_.tolist()})

    @classmethod
    def load(cls, path) -> "GMRSequence":
        d = _read(path, "workbench.GMRSequence/1")
        self = cls(d["n_components"], d["n_symbols"])
        self.n_components_ = d["n_components"]
        self.priors_, self.means_, self.covariances_ = (np.asarray(d[k]) for k in ("priors", "means", "covariances"))
        return self


class LWRSequence:
    def __init__(self, bandwidth: float = 1.0, n_symbols: int = 12):
        if bandwidth <= 0:
            raise ValueError(f"bandwidth: expected > 0, got {bandwidth}")
        self.bandwidth, self.n_symbols = bandwidth, n_symbols

    def fit(self, sequences) -> "LWRSequence":
        self.points_ = _points(sequences)
        return self

    def predict(self, steps) -> np.ndarray:
        t, m = self.points_[:, 0], self.points_[:, 1]
        out = []
        for q in np.asarray(steps, float):
            w = np.exp(-0.5 * ((t - q) / self.bandwidth) ** 2) + 1e-12
            X = np.c_[np.ones_like(t), t - q]
            beta = np.linalg.lstsq(X.T @ (w[:, None] * X), X.T @ (w * m), rcond=None)[0]
            out.append(beta[0])  # the local line's value at q
        return np.asarray(out)

    def generate(self, n: int) -> list[int]:
        return _symbols(self.predict(np.arange(n)), self.n_symbols)

    def save(self, path) -> None:
        _write(path, "workbench.LWRSequence/1", {"bandwidth": self.bandwidth, "n_symbols": self.n_symbols,
                                                  "points": self.points_.tolist()})

    @classmethod
    def load(cls, path) -> "LWRSequence":
        d = _read(path, "workbench.LWRSequence/1")
        self = cls(d["bandwidth"], d["n_symbols"])
        self.points_ = np.asarray(d["points"])
        return self
