"""Seed 000's teach pendant keys: the @skill label, force-guarded jogs, the image programs and
adjustments. The console lists them after the generic keys (``workbench.teleop.keys.KEYS``)."""

from __future__ import annotations

from workbench.teleop.keys import Key

KEYS: tuple[Key, ...] = (
    Key("k", "next_skill", "label what follows with the next skill (@skill)"),
    Key("j", "previous_skill", "label what follows with the previous skill"),
    Key("shift+right", "force_plus", "force-guarded jog in + (ForceControlAxis within teleop.force_band)",
        label="shift+→"),
    Key("shift+left", "force_minus", "force-guarded jog in -", label="shift+←"),
    Key("p", "tray_pose", "ImageProcessing tray_pose: find the target part in the tray"),
    Key("e", "pose_error", "ImageProcessing pose_error: the target part against the basal part"),
    Key("a", "adjust", "AdjustWithResult: the MAM corrects by the last pose error"),
    Key("r", "robot_adjust", "RobotAdjusting: the robot goes above the part tray_pose found"),
)
