"""Behaviour profiles: apply an acceleration until a target speed is reached, then hold it (paper)."""

from __future__ import annotations

import numpy as np

__all__ = ["behaviour_fan", "motion_profile"]


def behaviour_fan(
    accelerations_mps2: np.ndarray, target_speeds_mps: np.ndarray | None, desired_speed_mps: float
) -> tuple[np.ndarray, np.ndarray]:
    """Accelerations and target speeds of all behaviours, each (H,).

    Without explicit targets: 0 for braking, ``desired_speed_mps`` for accelerating. With targets: every
    (acceleration, target) pair, the zero acceleration once.
    """
    a = np.asarray(accelerations_mps2, dtype=float)
    if target_speeds_mps is None:
        return a, np.where(a < 0.0, 0.0, desired_speed_mps)
    moving = a[a != 0.0]
    targets = np.asarray(target_speeds_mps, dtype=float)
    acc = np.concatenate(([0.0], np.repeat(moving, len(targets))))
    tgt = np.concatenate(([0.0], np.tile(targets, len(moving))))
    return acc, tgt


def motion_profile(
    speed_mps: np.ndarray, acceleration_mps2: np.ndarray, target_speed_mps: np.ndarray, time_s: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closed-form speed and distance of "accelerate until the target speed, then hold".

    Args:
        speed_mps: initial speeds v0 (B,).
        acceleration_mps2: accelerations a (B,); 0 means constant velocity.
        target_speed_mps: target speeds (B,); a target on the wrong side of v0 means constant velocity.
        time_s: prediction times (K,).

    Returns:
        ``speed (B, K)``, ``distance (B, K)`` travelled since time 0, and the ramp durations ``T (B,)``.
    """
    ramp = np.divide(
        target_speed_mps - speed_mps, acceleration_mps2, out=np.zeros_like(speed_mps), where=acceleration_mps2 != 0.0
    )
    np.maximum(ramp, 0.0, out=ramp)
    tau = np.minimum(time_s, ramp[:, None])  # (B, K) time spent on the ramp
    a_tau = acceleration_mps2[:, None] * tau
    speed = speed_mps[:, None] + a_tau
    np.maximum(speed, 0.0, out=speed)  # held after the ramp
    # distance = v0 t + a τ (t − τ/2)
    tau *= -0.5
    tau += time_s
    a_tau *= tau
    distance = np.multiply.outer(speed_mps, time_s)
    distance += a_tau
    return speed, distance, ramp
