"""Seed 001's console keys (Algorithm 1's buttons, Fig. 2b): 1-8 toggle the selective attention on
the system variables Ip1, Id1, Ip2, Id2, m, f, grip, glue; 0 clears it. The console lists them after
the generic keys (``workbench.teleop.keys.KEYS``)."""

from __future__ import annotations

from workbench.experiments.precision.actions import VARIABLES
from workbench.teleop.keys import Key

ATTENTION = tuple(VARIABLES)  # what keys 1-8 toggle, in this order

KEYS: tuple[Key, ...] = (
    *(Key(str(i + 1), f"attend_{v}", f"selective attention on {v}: {VARIABLES[v]}", strip=False)
      for i, v in enumerate(ATTENTION)),
    Key("0", "attend_none", "clear the selective attention", strip=False),
)
STRIP = "[b]1-8[/b] attention"  # the key strip's word for them
