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

Estimator contract: scikit-learn's (``get_params`` / ``set_params`` / ``clone``; hyper-parameters
are checked in ``fit``; ``NotFittedError`` before it); JSON persistence by
``workbench.learn.persist`` (format tag ``workbench.SkillHMM/2``; version 1 was the layout before
the shared format). The estimator leaves logging alone: hmmlearn's convergence messages go to its
``hmmlearn`` logger, which the application configures (`workbench learn` / `evaluate` show errors only).
"""

from __future__ import annotations

import numpy as np
from hmmlearn.hmm import CategoricalHMM
from sklearn.base import BaseEstimator

from workbench.learn._checks import check_float, check_int, check_random_state
from workbench.learn.persist import JsonModel


def _symbols(name: str, sequences) -> list[np.ndarray]:
    if isinstance(sequences, (str, bytes)) or not hasattr(sequences, "__iter__"):
        raise ValueError(f"{name}: expected a list of sequences of motion numbers, got "
                         f"{type(sequences).__name__}")
    try:
        seqs = [np.asarray(s, int) for s in sequences]
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected a list of sequences of motion numbers ({exc})") from exc
    if not seqs or any(s.ndim != 1 or len(s) == 0 for s in seqs):
        raise ValueError(f"{name}: expected a non-empty list of non-empty sequences")
    return seqs


class SkillHMM(JsonModel, BaseEstimator):
    """Left-to-right discrete HMM of one skill's motion sequences (see the module docstring).

    Parameters
    ----------
    n_states : int, default=11
        Number of hidden states N.
    n_symbols : int, default=12
        Number of motion numbers M (symbols 1..M).
    max_jump : int, default=1
        Longest forward jump i -> i + max_jump of the transition band (1: the paper's i -> i, i + 1).
    start_prob : array-like of shape (n_states,), optional
        Initial state distribution before training; None -> 0.4, 0.2, 0.2, 0.2, 0, ... (the
        paper's).
    n_iter : int, default=200
        Maximum Baum-Welch iterations.
    tol : float, default=1e-4
        Baum-Welch convergence threshold on the log-likelihood gain.
    transmat_prior : float, default=1.01
        Dirichlet prior of the allowed transitions (slightly above 1 keeps a final state from an
        all-zero row).
    n_init : int, default=10
        Baum-Welch runs from different random initial probabilities; the one with the highest
        log-likelihood is kept (as scikit-learn's ``GaussianMixture(n_init=...)``): one run often
        stops in a local optimum that merges two steps of a procedure.
    random_state : int or None, default=None
        Seed of the random initial transition and emission probabilities.

    Attributes
    ----------
    startprob_ : ndarray of shape (n_states,)
    transmat_ : ndarray of shape (n_states, n_states)
        Zero outside ``band()``.
    emissionprob_ : ndarray of shape (n_states, n_symbols)
        Row i: probabilities of motions 1..M in state i.
    n_iter_ : int
        Baum-Welch iterations run.
    log_likelihood_ : float
        Log-likelihood of the training sequences under the fitted model (the best of ``n_init``).
    """

    _format_version = 2
    _fitted_attributes = ("startprob_", "transmat_", "emissionprob_")

    def __init__(self, n_states: int = 11, n_symbols: int = 12, max_jump: int = 1,
                 start_prob: list[float] | None = None, n_iter: int = 200, tol: float = 1e-4,
                 transmat_prior: float = 1.01, n_init: int = 10, random_state: int | None = None):
        self.n_states = n_states
        self.n_symbols = n_symbols
        self.max_jump = max_jump
        self.start_prob = start_prob
        self.n_iter = n_iter
        self.tol = tol
        self.transmat_prior = transmat_prior
        self.n_init = n_init
        self.random_state = random_state

    # -- structure ---------------------------------------------------------------------------
    def initial_start(self) -> np.ndarray:
        """π before training.

        Returns
        -------
        start : ndarray of shape (n_states,)
            ``start_prob`` if given, else the paper's 0.4, 0.2, 0.2, 0.2, 0, ... (first four
            states).
        """
        n = check_int("n_states", self.n_states)
        if self.start_prob is not None:
            pi = np.asarray(self.start_prob, float)
            if pi.shape != (n,) or pi.min() < 0 or not np.isclose(pi.sum(), 1):
                raise ValueError(f"start_prob: expected {n} probabilities summing to 1")
            return pi
        head = np.array([0.4, 0.2, 0.2, 0.2])[:n]
        pi = np.zeros(n)
        pi[: len(head)] = head / head.sum()
        return pi

    def band(self) -> np.ndarray:
        """Allowed transitions i -> i .. i + max_jump (the last state absorbs).

        Returns
        -------
        allowed : ndarray of bool, shape (n_states, n_states)
        """
        n = check_int("n_states", self.n_states)
        i, j = np.indices((n, n))
        return (j >= i) & (j - i <= check_int("max_jump", self.max_jump, minimum=0))

    def _check_params(self):
        check_int("n_states", self.n_states)
        check_int("n_symbols", self.n_symbols)
        check_int("max_jump", self.max_jump, minimum=0)
        check_int("n_iter", self.n_iter)
        check_float("tol", self.tol)
        check_float("transmat_prior", self.transmat_prior, strict=True)
        check_int("n_init", self.n_init)
        check_random_state("random_state", self.random_state)
        self.initial_start()

    def _check_loaded(self):
        n, m = self.emissionprob_.shape
        if self.startprob_.shape != (n,) or self.transmat_.shape != (n, n):
            raise ValueError(f"shapes of startprob_ {self.startprob_.shape}, transmat_ "
                             f"{self.transmat_.shape} and emissionprob_ {self.emissionprob_.shape} "
                             "do not agree")

    def _hmm(self) -> CategoricalHMM:
        """hmmlearn's model with the learned probabilities (for scoring)."""
        n, m = self.emissionprob_.shape
        model = CategoricalHMM(n_components=n, n_features=m, init_params="")
        model.startprob_, model.transmat_, model.emissionprob_ = (
            self.startprob_, self.transmat_, self.emissionprob_)
        return model

    # -- sklearn-style API -----------------------------------------------------------------------
    def fit(self, sequences) -> "SkillHMM":
        """Baum-Welch on demonstrations, keeping the left-to-right structure.

        Parameters
        ----------
        sequences : list of array-like of int, each of shape (n_steps_i,)
            Motion numbers 1..n_symbols per demonstration.

        Returns
        -------
        self : SkillHMM

        Raises
        ------
        ValueError
            A hyper-parameter or the sequences are invalid (the message names it).
        """
        self._check_params()
        seqs = _symbols("fit", sequences)
        n_symbols = int(self.n_symbols)
        bad = [int(v) for s in seqs for v in s if not 1 <= v <= n_symbols]
        if bad:
            raise ValueError(f"fit: symbols must be motion numbers 1..{n_symbols}, got {sorted(set(bad))}")
        rng = np.random.default_rng(self.random_state)
        X, lengths = np.concatenate(seqs)[:, None] - 1, [len(s) for s in seqs]
        best = None
        for _ in range(check_int("n_init", self.n_init)):  # Baum-Welch finds a local optimum: keep the best
            model = self._baum_welch(X, lengths, rng)
            score = float(model.score(X, lengths=lengths))
            if best is None or score > best[0]:
                best = (score, model)
        self.log_likelihood_, model = best
        self.startprob_, self.transmat_, self.emissionprob_ = model.startprob_, model.transmat_, model.emissionprob_
        self.n_iter_ = int(model.monitor_.iter)
        return self

    def _baum_welch(self, X: np.ndarray, lengths: list[int], rng: np.random.Generator) -> CategoricalHMM:
        """One Baum-Welch run from random probabilities inside the band."""
        n_states, n_symbols = int(self.n_states), int(self.n_symbols)
        allowed = self.band()
        trans = np.where(allowed, rng.uniform(0.5, 1.0, allowed.shape), 0.0)
        trans /= trans.sum(axis=1, keepdims=True)
        emit = rng.uniform(0.5, 1.0, (n_states, n_symbols))
        emit /= emit.sum(axis=1, keepdims=True)
        model = CategoricalHMM(n_components=n_states, n_features=n_symbols, init_params="",
                               params="ste", n_iter=int(self.n_iter), tol=float(self.tol),
                               transmat_prior=np.where(allowed, self.transmat_prior, 1.0),
                               random_state=int(rng.integers(2**31)))
        model.startprob_, model.transmat_, model.emissionprob_ = self.initial_start(), trans, emit
        model.fit(X, lengths=lengths)
        unused = model.emissionprob_.sum(axis=1) == 0  # a state no demonstration reaches (EM: 0/0)
        model.emissionprob_[unused] = 1.0 / n_symbols  # emits anything, and is never the best path
        return model

    def generate(self, n: int) -> list[int]:
        """Motion numbers by eq. 8-10 with the stall rule (see the module docstring).

        Parameters
        ----------
        n : int
            Length of the sequence.

        Returns
        -------
        motions : list of int, length n
        """
        self._check_fitted()
        n = check_int("n", n, minimum=0)
        A, B = self.transmat_, self.emissionprob_
        state, dwell, out = int(np.argmax(self.startprob_)), 0, []
        for _ in range(n):
            out.append(int(np.argmax(B[state])) + 1)
            dwell += 1
            stay = max(1, round(1.0 / max(1e-9, 1.0 - A[state, state])))
            others = np.where(np.arange(A.shape[0]) == state, -1.0, A[state])
            if np.argmax(A[state]) != state or dwell >= stay:
                if others.max() > 0:
                    state, dwell = int(np.argmax(others)), 0
        return out

    def most_likely(self, n: int) -> list[int]:
        """The symbols of the jointly most probable (state, symbol) sequence (Viterbi).

        Parameters
        ----------
        n : int
            Length of the sequence (>= 1).

        Returns
        -------
        motions : list of int, length n
        """
        self._check_fitted()
        n = check_int("n", n)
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

    def score(self, sequences) -> float:
        """Log-likelihood of sequences under the model.

        Parameters
        ----------
        sequences : list of array-like of int, each of shape (n_steps_i,)
            Motion numbers 1..n_symbols.

        Returns
        -------
        log_likelihood : float
        """
        self._check_fitted()
        seqs = _symbols("sequences", sequences)
        return float(self._hmm().score(np.concatenate(seqs)[:, None] - 1, lengths=[len(s) for s in seqs]))
