"""The envs' action <-> the ego's acceleration in m/s² (plain NumPy, shared by envs and drivers).

The action is the acceleration normalised linearly to [−1, 1] over ``acceleration_range_mps2``:
−1 applies the range's low end, +1 its high end.
"""

from __future__ import annotations

import numpy as np

__all__ = ["DEFAULT_ACCELERATION_RANGE_MPS2", "acceleration_to_action", "action_to_acceleration"]

DEFAULT_ACCELERATION_RANGE_MPS2 = (-6.0, 3.0)
"""Default range of the ego's acceleration [m/s²]: the planner's behaviour fan."""


def acceleration_to_action(acceleration_mps2: float, acceleration_range_mps2=DEFAULT_ACCELERATION_RANGE_MPS2):
    """The env action (shape (1,), float32, in [−1, 1]) that applies ``acceleration_mps2``.

    Example:
        >>> acceleration_to_action(-1.5).tolist(), acceleration_to_action(3.0).tolist()
        ([0.0], [1.0])
    """
    lo, hi = acceleration_range_mps2
    u = 2.0 * (float(acceleration_mps2) - lo) / (hi - lo) - 1.0
    return np.array([min(max(u, -1.0), 1.0)], dtype=np.float32)


def action_to_acceleration(action, acceleration_range_mps2=DEFAULT_ACCELERATION_RANGE_MPS2) -> float:
    """The acceleration [m/s²] an env action applies (clipped to [−1, 1] first)."""
    lo, hi = acceleration_range_mps2
    u = min(max(float(np.asarray(action).reshape(-1)[0]), -1.0), 1.0)
    return lo + 0.5 * (u + 1.0) * (hi - lo)
