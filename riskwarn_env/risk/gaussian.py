"""Gaussian collision term (paper eq. prodgauss) and rotated 2-D covariances.

The planner works on covariance *components* (xx, xy, yy) so that every operation is one NumPy
ufunc over the whole (risk factor × behaviour × time × other) array; :func:`gaussian_overlap` is the
public (..., 2, 2) form of the same kernel.
"""

from __future__ import annotations

import numpy as np

__all__ = ["gaussian_overlap", "rotated_covariance"]


def gaussian_overlap(mu_a: np.ndarray, cov_a: np.ndarray, mu_b: np.ndarray, cov_b: np.ndarray) -> np.ndarray:
    """Overlap ∫ N(x; μa, Σa) N(x; μb, Σb) dx of two 2-D Gaussians [1/m²].

    Equals ``|2π(Σa+Σb)|^(-1/2) exp(-½ dᵀ(Σa+Σb)⁻¹d)`` with ``d = μb − μa``, the density of
    N(0, Σa + Σb) at d. Broadcasts over any leading dimensions.

    Args:
        mu_a: means, shape (..., 2).
        cov_a: covariances, shape (..., 2, 2), symmetric positive definite.
        mu_b: means, shape (..., 2).
        cov_b: covariances, shape (..., 2, 2).

    Returns:
        The overlap, shape of the broadcast leading dimensions.

    Example:
        >>> import numpy as np
        >>> float(gaussian_overlap(np.zeros(2), np.eye(2), np.zeros(2), np.eye(2)))  # 1 / (2π·2)
        0.07957747154594767
    """
    mu_a, mu_b = np.asarray(mu_a, dtype=float), np.asarray(mu_b, dtype=float)
    cov_a, cov_b = np.asarray(cov_a, dtype=float), np.asarray(cov_b, dtype=float)
    for name, mu in (("mu_a", mu_a), ("mu_b", mu_b)):
        if mu.ndim < 1 or mu.shape[-1] != 2:
            raise ValueError(f"{name} must have shape (..., 2), got {mu.shape}")
    for name, cov in (("cov_a", cov_a), ("cov_b", cov_b)):
        if cov.ndim < 2 or cov.shape[-2:] != (2, 2):
            raise ValueError(f"{name} must have shape (..., 2, 2), got {cov.shape}")
    d = mu_b - mu_a
    s = cov_a + cov_b
    sxx, sxy, syx, syy = s[..., 0, 0], s[..., 0, 1], s[..., 1, 0], s[..., 1, 1]
    det = sxx * syy - sxy * syx
    if np.any(det <= 0.0) or np.any(sxx <= 0.0):
        raise ValueError("cov_a + cov_b must be positive definite")
    dx, dy = d[..., 0], d[..., 1]
    quad = (syy * dx * dx - (sxy + syx) * dx * dy + sxx * dy * dy) / det
    return np.exp(-0.5 * quad) / (2.0 * np.pi * np.sqrt(det))


def rotated_covariance_components(
    var_lon: np.ndarray, var_lat: np.ndarray, cos: np.ndarray, sin: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Components (xx, xy, yy) of R(ψ) diag(var_lon, var_lat) R(ψ)ᵀ, with cos ψ, sin ψ given. Broadcasts."""
    diff = var_lon - var_lat
    cc = cos * cos
    return var_lat + cc * diff, cos * sin * diff, var_lon - cc * diff


def rotated_covariance(var_lon: np.ndarray, var_lat: np.ndarray, heading_rad: np.ndarray) -> np.ndarray:
    """R(ψ) diag(var_lon, var_lat) R(ψ)ᵀ as (..., 2, 2) matrices.

    Example:
        >>> rotated_covariance(4.0, 1.0, np.pi / 2).round(12)
        array([[1., 0.],
               [0., 4.]])
    """
    xx, xy, yy = rotated_covariance_components(
        np.asarray(var_lon, dtype=float),
        np.asarray(var_lat, dtype=float),
        np.cos(heading_rad),
        np.sin(heading_rad),
    )
    return np.stack([np.stack([xx, xy], axis=-1), np.stack([xy, yy], axis=-1)], axis=-2)
