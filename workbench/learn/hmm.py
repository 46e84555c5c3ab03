"""Left-to-right HMM over assembly motion primitives (seed 000, section V, eq. 1-10).

States run left to right (a_ij = 0 for j < i and for jumps longer than ``max_jump``); hmmlearn's
Baum-Welch (eq. 3-7) keeps those structural zeros, since EM never revives a zero probability.
Symbols are the motion numbers 1..M of Table 1.

Generation (eq. 8-10) emits the most probable symbol of the current state and moves to the most
probable next state. Taken literally that stalls for ever in any state whose self-transition is
its largest, so the **stall rule** here is: stay in state i for its expected dwell time
``round(1 / (1 - a_ii))`` steps (at least one), then move to the most probable *other* state.
``most_likely(n)`` is the alternative: the jointly most probable (state, symbol) sequence of length
n by Viterbi over the model.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
from hmmlearn.hmm import CategoricalHMM

FORMAT = "workbench.SkillHMM/1"


class SkillHMM:
    def __init__(self, n_states: int = 11, n_symbols: int = 12, max_jump: int = 2,
                 start_prob: list[float] | None = None, n_iter: int = 200, tol: float = 1e-4,
                 transmat_prior: float = 1.01, random_state: int | None = None):
        self.n_states, self.n_symbols, self.max_jump = n_states, n_symbols, max_jump
        self.start_prob, self.n_iter, self.tol = start_prob, n_iter, tol
        self.transmat_prior, self.random_state = transmat_prior, random_state

    # -- structure ---------------------------------------------------------------------------
    def initial_start(self) -> np.ndarray:
        """π before training: the paper's 0.4, 0.2, 0.2, 0.2, 0, ... (first four states) unless given."""
        if self.start_prob is not None:
            pi = np.asarray(self.start_prob, float)
            if pi.shape != (self.n_states,) or pi.min() < 0 or not np.isclose(pi.sum(), 1):
                raise ValueError(f"start_prob: expected {self.n_states} probabilities summing to 1")
            return pi
        head = np.array([0.4, 0.2, 0.2, 0.2])[: self.n_states]
        pi = np.zeros(self.n_states)
        pi[: len(head)] = head / head.sum()
        return pi

    def band(self) -> np.ndarray:
        """Allowed transitions: i -> i .. i + max_jump (the last state absorbs)."""
        i, j = np.indices((self.n_states, self.n_states))
        return (j >= i) & (j - i <= self.max_jump)

    # -- sklearn-style API -----------------------------------------------------------------------
    def fit(self, sequences: list[list[int]]) -> "SkillHMM":
        seqs = [np.asarray(s, int) for s in sequences]
        if not seqs or any(len(s) == 0 for s in seqs):
            raise ValueError("fit: expected a non-empty list of non-empty sequences")
        bad = [int(v) for s in seqs for v in s if not 1 <= v <= self.n_symbols]
        if bad:
            raise ValueError(f"fit: symbols must be motion numbers 1..{self.n_symbols}, got {sorted(set(bad))}")
        rng = np.random.default_rng(self.random_state)
        allowed = self.band()
        trans = np.where(allowed, rng.uniform(0.5, 1.0, allowed.shape), 0.0)
        trans /= trans.sum(axis=1, keepdims=True)
        emit = rng.uniform(0.5, 1.0, (self.n_states, self.n_symbols))
        emit /= emit.sum(axis=1, keepdims=True)
        model = CategoricalHMM(n_components=self.n_states, n_features=self.n_symbols, init_params="",
                               params="ste", n_iter=self.n_iter, tol=self.tol,
                               transmat_prior=np.where(allowed, self.transmat_prior, 1.0),
                               random_state=int(rng.integers(2**31)))
        model.startprob_, model.transmat_, model.emissionprob_ = self.initial_start(), trans, emit
        logging.getLogger("hmmlearn").setLevel(logging.ERROR)
        model.fit(np.concatenate(seqs)[:, None] - 1, lengths=[len(s) for s in seqs])
        unused = model.emissionprob_.sum(axis=1) == 0  # a state no demonstration reaches (EM: 0/0)
        model.emissionprob_[unused] = 1.0 / self.n_symbols  # emits anything, and is never the best path
        self.startprob_, self.transmat_, self.emissionprob_ = model.startprob_, model.transmat_, model.emissionprob_
        self.n_iter_ = int(model.monitor_.iter)
        self.log_likelihood_ = float(model.score(np.concatenate(seqs)[:, None] - 1, lengths=[len(s) for s in seqs]))
        self._model = model
        return self

    def generate(self, n: int) -> list[int]:
        """n motion numbers by eq. 8-10 with the stall rule (see the module doc)."""
        A, B = self.transmat_, self.emissionprob_
        state, dwell, out = int(np.argmax(self.startprob_)), 0, []
        for _ in range(n):
            out.append(int(np.argmax(B[state])) + 1)
            dwell += 1
            stay = max(1, round(1.0 / max(1e-9, 1.0 - A[state, state])))
            others = np.where(np.arange(self.n_states) == state, -1.0, A[state])
            if np.argmax(A[state]) != state or dwell >= stay:
                if others.max() > 0:
                    state, dwell = int(np.argmax(others)), 0
        return out

    def most_likely(self, n: int) -> list[int]:
        """The jointly most probable (state, symbol) sequence of length n (Viterbi), its symbols."""
        with np.errstate(divide="ignore"):
            logA, logpi = np.log(self.transmat_), np.log(self.startprob_)
            best_emit = np.log(self.emissionprob_.max(axis=1))
        delta, back = logpi + best_emit, []
        for _ in range(n - 1):
            scores = delta[:, None] + logA
            back.append(scores.argmax(axis=0))
            delta = scores.max(axis=0) + best_emit
        states = [int(delta.argmax())]
        for ptr in reversed(back):
            states.append(int(ptr[states[-1]]))
        return [int(self.emissionprob_[s].argmax()) + 1 for s in reversed(states)]

    def score(self, sequences: list[list[int]]) -> float:
        seqs = [np.asarray(s, int) for s in sequences]
        return float(self._model.score(np.concatenate(seqs)[:, None] - 1, lengths=[len(s) for s in seqs]))

    # -- persistence (JSON, no pickle) ------------------------------------------------------------
    def save(self, path) -> None:
        params = {k: getattr(self, k) for k in ("n_states", "n_symbols", "max_jump", "start_prob", "n_iter",
                                                 "tol", "transmat_prior", "random_state")}
        fitted = {k: getattr(self, k).tolist() for k in ("startprob_", "transmat_", "emissionprob_")}
        Path(path).write_text(json.dumps({"format": FORMAT, "params": params, "fitted": fitted}, indent=1))

    @classmethod
    def load(cls, path) -> "SkillHMM":
        data = json.loads(Path(path).read_text())
        if data.get("format") != FORMAT:
            raise ValueError(f"{path}: expected a {FORMAT} JSON file, got format {data.get('format')!r}")
        self = cls(**data["params"])
        for k, v in data["fitted"].items():
            setattr(self, k, np.asarray(v, float))
        model = CategoricalHMM(n_components=self.n_states, n_features=self.n_symbols, init_params="")
        model.startprob_, model.transmat_, model.emissionprob_ = self.startprob_, self.transmat_, self.emissionprob_
        self._model = model
        return self
