"""The still summary figure of a plan (PNG, SVG, PDF)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._common import (_as_traj, _chars, _check_suffix, _cmap, _decimate, _draw_frame, _draw_object_view, FIGURE_SUFFIXES,
                      _GOAL, _instants, _object_label, _object_views, _scene, SIDE, _START, _title, TOP, _Trace,
                      _trace_step)


def summary_figure(task, trajectory, *, instants: int = 9, width: float = 12.0):
    """A still summary of a plan (a :class:`matplotlib.figure.Figure`, Agg canvas).

    Parameters
    ----------
    task : Task or None
        The task planned (obstacles, bounds, start and goal); None: no obstacles, and the
        object from the trajectory (spheres and ellipsoids).
    trajectory : TrajectoryData, path of a trajectory file, RolledPath or RollingPlan.
    instants : body outlines drawn along the path (evenly spread in rolled length).
    width : figure width, inches.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    traj = _as_traj(trajectory, task)
    scene = _scene(task, traj)
    body = scene.body
    cmap = _cmap()
    norm = Normalize(float(traj.s[0]), float(max(traj.s[-1], traj.s[0] + 1e-12)))

    # Layout: heights from the views' aspect ratios.
    axes_width = 0.86 * width
    ar_top = (scene.ylim[1] - scene.ylim[0]) / (scene.xlim[1] - scene.xlim[0])
    ar_side = (scene.zlim[1] - scene.zlim[0]) / (scene.xlim[1] - scene.xlim[0])
    h_top = float(np.clip(axes_width * ar_top, 2.4, 6.5))
    h_side = float(np.clip(axes_width * ar_side, 1.1, 2.8))
    h_obj = 3.6
    height = h_top + h_side + h_obj + 1.9
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(3, 3, height_ratios=[h_top, h_side, h_obj], width_ratios=[1, 1, 1.05])
    ax_top = fig.add_subplot(grid[0, :])
    ax_side = fig.add_subplot(grid[1, :])
    ax_obj = [fig.add_subplot(grid[2, 0]), fig.add_subplot(grid[2, 1])]
    ax_info = fig.add_subplot(grid[2, 2])

    # -- top view
    entries = _draw_frame(ax_top, scene, TOP, top=True)
    keep = _decimate(traj.s, _trace_step(traj, (scene.xlim[1] - scene.xlim[0]) / 3000, 60000))
    _Trace(ax_top, traj.contact[keep], traj.s[keep], norm, cmap, lw=0.6, zorder=4)
    idx = _instants(traj.s, instants)
    for k in idx:
        colour = cmap(norm(traj.s[k]))
        for ax, view in ((ax_top, TOP), (ax_side, SIDE)):
            outline = body.silhouette(traj.R[k], traj.t[k], view)
            ax.plot(*np.vstack([outline, outline[:1]]).T, color=colour, lw=1.0, alpha=0.85, zorder=5)
    handles = [Patch(**{"label": label, **style}) for label, style in entries.items()]
    # Start and goal: the body's outline and the contact point.
    marks = [("start", scene.start_pose or (traj.R[0], traj.t[0]), traj.contact[0], _START, "o", "-"),
             ("goal", scene.goal_pose or (traj.R[-1], traj.t[-1]),
              task.goal_pose[1] if task is not None else traj.contact[-1], _GOAL, "*", (0, (4, 2)))]
    for label, pose, point, colour, marker, ls in marks:
        for ax, view in ((ax_top, TOP), (ax_side, SIDE)):
            outline = body.silhouette(*pose, view)
            ax.plot(*np.vstack([outline, outline[:1]]).T, color=colour, lw=2.0, ls=ls, zorder=6)
        ax_top.plot(*point, marker=marker, color=colour, ms=10 if marker == "*" else 7, mec="white", mew=0.8,
                    zorder=8, ls="none")
        handles.append(Line2D([], [], color=colour, lw=2.0, ls=ls, marker=marker, mec="white", ms=8,
                              label=f"{label}: body and contact"))
    handles.append(Line2D([], [], color=cmap(0.55), lw=1.0, label=f"body outline at {len(idx)} instants"))
    handles.append(Line2D([], [], color=cmap(0.3), lw=2.0, label="contact trace (colour: rolled length)"))
    ax_top.set_title("seen from above: contact trace on the plane, body outlines", fontsize=10, loc="left")
    if scene.ceilings:
        ax_top.text(0.995, 0.985, f"ceiling at z = {scene.ceilings[0]:.3g} m (side view)",
                    transform=ax_top.transAxes, ha="right", va="top", fontsize=8, color="0.25",
                    bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.5), zorder=9)

    # -- side view
    section_y = float(np.mean(traj.contact[:, 1]))
    side_entries = _draw_frame(ax_side, scene, SIDE, top=False, section_y=section_y)
    for label, style in side_entries.items():
        if label not in entries:
            handles.insert(0, Patch(**{"label": label, **style}))
    ax_side.set_title("side view (x–z): obstacles along the path, projected", fontsize=10, loc="left")

    # -- the trace on the object
    q, normals = traj.body_contacts()
    keep_obj = _decimate(traj.s, _trace_step(traj, body.size / 400, 100000))
    q, normals, s_obj = q[keep_obj], normals[keep_obj], traj.s[keep_obj]
    for ax, (view, title, h, w, inverted) in zip(ax_obj, _object_views(normals)):
        _draw_object_view(ax, body, view, h, w, inverted)
        pts = q[:, [h, w]] * 100
        facing = normals @ view.camera > 0.0
        _Trace(ax, pts, s_obj, norm, cmap, visible=~facing, lw=0.5, alpha=0.2, zorder=3)
        _Trace(ax, pts, s_obj, norm, cmap, visible=facing, lw=0.9, zorder=4)
        for point, normal, colour, marker in ((q[0], normals[0], _START, "o"), (q[-1], normals[-1], _GOAL, "*")):
            if normal @ view.camera > 0:
                ax.plot(point[h] * 100, point[w] * 100, marker=marker, color=colour, mec="white", mew=0.8,
                        ms=10 if marker == "*" else 7, zorder=6)
        ax.set_title(f"contact trace on the object, {title}", fontsize=10, loc="left")
    # -- legend, colour bar, numbers
    ax_info.axis("off")
    ax_info.legend(handles=handles, loc="upper left", fontsize=8, frameon=False, borderaxespad=0.0)
    bar = fig.colorbar(_scalar_mappable(cmap, norm), ax=ax_info, orientation="horizontal", fraction=0.09,
                       pad=0.02, aspect=30)
    bar.set_label("rolled length s (m)", fontsize=9)
    info = [_object_label(scene.surface), f"{len(traj.s):,} samples"]
    if isinstance(traj.stats.get("predicted_maneuvers"), (int, float)):
        info.append(f"predicted maneuvers {traj.stats['predicted_maneuvers']}")
    ax_info.text(0.0, 0.0, "\n".join(info), transform=ax_info.transAxes, fontsize=8, va="bottom", color="0.25")
    fig.suptitle(_title(scene, _chars(width, 11)), fontsize=11)
    return fig


def _scalar_mappable(cmap, norm):
    from matplotlib.cm import ScalarMappable

    mappable = ScalarMappable(norm=norm, cmap=cmap)
    mappable.set_array([])
    return mappable


def save_summary(task, trajectory, path, *, dpi: int = 110, **options) -> Path:
    """Write :func:`summary_figure` to ``path`` (``.png``, ``.svg`` or ``.pdf``), atomically.

    ``options`` go to :func:`summary_figure` (``instants``, ``width``). Returns the path."""
    from ..trajectory import save_figure_atomic

    path = _check_suffix(path, FIGURE_SUFFIXES, "a still picture")
    fig = summary_figure(task, trajectory, **options)
    return save_figure_atomic(fig, path, dpi=dpi)
