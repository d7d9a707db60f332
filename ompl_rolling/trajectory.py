"""Rolled trajectories as documents (format ``ompl_rolling/trajectory-1``): JSON, gzip-compressed
JSON or numpy arrays, written atomically; and trajectories made elsewhere read back (CSV too)."""

from __future__ import annotations

import csv
import gzip
import io
import json
import math
import os
import tempfile
import zipfile
from dataclasses import dataclass, field, replace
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
    """The object as the task and trajectory files describe it (a user's surface loaded from a
    task file: its module, function, parameters and the module's SHA-256)."""
    description = getattr(surface, "description", None)
    if description:
        return dict(description)
    radius = getattr(surface, "radius", None)
    if radius is not None:
        return {"shape": "sphere", "radius": radius}
    axes = getattr(surface, "semi_axes", None)
    if axes is not None:
        return {"shape": "ellipsoid", "semi_axes": list(axes)}
    return {"shape": "parametric", "name": getattr(surface, "name", repr(surface))}


def surface_from_description(obj: dict):
    """The built-in surface a file's object description names (a sphere, an ellipsoid), or None
    (a parametric object, or no valid description)."""
    from .geometry.surface import Ellipsoid, Sphere
    try:
        if obj.get("shape") == "sphere":
            return Sphere(float(obj["radius"]))
        if obj.get("shape") == "ellipsoid":
            return Ellipsoid(tuple(float(a) for a in obj["semi_axes"]))
    except (KeyError, TypeError, ValueError, InvalidInputError):
        pass
    return None


def check_same_object(trajectory: "TrajectoryData", surface) -> None:
    """An InvalidInputError unless the trajectory's object (when its file names one) is
    ``surface``: checking one object's motion as another's would only report failed physics."""
    if not trajectory.object:
        return
    ours, theirs = object_description(surface), trajectory.object

    def same(a, b) -> bool:
        if isinstance(a, dict) and isinstance(b, dict):
            return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
        if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
            return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
        if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(b, bool):
            return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
        return a == b
    if not same(ours, theirs):
        raise InvalidInputError("trajectory", trajectory.source,
                                f"made for another object ({_describe(theirs)}) than the task's ({_describe(ours)})")


def _describe(obj: dict) -> str:
    return ", ".join(f"{k} {v}" for k, v in obj.items())


def trajectory_document(path: RolledPath, segments, time=None, **extra) -> dict:
    """JSON-ready description of a rolled path: object, segments and dense pose samples
    (each with its time ``t`` when ``time`` is given)."""
    R, t = path.poses()
    quaternions = matrix_to_quaternion(R)
    samples = [{"s": float(s), "position": t_i.tolist(), "quaternion": q.tolist(), "contact": x.tolist(),
                "u": u.tolist(), "psi": float(psi)}
               for s, t_i, q, x, u, psi in zip(path.s, t, quaternions, path.x, path.u, path.psi)]
    if time is not None:
        for sample, t_k in zip(samples, np.asarray(time, dtype=float).tolist()):
            sample["t"] = t_k
    charts = path.charts
    if np.any(charts != 0):  # u of another chart than the object's first (README: trajectory files)
        for sample, chart in zip(samples, charts.tolist()):
            sample["chart"] = chart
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
    return write_text_atomic(_compact_json(document), destination)


def _compact_json(value) -> str:
    # Compact: json's C encoder runs only without indent (indented, 10⁵ samples take seconds).
    return json.dumps(value, separators=(",", ":"))


#: Trajectory file kinds, by suffix: JSON, gzip-compressed JSON, numpy arrays (``.npz``).
TRAJECTORY_SUFFIXES = (".json", ".json.gz", ".npz")
#: The columns of an ``.npz`` trajectory (each an array with a row per sample), and ``t``
#: when the samples are timed.
NPZ_COLUMNS = ("s", "position", "quaternion", "contact", "u", "psi")
#: Columns a sample may have, in every kind of file: its time, and the chart of its ``u`` (the
#: index in the object's atlas; a file without it has every ``u`` in the first chart).
_OPTIONAL_COLUMNS = ("t", "chart")


def trajectory_suffix(path) -> str | None:
    """The trajectory kind of ``path`` (one of :data:`TRAJECTORY_SUFFIXES`), or None."""
    name = Path(path).name.lower()
    return next((suffix for suffix in sorted(TRAJECTORY_SUFFIXES, key=len, reverse=True) if name.endswith(suffix)),
                None)


def trajectory_stem(path) -> Path:
    """``path`` without its trajectory suffix (``out/plan.json.gz`` → ``out/plan``)."""
    path = Path(path)
    suffix = trajectory_suffix(path) or path.suffix
    return path.with_name(path.name[:len(path.name) - len(suffix)] if suffix else path.name)


def write_trajectory(document: dict, destination) -> Path:
    """Write a trajectory document atomically, in the kind its suffix names: ``.json``,
    ``.json.gz`` (the same JSON, gzip-compressed) or ``.npz`` (numpy arrays: the columns
    :data:`NPZ_COLUMNS` (and ``t``, ``chart`` when the samples have them), and ``document``, the
    rest of the document as JSON text)."""
    kind = trajectory_suffix(destination)
    if kind == ".json.gz":
        return write_bytes_atomic(gzip.compress(_compact_json(document).encode(), compresslevel=6, mtime=0),
                                  destination)
    if kind == ".npz":
        samples = document["samples"]
        columns = NPZ_COLUMNS + tuple(key for key in _OPTIONAL_COLUMNS if samples and key in samples[0])
        arrays = {key: np.array([sample[key] for sample in samples], dtype=float) for key in columns}
        rest = {k: v for k, v in document.items() if k != "samples"}
        buffer = io.BytesIO()
        np.savez_compressed(buffer, document=np.array(_compact_json(rest)), **arrays)
        return write_bytes_atomic(buffer.getvalue(), destination)
    return write_json_atomic(document, destination)


def write_text_atomic(text: str, destination) -> Path:
    """Write text the same way: to a temporary file beside ``destination``, then rename."""
    return write_bytes_atomic(text.encode(), destination)


def write_bytes_atomic(data: bytes, destination) -> Path:
    """Write bytes to a temporary file beside ``destination``, then rename it into place."""
    destination = Path(destination)
    destination.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=destination.name + ".", suffix=".tmp", dir=destination.parent)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)  # mkstemp makes it private; a result file is not
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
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
    s : (m,) arc length rolled on the plane, metres (None if the file has no ``s`` and no
        contacts: :meth:`with_contacts` computes it).
    R : (m, 3, 3), t : (m, 3) body-to-world poses, ``y = R q + t``.
    contact : (m, 2) contact point on the plane (None if the file has none: see
        :meth:`with_contacts`); u : (m, 2) chart point and psi : (m,), or None when the file
        has no planner state (a trajectory made elsewhere); chart : (m,) the index of u's chart
        in the object's atlas, or None when every u is of its first chart (files without charts).
    time : (m,) time of each sample, seconds, or None.
    segments : (n, 2) rows (heading rad, length m), or (n, 3) with a curvature (1/m, 0 for
        straight segments) when any segment is an arc.
    status : ``"exact"``, ``"approximate"``, ..., or None when the file has none.
    final_error : ``{"position": m, "orientation": rad}`` or ``{}``.
    stats : the file's statistics (``rolled_length``, ``maneuvers``, ...) or ``{}``.
    object : the object's description (``{"shape": "sphere", "radius": r}``, ...).
    source : the file read.
    """

    s: np.ndarray | None
    R: np.ndarray
    t: np.ndarray
    contact: np.ndarray | None
    u: np.ndarray | None
    psi: np.ndarray | None
    segments: np.ndarray
    status: str | None
    final_error: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)
    object: dict = field(default_factory=dict)
    source: str = ""
    time: np.ndarray | None = None
    chart: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.R)

    def poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Body poses (R (m, 3, 3), t (m, 3)), as :meth:`RolledPath.poses` gives them."""
        return self.R, self.t

    @property
    def x(self) -> np.ndarray:
        """The plane contacts (m, 2) (the name RolledPath uses)."""
        return self.contact

    def with_contacts(self, surface) -> "TrajectoryData":
        """This trajectory with its contacts and arc lengths, computed from the poses where the
        file has none: the contact is the body's lowest point (its support point in the
        direction straight down), s the plane distance along the contacts."""
        if self.contact is not None and self.s is not None:
            return self
        contact = self.contact
        if contact is None:
            from .verification import body_of
            down = np.einsum("mji,j->mi", self.R, np.array([0.0, 0.0, -1.0]))  # Rᵀ(−e₃), body frame
            lowest = body_of(surface).support(down)[0]
            contact = (np.einsum("mij,mj->mi", self.R, lowest) + self.t)[:, :2]
        s = self.s
        if s is None:
            s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(contact, axis=0), axis=1))])
        return replace(self, contact=contact, s=s)


#: Columns of a CSV trajectory (a header line names them, in any order; ``t`` is optional).
CSV_COLUMNS = ("t", "x", "y", "z", "qx", "qy", "qz", "qw")


def read_trajectory(path) -> TrajectoryData:
    """Read a trajectory file into arrays: JSON (format ``ompl_rolling/trajectory-1``), or CSV
    (suffix ``.csv``: a header line naming the columns ``t,x,y,z,qx,qy,qz,qw``, then a sample
    per line: the time, the body's position and its quaternion).

    In JSON only each sample's ``position`` and ``quaternion`` are required; ``contact``, ``s``,
    ``u``, ``psi`` and ``t`` are read when every sample has them (a trajectory made elsewhere
    may have none: see :meth:`TrajectoryData.with_contacts`).

    Raises
    ------
    InvalidInputError
        ``("trajectory", path, reason)`` for a missing or unreadable file, malformed JSON or
        CSV, another format, or samples that are missing, of the wrong shape or not finite.
    """
    source = os.fspath(path)

    def bad(reason: str) -> InvalidInputError:
        return InvalidInputError("trajectory", source, reason)

    if Path(source).suffix.lower() == ".csv":
        return _read_csv(source, bad)
    kind = trajectory_suffix(source)
    try:
        if kind == ".npz":
            document = _npz_document(source, bad)
        else:
            with (gzip.open(source, "rt", encoding="utf-8") if kind == ".json.gz"
                  else open(source, encoding="utf-8")) as handle:
                document = json.load(handle)
    except FileNotFoundError:
        raise bad("no such file") from None
    except json.JSONDecodeError as exc:
        raise bad(f"not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None
    except (OSError, EOFError, UnicodeDecodeError, zipfile.BadZipFile, ValueError) as exc:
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
    if not all(isinstance(sample, dict) for sample in samples):
        raise bad("every sample must be a JSON object")

    def column(key: str, width: int | None, required: bool = True) -> np.ndarray | None:
        having = sum(key in sample for sample in samples)
        if having == 0 and not required:
            return None
        if having < len(samples):
            first = next(i for i, sample in enumerate(samples) if key not in sample)
            raise bad(f"every sample needs {key!r} (sample {first} has none)" if required else
                      f"some samples have {key!r} and some not (sample {first} has none)")
        try:
            values = np.array([sample[key] for sample in samples], dtype=float)
        except (TypeError, ValueError, OverflowError):  # not numbers; integers too large for a float
            values = None
        shape = (len(samples),) if width is None else (len(samples), width)
        if values is None or values.shape != shape:
            raise bad(f"samples' {key!r} must be " + ("a number" if width is None else f"a list of {width} numbers"))
        if not np.all(np.isfinite(values)):
            raise bad(f"samples' {key!r} has non-finite values")
        return values

    try:  # the planner's own files, in one pass; on any trouble the column by column reading says what is wrong
        timed = "t" in samples[0]
        if not all(len(x["position"]) == 3 and len(x["quaternion"]) == 4 and len(x["contact"]) == 2
                   and len(x["u"]) == 2 and ("t" in x) == timed for x in samples):
            raise ValueError
        table = np.array([(x["s"], *x["position"], *x["quaternion"], *x["contact"], *x["u"], x["psi"],
                           x["t"] if timed else 0.0) for x in samples], dtype=float)
        if table.shape != (len(samples), 14) or not np.all(np.isfinite(table)):
            raise ValueError
        s, t, q, contact, u, psi = (table[:, 0], table[:, 1:4], table[:, 4:8], table[:, 8:10], table[:, 10:12],
                                    table[:, 12])
        time = table[:, 13] if timed else None
    except (KeyError, TypeError, ValueError, OverflowError):
        t = column("position", 3)
        q = column("quaternion", 4)
        s = column("s", None, required=False)
        contact = column("contact", 2, required=False)
        u = column("u", 2, required=False)
        psi = column("psi", None, required=False)
        time = column("t", None, required=False)
        if (u is None) != (psi is None):
            raise bad("samples need both 'u' and 'psi' (the planner's state), or neither")
    chart = None
    if any("chart" in sample for sample in samples):
        chart = column("chart", None)
        if u is None or np.any(chart != np.round(chart)) or np.any(chart < 0):
            raise bad("samples' 'chart' must be the index (0, 1, ...) of their u's chart")
        chart = chart.astype(np.int64)
    R = _rotations(q, bad)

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
                          final_error=dict(final_error), stats=dict(stats), object=dict(obj), source=source,
                          time=_times(time, bad), chart=chart)


def _npz_document(source: str, bad) -> dict:
    """The trajectory document of an ``.npz`` file (see :func:`write_trajectory`), its samples
    rebuilt from the arrays (a sample has the columns the file has)."""
    with np.load(source, allow_pickle=False) as arrays:
        if "document" not in arrays.files:
            raise bad("not a trajectory file: an .npz trajectory has a 'document' entry")
        document = json.loads(str(arrays["document"]))
        if not isinstance(document, dict):
            raise bad("not a trajectory file: its 'document' is not a JSON object")
        columns = {key: arrays[key] for key in NPZ_COLUMNS + _OPTIONAL_COLUMNS if key in arrays.files}
    lengths = {len(v) for v in columns.values()}
    if len(lengths) > 1:
        raise bad(f"the arrays have different lengths: { {k: len(v) for k, v in columns.items()} }")
    n = lengths.pop() if lengths else 0
    document["samples"] = [{key: (values[i].tolist()) for key, values in columns.items()} for i in range(n)]
    return document


def _times(time: np.ndarray | None, bad) -> np.ndarray | None:
    """The samples' times, which may stay but never go back."""
    if time is not None and np.any(np.diff(time) < 0):
        k = int(np.flatnonzero(np.diff(time) < 0)[0]) + 1
        raise bad(f"samples' 't' must not decrease: sample {k} is at {time[k]:.9g} s, after {time[k - 1]:.9g} s")
    return time


def _rotations(q: np.ndarray, bad) -> np.ndarray:
    """Rotation matrices of the quaternions (m, 4), each of length 1 (to
    :data:`~ompl_rolling.kinematics.pose.UNIT_QUATERNION_TOLERANCE`)."""
    from .kinematics.pose import UNIT_QUATERNION_TOLERANCE, quaternion_to_matrix
    norms = np.linalg.norm(q, axis=1)
    off = np.flatnonzero(np.abs(norms - 1.0) > UNIT_QUATERNION_TOLERANCE)
    if off.size:
        raise bad(f"samples' 'quaternion' must have length 1: sample {off[0]} has length {norms[off[0]]:.6g}")
    return quaternion_to_matrix(q, field="samples.quaternion")


def _read_csv(source: str, bad) -> TrajectoryData:
    """A CSV trajectory (see :func:`read_trajectory`)."""
    try:
        with open(source, encoding="utf-8", newline="") as handle:
            rows = [row for row in csv.reader(handle) if row and any(cell.strip() for cell in row)]
    except FileNotFoundError:
        raise bad("no such file") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise bad(f"cannot read the file as CSV ({type(exc).__name__}: {exc})") from None
    if not rows:
        raise bad("empty: expected a header line " + ",".join(CSV_COLUMNS) + " and samples")
    header = [cell.strip().lower() for cell in rows[0]]
    missing = [name for name in CSV_COLUMNS[1:] if name not in header]
    if missing:
        raise bad(f"the header line {','.join(header)!r} lacks the column(s) {', '.join(missing)} "
                  f"(expected {','.join(CSV_COLUMNS)})")
    if len(rows) < 2:
        raise bad("no samples")
    try:
        table = np.array([[float(cell) for cell in row] for row in rows[1:]], dtype=float)
    except ValueError as exc:
        raise bad(f"every sample line must hold numbers ({exc})") from None
    if table.ndim != 2 or table.shape[1] != len(header):
        widths = {len(row) for row in rows[1:]}
        raise bad(f"every sample line needs {len(header)} values, as the header has (found {sorted(widths)})")
    if not np.all(np.isfinite(table)):
        line = 2 + int(np.flatnonzero(~np.all(np.isfinite(table), axis=1))[0])
        raise bad(f"non-finite value on line {line}")
    col = {name: table[:, header.index(name)] for name in CSV_COLUMNS if name in header}
    t = np.column_stack([col["x"], col["y"], col["z"]])
    q = np.column_stack([col["qx"], col["qy"], col["qz"], col["qw"]])
    return TrajectoryData(s=None, R=_rotations(q, bad), t=t, contact=None, u=None, psi=None,
                          segments=np.zeros((0, 2)), status=None, source=source, time=_times(col.get("t"), bad))
