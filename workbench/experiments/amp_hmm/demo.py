"""One AMP demonstration: a part's teacher writes its script, the executor runs it on the cell.

Demo i assembles part ``amp.order[i % n]`` (or, with ``demo.script``, the part the script's
``@part`` names): the cell's ``target`` and ``basal`` parts take that part's drawing, the target
lies in the tray at a seeded pose, the basal part on the MAM within its placement error (a part
not in ``amp.parts`` stays at the cell's nominal poses). Templates are taught with both at their nominal poses, before the clock
starts. The script is saved beside the recording (``scripts/demo_NNN.amp``).
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from workbench.errors import ConfigError
from workbench.experiments.amp_hmm import imaging, parse_file
from workbench.experiments.amp_hmm.executor import Executor
from workbench.experiments.amp_hmm.teacher import AmpTeacher, reshape_cell
from workbench.record.rundir import RunDir
from workbench.units import wrap_deg

REST_S = 0.5  # s the cell runs on after the script, before the result is judged


def part_order(amp) -> list[str]:
    order = list(amp.order) or list(amp.parts)
    unknown = [p for p in order if p not in amp.parts]
    if not order or unknown:
        raise ConfigError("amp.order", f"got {order}, expected part names of amp.parts: {', '.join(amp.parts)}")
    return order


class AmpDemo:
    @staticmethod
    def part_name(cfg, demo: int) -> str:
        """The part of ``amp.parts`` demo ``demo`` assembles ("" for a script naming none)."""
        if cfg.demo.script:
            parts = [i.part for i in parse_file(cfg.demo.script) if i.part]
            return parts[0] if parts and parts[0] in cfg.amp.parts else ""
        order = part_order(cfg.amp)
        return order[demo % len(order)]

    @classmethod
    def cell_config(cls, cfg, demo: int):
        cell = copy.deepcopy(OmegaConf.to_object(cfg.cell) if OmegaConf.is_config(cfg.cell) else cfg.cell)
        missing = [name for name in ("target", "basal") if cell.parts.get(name) is None]
        if missing:
            raise ConfigError("cell", f"got cell {cell.name!r} without the part{'s' if len(missing) > 1 else ''} "
                              f"{' and '.join(missing)}: AMP scripts run on a cell with a target part and a "
                              "basal part on its MAM, e.g. cell=modular")
        name = cls.part_name(cfg, demo)
        if name:
            reshape_cell(cell, cfg.amp.parts[name])
        return cell

    @classmethod
    def teacher(cls, cfg, demo: int):
        """What the recorder runs for demo ``demo``: its cell config and a factory of the teacher."""
        return cls.cell_config(cfg, demo), lambda cell, rng, stem: cls(cell, cfg, rng, demo, stem)

    def __init__(self, cell, cfg, rng: np.random.Generator, demo: int, stem: Path):
        self.cell, self.cfg, self.rng, self.demo = cell, cfg, rng, demo
        self.name = self.part_name(cfg, demo)
        self.part = cfg.amp.parts[self.name] if self.name else None
        shape = self.part.shape if self.part else cell.cfg.parts["target"].get("shape", "cylinder")
        self.symmetry = 90.0 if shape == "box" else 360.0
        self.executor = Executor(cell, tick=None, timeout=cfg.amp.timeout, symmetry=self.symmetry)
        self.executor.target_part, self.executor.basal_part = "target", "basal"
        imaging.teach(self.executor, "target", "basal", cfg.amp.teach.measure_z)
        amp = cfg.amp
        xy, yaw, err, err_yaw = np.zeros(2), 0.0, np.zeros(2), 0.0
        if self.part is not None:  # a part of amp.parts: its seeded tray pose and placement error
            xy = rng.uniform(-amp.tray_jitter_xy, amp.tray_jitter_xy, 2)
            yaw = rng.uniform(-amp.tray_jitter_yaw, amp.tray_jitter_yaw) if self.symmetry < 360 else 0.0
            err = rng.uniform(-self.part.placement_error, self.part.placement_error, 2)
            err_yaw = rng.uniform(-self.part.placement_yaw_error, self.part.placement_yaw_error)
        target, basal = cell.parts["target"], cell.parts["basal"]
        target.place(np.asarray(target.cfg.position) + xy, target.cfg.yaw + yaw)
        basal.place(np.asarray(basal.cfg.position) + err, basal.cfg.yaw + err_yaw)
        cell.reset_clock()
        if cfg.demo.script:
            self.path = Path(cfg.demo.script)
        else:
            teacher = AmpTeacher(self.name, self.part, amp, cell.cfg, np.random.default_rng(rng.integers(2**31)))
            teacher.mam_top = basal.support()[2]
            self.path = RunDir(stem.parent).script(stem.name)
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.path.write_text(teacher.script())
        self.script = parse_file(self.path)
        self.executor.points = dict(self.script.points)
        self.start = {"tray_xy_mm": [float(v) for v in xy], "tray_yaw_deg": float(yaw),
                      "placement_mm": [float(v) for v in err], "placement_yaw_deg": float(err_yaw)}

    def run(self, tick, phase, emit) -> dict:
        ex = self.executor
        ex.tick = tick
        current = {"skill": None}

        def report(record: dict) -> None:
            emit("/amp/instruction", record)

        ex.emit = report
        records, self.released_at = [], None
        for index, instruction in enumerate(self.script):
            if instruction.skill != current["skill"]:
                current["skill"] = instruction.skill
                phase(instruction.skill)
            holding = self._holding()
            record = ex.execute(instruction, index, str(self.path))
            records.append(record)
            if holding and not self._holding():  # let go of the target: where was it?
                self.released_at = self._depth()
            if record["outcome"] != "ok":
                break
        phase("settle")
        ex.wait(lambda: False, REST_S)  # what was let go comes to rest before it is judged
        return {"part": self.name, "skills": list(self.part.skills) if self.part else [], "script": str(self.path),
                "instructions": len(records), "completed": len(records) == len(self.script)
                and records[-1]["outcome"] == "ok", **self.start, **self.assessment(records)}

    def _holding(self) -> list[str]:
        return [m.gripper.cfg.name for m in self.cell.manipulators.values()
                if m.gripper is not None and m.gripper.grasped == "target"]

    def _depth(self) -> float:
        """How far (mm) the target's bottom is below the basal part's top."""
        target = self.cell.parts["target"]
        return self.cell.parts["basal"].top - (target.pose()[0][2] - target.spec.extra["bottom_offset"])

    def assessment(self, records) -> dict:
        """Where the target ended up against the basal part: ``inserted`` = seated (90 % of the
        engagement), and let go of while seated (not dropped in), by every gripper, with no
        instruction failed."""
        (tx, ty, _), _ = self.cell.parts["target"].pose()
        (bx, by, _), _ = self.cell.parts["basal"].pose()
        depth, engagement = self._depth(), self.cell.parts["basal"].spec.extra["height"]
        yaw = wrap_deg(self.cell.parts["target"].yaw() - self.cell.parts["basal"].yaw(), self.symmetry)
        failed = next((r for r in records if r["outcome"] != "ok"), None)
        held = self._holding()
        seated = depth > 0.9 * engagement
        placed = self.released_at is not None and self.released_at > 0.9 * engagement
        inserted = bool(seated and placed and not held and failed is None)
        return {"inserted": inserted, "outcome": "success" if inserted else "failed", "seated": bool(seated),
                "still_held_by": ",".join(held),
                "released_at_depth_m": None if self.released_at is None else float(self.released_at) * 1e-3,
                "depth_m": float(depth) * 1e-3, "lateral_error_m": float(math.hypot(tx - bx, ty - by)) * 1e-3,
                "yaw_error_deg": float(yaw),
                "failed_instruction": None if failed is None else f"{failed['name']} (line {failed['line']}): "
                                                                  f"{failed['error']}"}
