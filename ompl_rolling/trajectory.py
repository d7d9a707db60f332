"""Rolled trajectories as JSON documents (format ``ompl_rolling/trajectory-1``), written atomically."""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InvalidInputError
from .kinematics.pose import matrix_to_quaternion
from .kinematics.rolling import RolledPath

FORMAT = "ompl_rolling/trajectory-1"

#: The format promises consecutive samples' contacts at most this far apart (metres).
MAX_CONTACT_STEP = 1e-3


def sample_spacing(surface, max_step: float | None = None) -> float:
    """Spacing (m) of the samples of a planned motion: ``max_step`` if given, else dense
    (:func:`~ompl_rolling.kinematics.rolling.dense_sample_spacing`) and at most the format's 1 mm."""
    from .kinematics.rolling import dense_sample_spacing
    return max_step or min(dense_sample_spacing(surface), MAX_CONTACT_STEP)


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


def jsonable(value):
    """Plain JSON types (numpy scalars and arrays converted)."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def write_json_atomic(document: dict, destination) -> Path:
    """Write JSON to a temporary file beside ``destination``, then rename it into place,
    so that an interrupted run never leaves a truncated file."""
    # Compact: json's C encoder runs only without indent (indented, 10⁵ samples take seconds).
    return write_text_atomic(json.dumps(document, separators=(",", ":")), destination)


def write_text_atomic(text: str, destination) -> Path:
    """Write text the same way: to a temporary file beside ``destination``, then rename."""
    destination = Path(destination)
    destination.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=destination.name + ".", suffix=".tmp", dir=destination.parent)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)  # mkstemp makes it private; a result file is not
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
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


# --------------------------------------------------------------------------- reading


@dataclass(frozen=True, eq=False)
class TrajectoryData:
    """A trajectory file read back into arrays (see :func:`read_trajectory`).

    Attributes
    ----------
    s : (m,) arc length rolled on the plane, metres.
    R : (m, 3, 3), t : (m, 3) body-to-world poses, ``y = R q + t``.
    contact : (m, 2) contact point on the plane; u : (m, 2) chart point; psi : (m,).
    segments : (n, 2) rows (heading rad, length m), or (n, 3) with a curvature (1/m, 0 for
        straight segments) when any segment is an arc.
    status : ``"exact"``, ``"approximate"``, ..., or None when the file has none.
    final_error : ``{"position": m, "orientation": rad}`` or ``{}``.
    stats : the file's statistics (``rolled_length``, ``maneuvers``, ...) or ``{}``.
    object : the object's description (``{"shape": "sphere", "radius": r}``, ...).
    source : the file read.
    """

    s: np.ndarray
    R: np.ndarray
    t: np.ndarray
    contact: np.ndarray
    u: np.ndarray
    psi: np.ndarray
    segments: np.ndarray
    status: str | None
    final_error: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)
    object: dict = field(default_factory=dict)
    source: str = ""

    def __len__(self) -> int:
        return len(self.s)

    def poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Body poses (R (m, 3, 3), t (m, 3)), as :meth:`RolledPath.poses` gives them."""
        return self.R, self.t

    @property
    def x(self) -> np.ndarray:
        """The plane contacts (m, 2) (the name RolledPath uses)."""
        return self.contact


def read_trajectory(path) -> TrajectoryData:
    """Read a trajectory file (format ``ompl_rolling/trajectory-1``) into arrays.

    Raises
    ------
    InvalidInputError
        ``("trajectory", path, reason)`` for a missing or unreadable file, malformed JSON,
        another format, or samples that are missing, of the wrong shape or not finite.
    """
    from .kinematics.pose import quaternion_to_matrix

    source = os.fspath(path)

    def bad(reason: str) -> InvalidInputError:
        return InvalidInputError("trajectory", source, reason)

    try:
        with open(source, encoding="utf-8") as handle:
            document = json.load(handle)
    except FileNotFoundError:
        raise bad("no such file") from None
    except json.JSONDecodeError as exc:
        raise bad(f"not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise bad(f"cannot read the file ({type(exc).__name__}: {exc})") from None
    except RecursionError:
        raise bad("not a trajectory file: JSON nested too deeply") from None
    if not isinstance(document, dict):
        raise bad(f"expected a JSON object with format {FORMAT!r}")
    if document.get("format") != FORMAT:
        raise bad(f"not a trajectory file: format is {document.get('format')!r}, expected {FORMAT!r}")
    samples = document.get("samples")
    if not isinstance(samples, list) or not samples:
        raise bad("no samples")

    def column(key: str, width: int | None) -> np.ndarray:
        try:
            values = np.array([sample[key] for sample in samples], dtype=float)
        except (KeyError, TypeError) as exc:
            raise bad(f"every sample needs {key!r} ({type(exc).__name__}: {exc})") from None
        except (ValueError, OverflowError):  # not numbers; integers too large for a float
            values = None
        shape = (len(samples),) if width is None else (len(samples), width)
        if values is None or values.shape != shape:
            raise bad(f"samples' {key!r} must be " + ("a number" if width is None else f"a list of {width} numbers"))
        if not np.all(np.isfinite(values)):
            raise bad(f"samples' {key!r} has non-finite values")
        return values

    try:  # one pass over the samples; on any trouble the column by column checks say what is wrong
        if not all(len(x["position"]) == 3 and len(x["quaternion"]) == 4 and len(x["contact"]) == 2
                   and len(x["u"]) == 2 for x in samples):
            raise ValueError
        table = np.array([(x["s"], *x["position"], *x["quaternion"], *x["contact"], *x["u"], x["psi"])
                          for x in samples], dtype=float)
        if table.shape != (len(samples), 13) or not np.all(np.isfinite(table)):
            raise ValueError
        s, t, q, contact, u, psi = (table[:, 0], table[:, 1:4], table[:, 4:8], table[:, 8:10], table[:, 10:12],
                                    table[:, 12])
    except (KeyError, TypeError, ValueError, OverflowError):
        s = column("s", None)
        t = column("position", 3)
        q = column("quaternion", 4)
        contact = column("contact", 2)
        u = column("u", 2)
        psi = column("psi", None)
    if np.any(np.linalg.norm(q, axis=1) < 1e-9):
        raise bad("samples' 'quaternion' has a zero-length quaternion")
    R = quaternion_to_matrix(q, field="samples.quaternion")

    rows = document.get("segments", [])
    if not isinstance(rows, list):
        raise bad("'segments' must be a list")
    try:
        segs = [[float(r["heading"]), float(r["length"]), float(r.get("curvature", 0.0))] for r in rows]
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise bad(f"every segment needs a heading and a length ({type(exc).__name__}: {exc})") from None
    segments = np.array(segs, dtype=float).reshape(-1, 3)
    if not np.any(segments[:, 2] != 0.0):
        segments = segments[:, :2].copy()

    status = document.get("status")
    final_error = document.get("final_error") or {}
    stats = document.get("stats") or {}
    obj = document.get("object") or {}
    for key, value in (("final_error", final_error), ("stats", stats), ("object", obj)):
        if not isinstance(value, dict):
            raise bad(f"{key!r} must be a JSON object")
    if status is not None and not isinstance(status, str):
        raise bad("'status' must be a string")
    return TrajectoryData(s=s, R=R, t=t, contact=contact, u=u, psi=psi, segments=segments, status=status,
                          final_error=dict(final_error), stats=dict(stats), object=dict(obj), source=source)
