"""World scale: the simulator runs in millimetres, kilograms and seconds.

PyBullet's contact solver keeps resting penetrations near 1e-5 *units* whatever the body size, so
in metre units a resting body sinks ~10 µm (as large as a precision fit's clearance) while in
millimetre units it sinks ~0.01 µm. With mm-kg-s the force unit is the millinewton (kg·mm/s²)
and the torque unit mN·mm. Recordings are written in SI (m, N, N·m, rad) through these helpers.
"""

GRAVITY = 9810.0  # mm/s²
M_PER_UNIT = 1e-3  # length: sim unit (mm) -> m
N_PER_UNIT = 1e-3  # force: mN -> N
NM_PER_UNIT = 1e-6  # torque: mN·mm -> N·m
NS_PER_S = 1_000_000_000


def wrap_deg(deg: float, period: float = 360.0) -> float:
    """An angle (deg) wrapped into [-period/2, period/2): a yaw, or one modulo a part's symmetry."""
    return (deg + period / 2) % period - period / 2
