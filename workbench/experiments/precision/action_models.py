"""Seed 001's action learning (section IV.D): one action instance per skill stage, fitted on that
stage's segments of every demonstration, and the skill as their sequence (the FSM's nodes).

* image feature guided motion (section V): the state is object 1's position in frames {RIi} on
  object 2, reduced by the epipolar constraint to ξ = [u1, u2, v2] (px); its dynamical system is a
  stable dynamical system (``learn.ds``: SEDS, eq. 4-6, 8, 9, or LPV-DS) and object 2's direction in frames on object 1, [φ1, φ2] (deg), is the
  coupled state, inferred by GMR on ||ξ - ξ*|| (eq. 7);
* force constrained motion (section VI): the state is the manipulator's displacement from its
  start, ξm (µm, frame {Rm}); the same DS learner on it, and the force [fx, fy, fz] (mN) coupled on ||ξm - ξm*||
  (eq. 12 gives the allowed band);
* grip and glue: the gripper's final state, the glue volume dispensed.

Every number comes from the recordings (``workbench.experiments.precision.segments``); models are JSON.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from workbench.control.stiffness import StiffnessProfile, fit_profile
from workbench.learn.coupled import CoupledGMR
from workbench.learn.lpvds import LPVDS
from workbench.learn.persist import ModelFileError, field_of, load_model, read_json
from workbench.learn.seds import SEDS
from workbench.vision.epipolar import fundamental_from_projections
from workbench.vision.frames import EpipolarState, ReferenceFrame

VIEWS = ("side", "mid")  # image 1, image 2
SKILL_FILE = "skill.json"  # a saved skill's index of its actions (save_skill)


def frames_on(Ip: np.ndarray, Id: np.ndarray) -> list[ReferenceFrame]:
    """{RI1}, {RI2} on an object from its features at one step: Ip [u1, v1, u2, v2], Id [θ1, θ2]."""
    return [ReferenceFrame(float(Ip[2 * i]), float(Ip[2 * i + 1]), float(Id[i])) for i in (0, 1)]


def image_state(F: np.ndarray, Ip1, Id1, Ip2, Id2) -> tuple[np.ndarray, np.ndarray]:
    """One step's IFDS state ξ = [u1, u2, v2] (object 1 in frames on object 2, eq. 10-11) and the
    coupled direction [φ1, φ2] (object 2's axis in frames on object 1, 90° = parallel)."""
    on2, on1 = frames_on(Ip2, Id2), frames_on(Ip1, Id1)
    full = np.r_[on2[0].to_frame(Ip1[:2]), on2[1].to_frame(Ip1[2:])]
    xi = EpipolarState(F, *on2).reduce(full)
    return xi, np.array([on1[i].angle_in_frame(Id2[i]) for i in (0, 1)])


def image_trajectories(segment, F) -> tuple[np.ndarray, np.ndarray]:
    s = segment.states
    pairs = [image_state(F, *(s[k][t] for k in ("Ip1", "Id1", "Ip2", "Id2"))) for t in range(segment.steps)]
    return np.array([a for a, _ in pairs]), np.array([b for _, b in pairs])


def force_trajectories(segment) -> tuple[np.ndarray, np.ndarray]:
    """ξm (µm) relative to the start and the force (mN) of a force-constrained segment."""
    m = segment.states["m"] * 1e6
    return m - m[0], segment.states["f"] * 1e3


def forward_velocities(x: np.ndarray) -> np.ndarray:
    """ξ̇(t) = ξ(t+1) - ξ(t) with Δt = 1 (stepping mode); zero at the last step (the target)."""
    return np.vstack([np.diff(x, axis=0), np.zeros((1, x.shape[1]))])


@dataclass
class Action:
    """An action instance: class, controllers and the parameters learned for it."""

    index: int
    name: str
    action_class: str
    controllers: list
    objects: dict = field(default_factory=dict)
    target: list = field(default_factory=list)  # ξ* (eq. 8)
    params: dict = field(default_factory=dict)  # F (image actions), grip state, glue volume, demos
    ds: SEDS | LPVDS | None = None  # the stable dynamical system of the state (learn.ds)
    coupled: CoupledGMR | None = None
    profile: StiffnessProfile | None = None  # force constrained: the stiffness profile γ over the motion

    def save(self, directory) -> Path:
        d = Path(directory) / f"action_{self.index:02d}"
        d.mkdir(parents=True, exist_ok=True)
        doc = {k: getattr(self, k) for k in ("index", "name", "action_class", "controllers", "objects", "target",
                                             "params")}
        (d / "action.json").write_text(json.dumps(doc, indent=1))
        for key in MODELS:
            model = getattr(self, key)
            if model is not None:
                model.save(d / f"{key}.json")
        return d

    @classmethod
    def load(cls, directory) -> "Action":
        d = Path(directory)
        path = d / "action.json"
        doc = read_json(path, "saved action")
        kinds = {"index": int, "name": str, "action_class": str, "controllers": list, "objects": dict,
                 "target": list, "params": dict}
        for key in doc if isinstance(doc, dict) else ():
            if key not in kinds:
                raise ModelFileError(path, f"{key}: not a field of a saved action (it has {', '.join(kinds)})")
        action = cls(**{key: field_of(doc, path, key, kind) for key, kind in kinds.items()})
        for key, classes in MODELS.items():
            for name in (f"{key}.json", OLD_FILES.get(key)):
                if name and (d / name).exists():
                    setattr(action, key, load_model(d / name, classes))
                    break
        return action


def fit_action(index: int, segments, cfg) -> Action:
    """Learn stage ``index`` from its segments (one per demonstration), settings ``cfg`` (the
    ``learn`` node: ds, ifds_components, fcm_components, coupled_components, seds_max_iter, seed)."""
    first = segments[0]
    action = Action(index, first.name, first.action_class, list(first.controllers), dict(first.objects),
                    params={"demos": [s.demo for s in segments]})
    if first.action_class == "image_feature_guided":
        F = fundamental_from_projections(*(first.cameras[v] for v in VIEWS))
        pairs = [image_trajectories(s, F) for s in segments]
        K_ds, action.params["F"] = cfg.ifds_components, F.tolist()
    elif first.action_class == "force_constrained":
        pairs = [force_trajectories(s) for s in segments]
        K_ds = cfg.fcm_components
    elif first.action_class == "grip":
        action.params["closed"] = bool(np.mean([s.states["grip"][-1, 0] for s in segments]) > 0.5)
        return action
    else:  # glue
        action.params["volume"] = float(np.mean([s.states["glue"][-1, 0] - s.states["glue"][0, 0] for s in segments]))
        return action
    states = [x for x, _ in pairs]
    target = np.mean([x[-1] for x in states], axis=0)  # eq. 8
    relative = [x - x[-1] for x in states]  # eq. 9: each demo ends at zero
    action.target = target.tolist()
    action.ds = ds_learner(cfg, min(K_ds, sum(len(x) for x in relative))).fit(
        relative, velocities=[forward_velocities(x) for x in relative], target=np.zeros(target.shape))
    action.coupled = CoupledGMR(cfg.coupled_components, random_state=cfg.seed, covariance=cfg.coupled_covariance).fit(
        relative, [c for _, c in pairs], target=np.zeros(target.shape))
    if first.action_class == "force_constrained":
        action.profile = fit_profile(relative, [c for _, c in pairs], cfg.coupled_components, cfg.seed)
    return action


DS_LEARNERS = ("seds", "lpvds")  # learn.ds


def ds_learner(cfg, n_components: int):
    """The unfitted DS learner ``learn.ds`` names: SEDS as the paper fits it (EM start, objective mse,
    ``seds_max_iter`` iterations; seed 001's figures were measured so) or LPVDS."""
    if cfg.ds == "seds":
        return SEDS(n_components, objective="mse", random_state=cfg.seed, max_iter=cfg.seds_max_iter, init="em",
                    mixture_weight=0.0)
    if cfg.ds == "lpvds":
        return LPVDS(n_components, random_state=cfg.seed)
    raise ValueError(f"learn.ds: expected one of {DS_LEARNERS}, got {cfg.ds!r}")


MODELS = {"ds": (SEDS, LPVDS), "coupled": (CoupledGMR,), "profile": (StiffnessProfile,)}
OLD_FILES = {"ds": "seds.json"}  # skills saved before learn.ds existed


def save_skill(actions: list[Action], directory) -> Path:
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    for a in actions:
        a.save(d)
    (d / SKILL_FILE).write_text(json.dumps({"format": "workbench.skill/1", "actions": [
        {"index": a.index, "name": a.name, "action_class": a.action_class, "controllers": a.controllers}
        for a in actions]}, indent=1))
    return d


def is_skill(directory) -> bool:
    """Whether ``directory`` holds a saved skill (its skill.json)."""
    return (Path(directory) / SKILL_FILE).is_file()


def load_skill(directory) -> list[Action]:
    d = Path(directory)
    path = d / SKILL_FILE
    doc = read_json(path, "saved skill (format workbench.skill/1)")
    if not isinstance(doc, dict) or doc.get("format") != "workbench.skill/1":
        found = doc.get("format") if isinstance(doc, dict) else None
        raise ModelFileError(path, f"format: expected 'workbench.skill/1', got {found!r}", found, "workbench.skill/1")
    actions = field_of(doc, path, "actions", list)
    return [Action.load(d / f"action_{field_of(a, path, 'index', int, f'actions[{i}].'):02d}")
            for i, a in enumerate(actions)]
