"""Plane paths of straight segments and circular arcs, the form every planned motion takes.

A path is an array of pieces, rows ``(heading at start rad, length m, curvature 1/m)``
(curvature 0: a straight segment; positive turns left). A *corner* is where the heading
jumps between two pieces: the contact stops and leaves in a new direction (the body does
not spin; only the direction of the plane velocity changes). A robot has to stop there.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InvalidInputError

#: Heading jumps smaller than this (rad) are not corners (round-off of summed headings).
CORNER_ANGLE = 1e-6


def plane_pieces(segments) -> np.ndarray:
    """``segments`` (n, 2) rows (heading, length) or (n, 3) with curvature, as (n, 3) pieces."""
    seg = np.asarray(segments, dtype=float)
    if seg.size == 0:
        return np.zeros((0, 3))
    if seg.ndim != 2 or seg.shape[1] not in (2, 3):
        raise InvalidInputError("segments", seg.shape, "expected rows (heading, length[, curvature])")
    if seg.shape[1] == 2:
        seg = np.column_stack([seg, np.zeros(len(seg))])
    return seg


def end_headings(pieces) -> np.ndarray:
    """Heading (rad) at the end of each piece: ``heading + curvature × length``."""
    p = plane_pieces(pieces)
    return p[:, 0] + p[:, 1] * p[:, 2]


def corner_count(pieces, angle: float = CORNER_ANGLE) -> int:
    """Number of corners: heading jumps larger than ``angle`` between consecutive pieces
    of positive length (zero-length pieces are skipped; a turn in place is one corner)."""
    p = plane_pieces(pieces)
    p = p[p[:, 1] > 0]
    if len(p) < 2:
        return 0
    jumps = p[1:, 0] - end_headings(p)[:-1]
    return int(np.sum(np.abs(np.remainder(jumps + math.pi, 2 * math.pi) - math.pi) > angle))


def path_length(pieces) -> float:
    """Total length rolled on the plane (m)."""
    p = plane_pieces(pieces)
    return float(np.sum(p[:, 1]))


def reversed_path(pieces) -> np.ndarray:
    """The same plane path run backwards: pieces in reverse order, each starting at its end
    heading turned by π, with the opposite curvature. Rolling it from the state where the
    path ends returns to where the path starts (rolling is reversible)."""
    p = plane_pieces(pieces)[::-1].copy()
    p[:, 0] = p[:, 0] + p[:, 1] * p[:, 2] + math.pi
    p[:, 2] = -p[:, 2]
    return p
