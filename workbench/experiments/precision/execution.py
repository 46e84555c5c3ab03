"""Seed 001's action execution (Algorithm 2) and the skill's finite state machine.

Each action instance reads the current state from the sensing system, transforms it into its
reference frame, subtracts the target, updates the state by its dynamical system, infers the
coupled state, adds the target back, transforms back and sends both as references to the lower
controllers; it stops when ||ξ(t+1) - ξ(t)|| < ε. The FSM runs the actions in order, moving on
when one succeeds. Executions are recorded like demonstrations (``/demo/attention``,
``/demo/segment``, ``/demo/state`` with the references sent as ``ref_*``), so the same readers,
segmenters and reports apply.

``simulate`` is the simulation mode of section V.C: perfect tracking from the start images, the
predicted trajectories drawn on them.
"""

from __future__ import annotations

import cv2
import numpy as np

from workbench.control.stiffness import compliant_step, leaves_contact, modulation, released_preload
from workbench.control.visual import AttitudeController, PositionController, triangulate
from workbench.experiments.precision.action_models import frames_on, image_state, load_skill
from workbench.experiments.precision.actions import ATTENTION
from workbench.experiments.precision.attention import AttentionLog, Stage
from workbench.experiments.precision.teacher import (
    TASKS,
    VIEWS,
    encoders,
    end_point,
    move_by,
    sensor_reading,
    start_pose,
    view_images,
    wait_for,
    world_force,
)
from workbench.vision.epipolar import projection
from workbench.vision.features import fold_theta
from workbench.vision.frames import EpipolarState
from workbench.vision.objects import TwoViews


def image_references(action, F, values: dict, x_next: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Back from the action's frames to the images: object 1's reference [u1, v1, u2, v2] px (v1 by
    eq. 11) and object 2's reference axis angles [θ1, θ2] (deg), for the next DS state x_next
    (relative to the target)."""
    on2, on1 = frames_on(values["Ip2"], values["Id2"]), frames_on(values["Ip1"], values["Id1"])
    full = EpipolarState(F, *on2).complete(x_next + np.asarray(action.target))
    px = np.r_[on2[0].from_frame(full[:2]), on2[1].from_frame(full[2:])]
    phi = action.coupled.infer(x_next)
    theta = np.array([fold_theta(np.array([np.cos(np.radians(a)), -np.sin(np.radians(a))]))
                      for a in (on1[i].angle_from_frame(phi[i]) for i in (0, 1))])
    return px, theta


def simulate(action, values: dict, n_steps: int = 200, eps: float = 0.3) -> dict:
    """Simulation mode: the lower controllers track perfectly and object 2 stands still, so the
    DS runs on its own from the state at ``values`` (the start images' features). Returns the
    predicted ξ, object 1's pixel trajectory in each view and object 2's angles."""
    F = np.asarray(action.params["F"])
    xi, _ = image_state(F, *(np.asarray(values[k]) for k in ("Ip1", "Id1", "Ip2", "Id2")))
    target = np.asarray(action.target)
    x = xi - target
    xs, pxs, thetas = [xi], [np.asarray(values["Ip1"], float)], [np.asarray(values["Id2"], float)]
    current = dict(values)
    for _ in range(n_steps):
        x_next = action.ds.step(x[None])[0]
        px, theta = image_references(action, F, current, x_next)
        current = {**current, "Ip1": px.tolist(), "Id2": theta.tolist()}
        xs.append(x_next + target)
        pxs.append(px)
        thetas.append(theta)
        if np.linalg.norm(x_next - x) < eps:
            break
        x = x_next
    return {"xi": np.array(xs), "px": np.array(pxs), "theta": np.array(thetas)}


def draw(image: np.ndarray, points: np.ndarray, color=(255, 0, 255)) -> np.ndarray:
    """The image with a trajectory (n, 2 px) drawn on it: a polyline, the start and end marked."""
    out = np.ascontiguousarray(image.copy())
    pts = np.round(np.asarray(points) * 4).astype(np.int32)  # 2 bits of sub-pixel precision
    cv2.polylines(out, [pts.reshape(-1, 1, 2)], False, color, 1, cv2.LINE_AA, shift=2)
    cv2.circle(out, tuple(int(v) for v in np.round(points[0])), 3, (0, 200, 0), 1, cv2.LINE_AA)
    cv2.circle(out, tuple(int(v) for v in np.round(points[-1])), 3, color, -1, cv2.LINE_AA)
    return out


def executor_teacher(cfg):
    """What the recorder runs for an execution of ``cfg.demo.skill``: the cell and the executor."""
    return cfg.cell, lambda cell, rng, stem: SkillExecutor(cell, cfg, rng, cfg.demo.skill)


def force_sigma(cov, floor: float) -> np.ndarray:
    """σ_f of eq. 12 (mN) from the conditional covariance, at least ``floor`` (``evaluate.force_floor``):
    forces the demonstrations held exactly (zero in free air) would give σ ≈ 0, and eq. 14 would drop
    the stiffness on noise."""
    return np.maximum(np.sqrt(np.clip(np.diag(cov), 0.0, None)), floor)


def force_references(action, method, x, f, floor: float, leaving: bool = False) -> tuple[np.ndarray, ...]:
    """One step of a force constrained action (Algorithm 2, eq. 12-14) from its state ``x`` = ξm − ξm*
    (µm) and the measured force ``f`` (mN): the DS's next state, Γ (``method``'s factor, from the
    force error now), the desired force sent for the next step and its σ_f. The desired forces are
    the coupled inference's; for an action that leaves its start contact (``leaving``, see ``starts_leaving``),
    no more than the preload left (``released_preload``)."""
    x_next = action.ds.step(x[None])[0]
    f_now, cov = action.coupled.infer(x, return_cov=True)
    f_ref, cov_next = action.coupled.infer(x_next, return_cov=True)
    if leaving:
        f_now, f_ref = released_preload(f_now, f), released_preload(f_ref, f)
    gamma = method.factor(x, f, f_now, force_sigma(cov, floor))
    return x_next, gamma, f_ref, force_sigma(cov_next, floor)


def at_rest(readings, epsilon: float, resolution: float, window: int) -> bool:
    """Whether a stage's motion has come to rest, from its encoder readings (oldest first): the
    last step moved less than ``epsilon``; or, over the last ``window`` readings, the stage stays
    within one ``resolution`` count on every axis, or its last reading is back on the count of one
    two or more steps before. Both are rest within what the stage resolves: a command rounded to
    the resolution can cycle against a contact (eq. 13's force term giving way by less than a
    count, the DS step pushing back by more), between two counts or around three, which no single
    step's move below ``epsilon`` shows; a creep onwards never comes back. ``window`` < 3 turns
    them off."""
    r = np.asarray(readings[-max(window, 2):], float)  # only the readings the tests look at
    if len(r) >= 2 and np.linalg.norm(r[-1] - r[-2]) < epsilon:
        return True
    if window < 3 or len(r) < window:
        return False
    if np.all(r.max(axis=0) - r.min(axis=0) <= resolution * (1.0 + 1e-9)):  # a one-count box
        return True
    return any(np.all(np.abs(r[-1] - r[-1 - k]) < 0.5 * resolution) for k in range(2, window))  # a cycle


def starts_leaving(action, floor: float) -> bool:
    """Whether the learned action starts in a contact its motion leaves (``leaves_contact``), judged
    at its start state ξm = 0 (x = −ξm*): the DS's first step against the desired force there."""
    x0 = -np.asarray(action.target, float)
    return leaves_contact(action.ds.step(x0[None])[0] - x0, action.coupled.infer(x0), floor)


class SkillExecutor:
    """Runs a learned skill (``workbench learn``'s models/skill) on the precision cell, from a
    seeded start pose like a demonstration's. ``evaluate`` settings: stages, stop_threshold,
    max_steps, perturb_step, perturb_lift, gains."""

    capture = None  # set by the recorder

    def __init__(self, cell, cfg, rng: np.random.Generator, skill_dir):
        self.cell, self.ev, self.rng, self.settle = cell, cfg.evaluate, rng, cfg.precision.settle
        self.actions = load_skill(skill_dir)
        if self.ev.stages > 0:
            self.actions = self.actions[: self.ev.stages]
        stages = TASKS[cfg.precision.task]
        self.start = start_pose(cell, cfg.precision, stages[0], rng, wide=True, attitude=list(self.ev.attitude) or None)
        self.vision = TwoViews([cell.cameras[v] for v in VIEWS])
        self.result: dict = {"task": cfg.precision.task, "start": self.start, "actions": [],
                             "stiffness_method": self.ev.stiffness_method}

    def _wait(self, tick, names) -> None:
        wait_for(self.cell, tick, names, self.settle)

    def _move(self, name: str, **delta) -> None:
        move_by(self.cell.manipulators[name], **delta)

    def run(self, tick, phase, emit) -> dict:
        log = AttentionLog(emit, lambda: self.cell.time)
        self.tare = sensor_reading(self.cell)
        ok = True
        try:
            for action in self.actions:  # the FSM: the next node once this action has succeeded
                phase(action.name)
                log.attend(Stage(action.name, ATTENTION[action.action_class], tuple(action.controllers),
                                 tuple(action.objects.get(k, "") for k in sorted(action.objects))))
                run = {"image_feature_guided": self._image_action, "force_constrained": self._force_action,
                       "grip": self._grip_action, "glue": self._glue_action}[action.action_class]
                outcome = run(action, log, tick)
                self.result["actions"].append({"index": action.index, "name": action.name, **outcome})
                if not outcome["ok"]:
                    ok = False
                    break
        finally:
            log.close()
        first = self.actions[0].objects
        self.result.update(assembly_state(self.cell, first["1"], first["2"]), inserted=ok,
                           outcome="success" if ok else "failed")
        return self.result

    # -- image feature guided motion (section V.C) --------------------------------------------
    def _image_action(self, action, log, tick) -> dict:
        cell, ev = self.cell, self.ev
        parts = [cell.parts[action.objects[k]] for k in ("1", "2")]
        self.vision.start(*parts)
        F = np.asarray(action.params["F"])
        Ps = [projection(cell.cameras[v]) for v in VIEWS]
        mover = action.controllers[0]
        position = PositionController(*Ps, gain=ev.position_gain)
        attitude = None
        if "m3" in action.controllers:
            attitude = AttitudeController(*Ps, cell.manipulators["m3"].cfg, gain=ev.attitude_gain)
        target, ref = np.asarray(action.target), {}
        perturb = ev.perturb_step if action.index == 0 else -1
        for t in range(ev.max_steps):
            if t == perturb:  # object 2 lifted suddenly (Fig. 9)
                self._move("m3", z=ev.perturb_lift)
                self._wait(tick, ("m3",))
            values = self.vision.read(view_images(cell, self.capture))
            if values is None:
                return {"ok": False, "steps": t, "error": "the vision lost the objects"}
            xi, _ = image_state(F, *(np.asarray(values[k]) for k in ("Ip1", "Id1", "Ip2", "Id2")))
            log.state(values, xi=xi.tolist(), **ref)
            x = xi - target
            x_next = action.ds.step(x[None])[0]
            if np.linalg.norm(x_next - x) < ev.stop_threshold:
                return {"ok": True, "steps": t, "final_xi": xi.tolist(), "error_px": (xi - target).tolist()}
            px, theta = image_references(action, F, values, x_next)
            ref = {"ref_Ip1": px.tolist(), "ref_Id2": theta.tolist(), "ref_xi": (x_next + target).tolist()}
            step = position.step(values["Ip1"], px)
            self._move(mover, **dict(zip("xyz", step)))
            self.vision.expect(1, position.image_motion(values["Ip1"], step))
            if attitude is not None:
                m3 = cell.manipulators["m3"]
                q = [s.target / s.scale for s in m3.servos]
                X2 = triangulate(*Ps, values["Ip2"][:2], values["Ip2"][2:])
                dq = attitude.step(q, X2, values["Id2"], theta)
                self._move("m3", rx=dq[0], ry=dq[1])
                self.vision.expect(2, attitude.image_motion(q, X2, dq))
            self._wait(tick, action.controllers)
        return {"ok": False, "steps": ev.max_steps, "error": f"not converged in {ev.max_steps} steps"}

    # -- force constrained motion (section VI.C-D): eq. 13 with the modulation evaluate.stiffness_method
    def _force_action(self, action, log, tick) -> dict:
        cell, ev = self.cell, self.ev
        mover = action.controllers[0]
        m = cell.manipulators[mover]
        method = modulation(ev.stiffness_method, action)
        tare = self.tare
        start, target, ref, readings = encoders(m) * 1e3, np.asarray(action.target), {}, []  # µm
        resolution = max(s.resolution for s in m.servos[:3]) * 1e3  # µm: one encoder count
        leaving = starts_leaving(action, ev.force_floor)  # a move-out: its start preload is not pressed for
        for t in range(ev.max_steps):
            xi_m, f = encoders(m) * 1e3 - start, world_force(cell, tare) * 1e3  # µm, mN
            x = xi_m - target
            x_next, gamma, f_ref, sigma_next = force_references(action, method, x, f, ev.force_floor, leaving)
            log.state({"m": (start + xi_m) * 1e-6, "f": f * 1e-3}, gamma=gamma.tolist(), **ref)
            # done when the DS has converged, or the motion has come to rest (at_rest) against its
            # constraint: in contact, the force opposing the DS step (a needle on the module's top;
            # not a needle lifting off it, which the contact force pushes the DS's way)
            readings.append(xi_m)
            resting = at_rest(readings, ev.stop_threshold_um, resolution, ev.rest_window)
            against = np.abs(f).max() >= ev.force_floor and f @ (x_next - x) < 0
            if np.linalg.norm(x_next - x) < ev.stop_threshold_um or (resting and against):
                return {"ok": True, "steps": t, "final_um": xi_m.tolist(), "force_mN": f.tolist()}
            command = start + compliant_step(xi_m, x_next + target, f, f_ref, gamma, ev.stiffness)  # µm
            ref = {"ref_m": ((start + x_next + target) * 1e-6).tolist(), "ref_f": (f_ref * 1e-3).tolist(),
                   "sigma_f": (sigma_next * 1e-3).tolist()}
            m.move(**dict(zip("xyz", command * 1e-3)))  # absolute: the stage goes where eq. 13 says
            self._wait(tick, (mover,))
        return {"ok": False, "steps": ev.max_steps, "error": f"not converged in {ev.max_steps} steps"}

    # -- grip and glue -------------------------------------------------------------------------
    def _grip_action(self, action, log, tick) -> dict:
        gripper = next(m.gripper for m in self.cell.manipulators.values()
                       if m.gripper is not None and m.gripper.cfg.name == action.controllers[0])
        log.state({"grip": [float(gripper.closed)]})
        (gripper.close if action.params["closed"] else gripper.open)()
        for _ in range(int(2.0 / self.cell.dt)):
            if gripper.done:
                break
            tick()
        log.state({"grip": [float(gripper.closed)]})
        return {"ok": gripper.closed == action.params["closed"], "steps": 1}

    def _glue_action(self, action, log, tick) -> dict:
        dispenser = self.cell.dispensers[action.controllers[0]]
        start = dispenser.volume
        log.state({"glue": [start]})
        dispenser.on = True
        while dispenser.volume < start + action.params["volume"] - 1e-9:
            tick()
        dispenser.on = False
        log.state({"glue": [dispenser.volume]})
        return {"ok": True, "steps": 1, "volume_nl": dispenser.volume - start}  # as dispensed


def assembly_state(cell, part1: str, part2: str) -> dict:
    """Where object 1 ended relative to object 2: its end's height above object 2's bottom (mm)
    and their axes' lateral offset there (µm)."""
    a, b = end_point(cell.parts[part1], "bottom"), end_point(cell.parts[part2], "bottom")
    return {"height_mm": float(a[2] - b[2]), "lateral_um": float(np.linalg.norm((a - b)[:2]) * 1e3)}
