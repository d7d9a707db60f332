"""Pictures of rolling plans: a still summary (PNG), an animation (GIF, or MP4 with ffmpeg), a
3-D scene (glTF binary, ``.glb``, animated) and a web page that plays it (``.html``). One
module per output: :mod:`.summary`, :mod:`.animation`, :mod:`.scene`, :mod:`.page`; what they
share (reading the trajectory, the scene's contents, the body's model) is in :mod:`._common`.

All functions take the task (:class:`~ompl_rolling.task.Task`, or None: the object is then read
from the trajectory, which works for spheres and ellipsoids, and there are no obstacles) and the
trajectory: a :class:`~ompl_rolling.trajectory.TrajectoryData` (:func:`read_trajectory`), a
trajectory file's path, or a :class:`RolledPath` / :class:`RollingPlan`.

- :func:`summary_figure`, :func:`save_summary`: top view (obstacles, workspace bounds, the contact
  trace on the plane coloured by rolled length, body outlines at several instants, start and
  goal), side view (x–z, with ceilings), the contact trace on the object's surface (two
  orthographic views of the body, in body coordinates: the paper's figure 3), and a title line
  with status, errors, rolled length and maneuvers.
- :func:`animate`: the body rolling in top and side views (coloured quadrants show its
  rotation), the traces growing on the plane and on the object.
- :func:`export_glb`: floor, obstacles, the body moved by a glTF animation over the motion's
  time (and pale snapshots of it), the goal, and the contact traces on the plane and on the
  object (thin tubes). glTF is y-up: the scene's root node ``z_up`` turns the package's z-up
  world into it; every other node is in world metres.
- :func:`export_page`: one self-contained HTML file that plays that scene with three.js
  (embedded: no network), with orbit controls, a time slider and the traces growing.
- :func:`render`: one of them, chosen by the output's suffix.

Matplotlib is used through :class:`matplotlib.figure.Figure` objects with the Agg canvas (no
pyplot, no global backend state), and imported only when a picture is made. Every file is
written atomically: to a temporary file beside it, then renamed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from ..errors import InvalidInputError
from ._common import ANIMATION_SUFFIXES, DEFAULT_FRAMES, FIGURE_SUFFIXES, SCENE_SUFFIXES  # noqa: F401
from .animation import animate
from .page import PAGE_SUFFIXES, export_page
from .scene import export_glb
from .summary import save_summary, summary_figure

#: Every kind of picture, by suffix.
OUTPUT_SUFFIXES = FIGURE_SUFFIXES + ANIMATION_SUFFIXES + SCENE_SUFFIXES + PAGE_SUFFIXES

__all__ = ["FIGURE_SUFFIXES", "animate", "export_glb", "export_page", "render", "save_summary", "summary_figure"]


def render(task, trajectory, path, *, progress: Callable[[int, int], None] | None = None, **options) -> Path:
    """Write the picture the suffix of ``path`` asks for: ``.png``/``.svg``/``.pdf`` a summary
    (:func:`save_summary`), ``.gif``/``.mp4`` an animation (:func:`animate`, with ``progress``),
    ``.glb`` a 3-D scene (:func:`export_glb`), ``.html`` a page that plays it (:func:`export_page`);
    ``options`` go to that function."""
    suffix = Path(path).suffix.lower()
    if suffix in FIGURE_SUFFIXES:
        return save_summary(task, trajectory, path, **options)
    if suffix in ANIMATION_SUFFIXES:
        return animate(task, trajectory, path, progress=progress, **options)
    if suffix in SCENE_SUFFIXES:
        return export_glb(task, trajectory, path, **options)
    if suffix in PAGE_SUFFIXES:
        return export_page(task, trajectory, path, **options)
    raise InvalidInputError("output", str(path), "expected " + ", ".join(OUTPUT_SUFFIXES))
