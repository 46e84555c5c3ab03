"""The compliant motion controller of seed 001 (eq. 13) and its stiffness modulation (section VI.D).

Eq. 13 as the text extraction gives it (symbols Γ and the inner Λ lost, superscripts in order):

    ( 1) ( ) 1 ( ) ( 1) ( ) ( 1) ( )t t t t t t t
    m m mr m fr fξ ξ Λ ξ ξ ξ ξ

Reconstructed, per manipulator axis i with stiffness k_i (Λ, mN/µm) and modulation factor
γ_i ∈ [0, 1] (Γ):

    ξm(t+1) = ξm(t) + Λ⁻¹ [ Γ(t) Λ (ξmr(t+1) - ξm(t)) + (ξfr(t+1) - ξf(t)) ]
            = ξm(t) + Γ(t) (ξmr(t+1) - ξm(t)) + Λ⁻¹ (ξfr(t+1) - ξf(t))

It matches the superscripts' order (t+1, t, ⁻¹, t, t+1, t, t+1, t) and the text: "the stiffness
model assumption ξf = Λ ξm"; "the smaller γ_i is, the more compliant the controller is" (γ scales
the position-tracking term against the force term); Λ = 10 mN/µm "for all" three methods, so Λ
acts in every one: Γ = I (constant stiffness) tracks the DS reference while yielding 1 µm per
10 mN of force error, γ → 0 is force control. The output is the manipulator's next position,
commanded as an absolute target to a stage far stiffer than Λ (not added to the servo's last
target, where a stage's deflection under load would accumulate).

Our forces are what the environment exerts on object 1 (world axes), the opposite of the paper's
sensor reading, so its ξfr - ξf reads ξf - ξfr here: pushed harder than desired, give way.

Three ways to set Γ each step, one interface (``factor``):

* ``proposed``: eq. 14, a sigmoid of the force error |e_f| against the allowed band's σ_f: high
  while |e_f| < σ_f, 1/2 at 2σ_f, low beyond 3σ_f;
* ``stiffness_profile``: Ureche et al. 2015 as seed 001 describes it: the demonstrations are
  brought to a common time base; at each time the variances of position and of force across the
  demonstrations, averaged over a 5-step window, each normalised by its largest value; the
  variable the demonstrations agree on is the one the task holds, so
  γ = (1 - v_m) / ((1 - v_m) + (1 - v_f)); the profile γ over the motion (||ξm - ξm*||) is
  learned with a GMM (GMR, as the coupled force): the estimator ``StiffnessProfile``
  (scikit-learn contract, JSON format tag ``workbench.StiffnessProfile/2``), which is also the
  modulation;
* ``constant``: Γ = I.
"""

from __future__ import annotations

import numpy as np

from workbench.learn._checks import check_int
from workbench.learn.coupled import CoupledGMR

PROFILE_WINDOW = 5  # steps (section VII.B.5)


def compliant_step(xi_m, xi_mr, f, f_ref, gamma, stiffness) -> np.ndarray:
    """Eq. 13 (reconstructed, see the module doc): the next position from the current position ξm,
    the DS's next state ξmr, the measured force ξf, the desired force ξfr, the factors Γ (diagonal)
    and Λ (diagonal, force per length). Any consistent units (here µm, mN, mN/µm)."""
    xi_m, gamma = np.asarray(xi_m, float), np.asarray(gamma, float)
    return xi_m + gamma * (np.asarray(xi_mr) - xi_m) + (np.asarray(f) - np.asarray(f_ref)) / stiffness


def leaves_contact(step, f_start, floor: float) -> bool:
    """Whether a force constrained action starts in a contact that its motion leaves (a move-out):
    the desired force at its start ``f_start`` is a contact (some axis at least ``floor``, the least
    force that counts as contact) and the DS's first ``step`` goes the way that force pushes the
    object (step · f_start > 0). An insertion or a descent starts in free air or presses into the
    contact: neither leaves."""
    f_start = np.asarray(f_start, float)
    return bool(np.abs(f_start).max() >= floor and float(np.dot(np.asarray(step, float), f_start)) > 0.0)


def released_preload(f_ref, f) -> np.ndarray:
    """The desired force of an action that leaves its contact (``leaves_contact``): per axis no more
    than the measured force ``f`` still gives, ξfr,i = f_i clipped to [0, f_ref,i].

    The contact a move-out starts in is the preload the previous action left (Fig. 11: the descent
    presses until fz is about 50 mN), not a force the move-out applies: its demonstrations show it
    falling to nothing as the motion leaves. Under the stiffness model ξf = Λ ξm a contact force can
    only be raised by pressing into the contact, so tracking the demonstrated preload would push
    against the DS's own motion, and eq. 14 would read a smaller preload as a force error and drop Γ
    to 0 (the needle held on the module). A force beyond the desired one, or one from the other side,
    is still an error (compliance, as before); where f_ref = 0 nothing changes."""
    f_ref = np.asarray(f_ref, float)
    return np.clip(np.asarray(f, float), np.minimum(f_ref, 0.0), np.maximum(f_ref, 0.0))


def force_constraint_factor(e_f, sigma_f) -> np.ndarray:
    """Eq. 14: γ_i = 1 - 1 / (1 + exp(-2 (|e_fi| - 2 σ_fi) / σ_fi))."""
    e, s = np.abs(np.asarray(e_f, float)), np.maximum(np.asarray(sigma_f, float), 1e-9)
    return 1.0 - 1.0 / (1.0 + np.exp(-2.0 * (e - 2.0 * s) / s))


class ForceConstraint:
    name = "proposed"

    def factor(self, x, f, f_ref, sigma_f) -> np.ndarray:
        return force_constraint_factor(np.asarray(f) - np.asarray(f_ref), sigma_f)


class ConstantStiffness:
    name = "constant"

    def factor(self, x, f, f_ref, sigma_f) -> np.ndarray:
        return np.ones(len(f_ref))


def resample(x: np.ndarray, n: int) -> np.ndarray:
    """A trajectory (T, d) at n evenly spaced points of its own time base (linear interpolation)."""
    t = np.linspace(0.0, 1.0, len(x))
    return np.column_stack([np.interp(np.linspace(0.0, 1.0, n), t, x[:, k]) for k in range(x.shape[1])])


def window_variance(trajectories: np.ndarray, window: int = PROFILE_WINDOW) -> np.ndarray:
    """(N demos, T, d) -> (T, d): the variance across the demonstrations at each time, averaged
    over the ``window`` steps centred on it (clipped at the ends)."""
    across = trajectories.var(axis=0)
    h = window // 2
    return np.array([across[max(0, t - h): t + h + 1].mean(axis=0) for t in range(len(across))])


def profile_factors(motions: list[np.ndarray], forces: list[np.ndarray], window: int = PROFILE_WINDOW) -> list[np.ndarray]:
    """The stiffness profile criterion on demonstrations (``motions`` relative to their ends):
    γ per step and axis of each demonstration (see the module doc)."""
    n = int(np.median([len(m) for m in motions]))
    vm = window_variance(np.array([resample(m, n) for m in motions]), window)
    vf = window_variance(np.array([resample(f, n) for f in forces]), window)
    hold_m = 1.0 - vm / np.maximum(vm.max(axis=0), 1e-12)
    hold_f = 1.0 - vf / np.maximum(vf.max(axis=0), 1e-12)
    gamma = hold_m / np.maximum(hold_m + hold_f, 1e-12)
    return [resample(gamma, len(m)) for m in motions]


class StiffnessProfile(CoupledGMR):
    """The stiffness profile (Ureche et al. 2015, see the module doc) as an estimator: ``fit`` on
    demonstrations computes γ per step (``profile_factors``) and fits the GMR of γ on the motion's
    progress ||ξm - ξm*|| (a ``CoupledGMR`` with target 0: the motions end at 0); ``predict`` /
    ``infer`` / ``band`` are the GMR's; ``factor`` is the modulation (γ clipped to [0, 1]).

    Parameters
    ----------
    n_components : int, default=3
        Number of Gaussians of the GMR.
    window : int, default=PROFILE_WINDOW (5)
        Steps over which the variances across demonstrations are averaged.
    reg_covar, random_state, max_iter, n_init, covariance
        As ``CoupledGMR``'s.

    Attributes
    ----------
    As ``CoupledGMR``'s, with n_outputs_ = n_dims (one γ per axis) and target_ = 0.
    """

    name = "stiffness_profile"

    def __init__(self, n_components=3, window=PROFILE_WINDOW, reg_covar=1e-6, random_state=None,
                 max_iter=500, n_init=1, covariance="paper"):
        self.n_components = n_components
        self.window = window
        self.reg_covar = reg_covar
        self.random_state = random_state
        self.max_iter = max_iter
        self.n_init = n_init
        self.covariance = covariance

    def fit(self, motions, forces) -> "StiffnessProfile":
        """Fit the profile on demonstrations.

        Parameters
        ----------
        motions : list of ndarray of shape (n_steps_i, n_dims)
            Manipulator displacements ξm - ξm* per demonstration (each ends at 0).
        forces : list of ndarray of shape (n_steps_i, n_dims)
            The forces at the same steps.

        Returns
        -------
        self : StiffnessProfile

        Raises
        ------
        ValueError
            A hyper-parameter or an input is invalid (the message starts with its name).
        """
        window = check_int("window", self.window)
        self._check_params()
        motions = self._as_list("motions", motions)
        forces = self._as_list("forces", forces)
        if len(forces) != len(motions):
            raise ValueError(f"forces: {len(forces)} demonstrations for {len(motions)} motions")
        for n, (m, f) in enumerate(zip(motions, forces)):
            if f.shape != m.shape:
                raise ValueError(f"forces[{n}]: shape {f.shape}, expected {m.shape} as motions[{n}]")
        gamma = profile_factors(motions, forces, window)
        return super().fit(motions, gamma, target=np.zeros(motions[0].shape[1]))

    def factor(self, x, f, f_ref, sigma_f) -> np.ndarray:
        """Γ for the displacement ``x`` (n_dims,): the profile's γ there, clipped to [0, 1]
        (``f``, ``f_ref``, ``sigma_f`` are not used: the modulation interface)."""
        return np.clip(self.infer(np.asarray(x, float)), 0.0, 1.0)


def fit_profile(relative: list[np.ndarray], forces: list[np.ndarray], n_components: int, seed: int) -> StiffnessProfile:
    """The stiffness profile over the motion: GMR of γ on ||ξm - ξm*|| (``relative`` ends at 0)."""
    return StiffnessProfile(n_components, random_state=seed).fit(relative, forces)


METHODS = ("proposed", "stiffness_profile", "constant")


def modulation(method: str, action):
    """The modulation named ``method`` for a learned force-constrained action."""
    if method == "proposed":
        return ForceConstraint()
    if method == "constant":
        return ConstantStiffness()
    if method == "stiffness_profile":
        if action.profile is None:
            raise ValueError(f"action {action.name!r} has no learned stiffness profile (models/skill is older "
                             "than the profile method: run `workbench learn` again)")
        if not isinstance(action.profile, StiffnessProfile):
            raise ValueError(f"action {action.name!r}: its profile is a {type(action.profile).__name__}, expected a "
                             "StiffnessProfile (run `workbench learn` again)")
        return action.profile
    raise ValueError(f"stiffness method {method!r}: expected one of {', '.join(METHODS)}")
