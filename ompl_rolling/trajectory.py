"""Rolled trajectories as JSON documents (format ``ompl_rolling/trajectory-1``), written atomically."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

from .kinematics.pose import matrix_to_quaternion
from .kinematics.rolling import RolledPath

FORMAT = "ompl_rolling/trajectory-1"

#: The format promises consecutive samples' contacts at most this far apart (metres).
MAX_CONTACT_STEP = 1e-3


def object_description(surface) -> dict:
    """The object as the task and trajectory files describe it."""
    radius = getattr(surface, "radius", None)
    if radius is not None:
        return {"shape": "sphere", "radius": radius}
    axes = getattr(surface, "semi_axes", None)
    if axes is not None:
        return {"shape": "ellipsoid", "semi_axes": list(axes)}
    return {"shape": "parametric", "name": getattr(surface, "name", repr(surface))}


def trajectory_document(path: RolledPath, segments, **extra) -> dict:
    """JSON-ready description of a rolled path: object, segments and dense pose samples."""
    R, t = path.poses()
    quaternions = matrix_to_quaternion(R)
    samples = [{"s": float(s), "position": t_i.tolist(), "quaternion": q.tolist(), "contact": x.tolist(),
                "u": u.tolist(), "psi": float(psi)}
               for s, t_i, q, x, u, psi in zip(path.s, t, quaternions, path.x, path.u, path.psi)]
    segs = np.asarray(segments, dtype=float)
    rows = [{"heading": float(row[0]), "length": float(row[1])} for row in segs]
    if segs.shape[1] == 3:  # arcs: keep their curvature (1/m); straight segments have none
        for row, k in zip(rows, segs[:, 2]):
            if k != 0.0:
                row["curvature"] = float(k)
    return {"format": FORMAT, "object": object_description(path.surface), "segments": rows,
            **extra, "samples": samples}


def write_json_atomic(document: dict, destination) -> Path:
    """Write JSON to a temporary file beside ``destination``, then rename it into place,
    so that an interrupted run never leaves a truncated file."""
    destination = Path(destination)
    destination.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=destination.name + ".", suffix=".tmp", dir=destination.parent)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)  # mkstemp makes it private; a result file is not
        with os.fdopen(fd, "w") as handle:
            json.dump(document, handle, indent=1)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, destination)
    except BaseException:
        os.unlink(tmp)
        raise
    return destination


def save_figure_atomic(figure, destination, **savefig_options) -> Path:
    """Save a matplotlib figure the same way: to a temporary file beside it, then rename."""
    destination = Path(destination)
    destination.parent.mkdir(parents=True, exist_ok=True)
    tmp = destination.with_name(destination.name + ".tmp" + destination.suffix)
    try:
        figure.savefig(tmp, **savefig_options)
        os.replace(tmp, destination)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return destination
