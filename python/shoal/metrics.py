"""School figures from state arrays, with the definitions of the run summary's ``school``
(``docs/minds.md``): heading is the snout (node 0) minus the mean of nodes 5–8 (the second
ring); a fish's centre is the unweighted mean of its 23 nodes."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def _headings(nodes: np.ndarray) -> np.ndarray:
    h = nodes[:, 0, :] - nodes[:, 5:9, :].mean(axis=1)
    n = np.linalg.norm(h, axis=1, keepdims=True)
    return np.divide(h, n, out=np.zeros_like(h), where=n > 0)


def polarization(nodes: ArrayLike) -> float:
    """Length of the mean unit heading of fishes ``nodes`` (k, 23, 3): 1 when all are
    parallel, near 0 when they point every way. NaN for fewer than two fishes."""
    a = np.asarray(nodes, dtype=np.float64)
    if a.ndim != 3 or a.shape[1:] != (23, 3):
        raise ValueError(f"nodes must have shape (k, 23, 3), got {a.shape}")
    if len(a) < 2:
        return float("nan")
    h = _headings(a)
    valid = np.linalg.norm(h, axis=1) > 0
    return float(np.linalg.norm(h[valid].sum(axis=0)) / max(valid.sum(), 1))


def nearest_neighbour_bl(nodes: ArrayLike, body_length: ArrayLike) -> float:
    """Mean distance from each fish's centre to its nearest neighbour's, in that fish's body
    lengths. ``nodes`` (k, 23, 3), ``body_length`` (k,) or a number. NaN for fewer than two."""
    a = np.asarray(nodes, dtype=np.float64)
    if a.ndim != 3 or a.shape[1:] != (23, 3):
        raise ValueError(f"nodes must have shape (k, 23, 3), got {a.shape}")
    if len(a) < 2:
        return float("nan")
    bl = np.broadcast_to(np.asarray(body_length, dtype=np.float64), (len(a),))
    c = a.mean(axis=1)
    d = np.linalg.norm(c[:, None, :] - c[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    return float((d.min(axis=1) / bl).mean())
