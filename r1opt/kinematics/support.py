"""Support-polygon geometry, vectorised over frames (paper §8, layers 1–2; the trajectory stage's balance rows).

The R1 Pro stands on three wheel contacts; its support polygon is their triangle ``P`` (counter-clockwise,
world xy). The safety margin scales it about its centroid ``c``:  ``P' = c + s (P − c)``, ``0 < s ≤ 1``
(``[feasibility] support_scale``; ``s = 1`` is the full triangle).

For a convex CCW polygon with vertices ``v_k`` and inward unit edge normals ``n_k``, the signed distance of a
point ``p`` used here is ``d(p) = min_k n_kᵀ (p − v_k)`` with ``n_k`` the inward unit normal of edge
``v_k → v_{k+1}``: ``d ≥ 0`` inside (the distance to the nearest edge), ``d < 0`` outside (the distance
past the most violated edge line; a lower bound of the Euclidean distance near a vertex).
"""

from __future__ import annotations

import numpy as np


def scale_polygon(polygon: np.ndarray, scale: float) -> np.ndarray:
    """(T, K, 2) polygons scaled about their vertex centroid: ``c + s (P − c)``."""
    centre = polygon.mean(axis=-2, keepdims=True)
    return centre + scale * (polygon - centre)


def half_planes(polygon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inward unit normals ``n_k`` (..., K, 2) and offsets ``b_k = n_kᵀ v_k`` (..., K) of convex CCW polygons
    (..., K, 2): ``d(p) = min_k (n_kᵀ p − b_k)`` (module docstring), the polygon is ``{p : n_kᵀ p ≥ b_k ∀k}``."""
    edges = np.roll(polygon, -1, axis=-2) - polygon
    inward = np.stack([-edges[..., 1], edges[..., 0]], axis=-1)
    inward /= np.linalg.norm(inward, axis=-1, keepdims=True)
    return inward, np.einsum("...kd,...kd->...k", inward, polygon)


def signed_distance(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """(T,) signed distance (m, positive inside) of points (T, 2) to convex CCW polygons (T, K, 2)."""
    inward, offset = half_planes(polygon)
    return np.min(np.einsum("tkd,td->tk", inward, points) - offset, axis=-1)
