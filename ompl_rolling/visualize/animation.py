"""Animations of a plan: GIF (Pillow) or MP4 (ffmpeg)."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import InvalidInputError
from ._common import (ANIMATION_SUFFIXES, _as_traj, _BodySprite, _chars, _check_suffix, _cmap, _decimate, DEFAULT_FRAMES,
                      _draw_frame, _draw_object_view, _GOAL, _instants, _object_views, _scene, SIDE, _START,
                      _temporary_beside, _title, TOP, _Trace, _trace_step, _Traj)


def _frame_count(n_samples: int, fps: float, frames, duration) -> int:
    if frames is not None and duration is not None:
        raise InvalidInputError("frames", frames, "give frames or duration, not both")
    if duration is not None:
        if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
            raise InvalidInputError("duration", duration, "expected a positive number of seconds")
        frames = max(2, round(duration * fps))
    elif frames is None:
        frames = DEFAULT_FRAMES
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise InvalidInputError("frames", frames, "expected a positive integer")
    return int(min(frames, n_samples))


def animate(task, trajectory, path, *, fps: float = 20, frames: int | None = None, duration: float | None = None,
            dpi: int = 80, width: float = 9.6, progress: Callable[[int, int], None] | None = None) -> Path:
    """Write an animation of the plan: ``.gif`` (Pillow) or ``.mp4`` (needs ffmpeg).

    Top view (obstacles, the contact trace growing on the plane, the body rolling: its
    coloured quadrants show the rotation) and, below, a side view following the body and the
    contact trace growing on the object's surface (body coordinates).

    Parameters
    ----------
    task : Task or None (no obstacles; the object from the trajectory).
    trajectory : TrajectoryData, path of a trajectory file, RolledPath or RollingPlan.
    path : output file, ``.gif`` or ``.mp4``.
    fps : frames per second.
    frames : number of frames (default 150), evenly spread in rolled length, or
    duration : seconds of animation instead (``frames = duration × fps``); not both.
    dpi : pixels per inch; the picture is ``width`` inches wide (default 9.6 in: 768 px at 80 dpi).
    progress : called after each frame as ``progress(frames_done, n_frames)``.

    Returns the path written (atomically: a temporary file beside it, then renamed).

    Raises
    ------
    InvalidInputError
        ``("output", path, ...)`` for another suffix, or for ``.mp4`` without ffmpeg;
        bad ``frames``, ``duration`` or ``fps``.
    """
    import matplotlib.animation as manimation

    path = _check_suffix(path, ANIMATION_SUFFIXES, "an animation")
    mp4 = path.suffix.lower() == ".mp4"
    if mp4 and not manimation.writers.is_available("ffmpeg"):
        raise InvalidInputError("output", str(path), "mp4 needs ffmpeg, which is not installed; write .gif")
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
        raise InvalidInputError("fps", fps, "expected a positive number")
    traj = _as_traj(trajectory, task)
    n_frames = _frame_count(len(traj.s), fps, frames, duration)
    animation = _Animation(task, traj, n_frames, width=width, dpi=dpi)

    tmp = _temporary_beside(path)
    try:
        blit = _Blitter(animation)
        if mp4:
            sink = _Mp4Sink(tmp, fps)
        else:  # one palette for all frames, from the last (the whole trace) and the first
            sink = _GifSink(tmp, fps, [blit.frame(n_frames - 1), blit.frame(0)])
        try:
            for i in range(n_frames):
                sink.add(blit.frame(i))
                if progress is not None:
                    progress(i + 1, n_frames)
        except BaseException:
            sink.abort()
            raise
        sink.finish()
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


class _Blitter:
    """Frames (h, w, 3) uint8 of an :class:`_Animation`. The static background is drawn once;
    the side view is drawn into it again when its window moves, and the traces' bins once
    they are complete; then each frame draws only what still moves, in z order."""

    def __init__(self, animation: "_Animation"):
        self.animation = animation
        fig = animation.fig
        self.moving = sorted(animation.moving, key=lambda a: a.get_zorder())
        for artist in self.moving:
            artist.set_animated(True)
        animation.side.set_visible(False)
        fig.canvas.draw()
        self.base = fig.canvas.copy_from_bbox(fig.bbox)
        animation.side.set_visible(True)
        self.window = None
        self.baked: set = set()
        self.background = None

    def _draw(self, artists) -> None:
        for artist in sorted(artists, key=lambda a: a.get_zorder()):
            self.animation.fig.draw_artist(artist)

    def frame(self, i: int) -> np.ndarray:
        animation = self.animation
        fig, canvas = animation.fig, animation.fig.canvas
        animation.update(i)
        window, done = animation.windows[i], animation.completed()
        if window != self.window or not self.baked <= done:  # (re)build the background
            canvas.restore_region(self.base)
            animation.side.set_xlim(*window)
            fig.draw_artist(animation.side)  # without its moving artists (they are animated)
            self._draw(done)
            self.background = canvas.copy_from_bbox(fig.bbox)
            self.window, self.baked = window, set(done)
        elif done - self.baked:  # bins completed since: into the background
            canvas.restore_region(self.background)
            self._draw(done - self.baked)
            self.background = canvas.copy_from_bbox(fig.bbox)
            self.baked = set(done)
        canvas.restore_region(self.background)
        for artist in self.moving:
            if artist not in self.baked:
                fig.draw_artist(artist)
        return np.array(canvas.buffer_rgba())[..., :3]


class _GifSink:
    """Frames to a GIF with Pillow, as matplotlib's PillowWriter does, but with one palette for all
    frames (made from ``samples``), without dithering: sharper lines, smaller files, fast, and
    one byte per pixel held in memory."""

    def __init__(self, path: Path, fps: float, samples):
        from PIL import Image

        self.path, self.fps, self.images = path, fps, []
        montage = Image.fromarray(np.concatenate(list(samples), axis=0), "RGB")
        self.palette = montage.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)

    def add(self, frame: np.ndarray) -> None:
        from PIL import Image

        image = Image.fromarray(frame, "RGB")
        self.images.append(image.quantize(palette=self.palette, dither=Image.Dither.NONE))

    def finish(self) -> None:
        first, rest = self.images[0], self.images[1:]
        durations = [round(1000 / self.fps)] * len(self.images)
        durations[-1] = max(durations[-1], 1500)  # a pause on the last frame before it starts again
        first.save(self.path, format="GIF", save_all=True, append_images=rest, duration=durations, loop=0)

    def abort(self) -> None:
        self.images.clear()


class _Mp4Sink:
    """Frames piped to ffmpeg (the one matplotlib's FFMpegWriter would run, from
    ``rcParams["animation.ffmpeg_path"]``) as raw RGB; H.264 in yuv420p, which plays everywhere
    (it needs even sizes: an odd last row or column is dropped)."""

    def __init__(self, path: Path, fps: float):
        self.path, self.fps, self.process = path, fps, None

    def _start(self, width: int, height: int) -> None:
        import subprocess

        import matplotlib

        command = [matplotlib.rcParams["animation.ffmpeg_path"], "-y", "-loglevel", "error", "-f", "rawvideo",
                   "-pix_fmt", "rgb24", "-s", f"{width}x{height}", "-r", f"{self.fps:g}", "-i", "-",
                   "-c:v", "libx264", "-pix_fmt", "yuv420p", "-f", "mp4", str(self.path)]
        self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stderr=subprocess.PIPE)

    def add(self, frame: np.ndarray) -> None:
        frame = frame[: frame.shape[0] // 2 * 2, : frame.shape[1] // 2 * 2]
        if self.process is None:
            self._start(frame.shape[1], frame.shape[0])
        try:
            self.process.stdin.write(np.ascontiguousarray(frame).tobytes())
        except BrokenPipeError:
            self.finish()  # raises with ffmpeg's message
            raise

    def finish(self) -> None:
        if not self.process.stdin.closed:
            self.process.stdin.close()
        error = self.process.stderr.read().decode(errors="replace").strip()
        if self.process.wait() != 0:
            raise OSError(f"ffmpeg failed: {error.splitlines()[-1] if error else 'no message'}")

    def abort(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.kill()
            self.process.wait()


class _Animation:
    """The animation's figure, what moves in it, and ``update(i)``, which sets frame i.

    Attributes: ``fig``; ``moving``, the artists drawn each frame; ``side``, the side view,
    whose x window (``windows[i]``) follows the body in steps."""

    def __init__(self, task, traj: _Traj, n_frames: int, *, width: float, dpi: int):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure

        scene = _scene(task, traj)
        body = self.body = scene.body
        self.traj = traj
        cmap = _cmap()
        norm = Normalize(float(traj.s[0]), float(max(traj.s[-1], traj.s[0] + 1e-12)))
        self.frame_idx = _instants(traj.s, n_frames)
        self.n_frames = n_frames

        ar_top = (scene.ylim[1] - scene.ylim[0]) / (scene.xlim[1] - scene.xlim[0])
        h_top = float(np.clip(0.9 * width * ar_top, 2.4, 5.0))
        h_low = 3.0
        height = h_top + h_low + 0.6
        # Even pixel sizes (video encoders need them).
        width = 2 * round(width * dpi / 2) / dpi
        height = 2 * round(height * dpi / 2) / dpi
        fig = self.fig = Figure(figsize=(width, height), dpi=dpi, layout="constrained")
        FigureCanvasAgg(fig)
        grid = fig.add_gridspec(2, 2, height_ratios=[h_top, h_low], width_ratios=[1.45, 1])
        ax_top = fig.add_subplot(grid[0, :])
        ax_side = self.side = fig.add_subplot(grid[1, 0])
        ax_obj = fig.add_subplot(grid[1, 1])
        fig.suptitle(_title(scene, _chars(width, 9.5)), fontsize=9.5)

        # -- static parts
        _draw_frame(ax_top, scene, TOP, top=True)
        ax_top.set_title("seen from above", fontsize=9, loc="left")
        keep = self.keep = _decimate(traj.s, _trace_step(traj, (scene.xlim[1] - scene.xlim[0]) / 1500, 30000))
        plane = traj.contact[keep]
        ax_top.plot(*plane.T, color="0.5", lw=0.4, alpha=0.25, zorder=3)  # the whole plan, faint
        for pose, colour, ls in ((scene.start_pose or (traj.R[0], traj.t[0]), _START, "-"),
                                 (scene.goal_pose or (traj.R[-1], traj.t[-1]), _GOAL, (0, (4, 2)))):
            outline = body.silhouette(*pose, TOP)
            ax_top.plot(*np.vstack([outline, outline[:1]]).T, color=colour, lw=1.5, ls=ls, zorder=4, alpha=0.9)
        goal_point = task.goal_pose[1] if task is not None else traj.contact[-1]
        goal_star, = ax_top.plot(*goal_point, marker="*", color=_GOAL, ms=9, mec="white", mew=0.8, zorder=8)
        self.progress_text = ax_top.text(1.0, 1.012, f"rolled {traj.rolled_length:.3g} m of "
                                                     f"{traj.rolled_length:.3g} m", transform=ax_top.transAxes,
                                         ha="right", va="bottom", fontsize=9)

        section_y = float(np.mean(traj.contact[:, 1]))
        _draw_frame(ax_side, scene, SIDE, top=False, section_y=section_y)
        ax_side.set_title("side view", fontsize=9, loc="left")

        q, normals = traj.body_contacts()
        keep_obj = self.keep_obj = _decimate(traj.s, _trace_step(traj, body.size / 300, 40000))
        view, vtitle, h, w, inverted = _object_views(normals[keep_obj])[0]
        self.object_view, self.h, self.w = view, h, w
        _draw_object_view(ax_obj, body, view, h, w, inverted)
        ax_obj.set_title(f"contact on the object, {vtitle}", fontsize=9, loc="left")
        obj_pts = q[keep_obj][:, [h, w]] * 100
        facing = normals[keep_obj] @ view.camera > 0.0
        self.q, self.normals = q, normals

        # Layout once, with the side view's window (the width its box allows at equal aspect),
        # then frozen: constrained layout would move the axes between frames.
        fig.canvas.draw()
        box = ax_side.get_position(original=True)
        fig_w, fig_h = fig.get_size_inches()
        zspan = scene.zlim[1] - scene.zlim[0]
        full = scene.xlim
        span = min(zspan * (box.width * fig_w) / (box.height * fig_h), full[1] - full[0])
        self.windows = self._windows(full, span)
        ax_side.set_xlim(*self.windows[0])
        fig.canvas.draw()
        fig.set_layout_engine("none")

        # -- moving parts
        self.plane_trace = _Trace(ax_top, plane, traj.s[keep], norm, cmap, bins=32, lw=0.8, zorder=5)
        self.recent_top, = ax_top.plot([], [], color="#ff7f0e", lw=1.6, zorder=7, solid_capstyle="round")
        ax_top.set_autoscale_on(False)
        ax_side.set_autoscale_on(False)
        self.body_top = _BodySprite(ax_top, body, TOP, zorder=6)
        self.contact_dot, = ax_top.plot([], [], "o", color="k", ms=3.5, zorder=9)
        self.body_side = _BodySprite(ax_side, body, SIDE, zorder=6)
        self.back_trace = _Trace(ax_obj, obj_pts, traj.s[keep_obj], norm, cmap, bins=24, visible=~facing, lw=0.5,
                                 alpha=0.2, zorder=3)
        self.front_trace = _Trace(ax_obj, obj_pts, traj.s[keep_obj], norm, cmap, bins=32, visible=facing, lw=1.0,
                                  zorder=4)
        self.recent_obj, = ax_obj.plot([], [], color="#ff7f0e", lw=1.6, zorder=5, solid_capstyle="round")
        self.obj_dot, = ax_obj.plot([], [], "o", color="k", ms=4, zorder=6)
        self.moving = ([self.progress_text, self.recent_top, self.contact_dot, goal_star, self.recent_obj,
                        self.obj_dot] + self.body_top.artists + self.body_side.artists
                       + self.plane_trace.lines + self.front_trace.lines + self.back_trace.lines)

    def _windows(self, full, span: float) -> list[tuple[float, float]]:
        """The side view's x window at each frame: it moves (re-centred on the body) only when
        the body comes near its edges."""
        windows, current = [], None
        for k in self.frame_idx:
            x = float(self.traj.t[k, 0])
            if current is None or not (current[0] + 0.2 * span <= x <= current[1] - 0.2 * span):
                lo = min(max(x - span / 2, full[0]), full[1] - span)
                current = (lo, lo + span)
            windows.append(current)
        return windows

    def completed(self) -> set:
        """The trace lines complete at the frame last set by :meth:`update`."""
        return set(self.plane_trace.completed(self._plane_count)
                   + self.front_trace.completed(self._object_count) + self.back_trace.completed(self._object_count))

    def update(self, i: int) -> None:
        traj = self.traj
        k = int(self.frame_idx[i])
        prev = int(self.frame_idx[i - 1]) if i > 0 else 0
        R, t = traj.R[k], traj.t[k]
        self._plane_count = int(np.searchsorted(self.keep, k, side="right"))
        self.plane_trace.show(self._plane_count)
        recent = traj.contact[prev:k + 1]
        self.recent_top.set_data(recent[:, 0], recent[:, 1])
        self.contact_dot.set_data([traj.contact[k, 0]], [traj.contact[k, 1]])
        self.body_top.set_pose(R, t)
        self.body_side.set_pose(R, t)
        count = self._object_count = int(np.searchsorted(self.keep_obj, k, side="right"))
        self.front_trace.show(count)
        self.back_trace.show(count)
        camera, h, w = self.object_view.camera, self.h, self.w
        seen = self.normals[prev:k + 1] @ camera > 0.0
        recent_q = self.q[prev:k + 1][:, [h, w]] * 100
        recent_q[~seen] = np.nan
        self.recent_obj.set_data(recent_q[:, 0], recent_q[:, 1])
        if self.normals[k] @ camera > 0.0:
            self.obj_dot.set_data([self.q[k, h] * 100], [self.q[k, w] * 100])
        else:
            self.obj_dot.set_data([], [])
        self.progress_text.set_text(f"rolled {float(traj.s[k] - traj.s[0]):.3g} m of {traj.rolled_length:.3g} m"
                                    f"  ·  frame {i + 1}/{self.n_frames}")
