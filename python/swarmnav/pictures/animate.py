"""Headless animation of a run: GIF (matplotlib + Pillow) or MP4 (ffmpeg), with a progress bar.

No display is needed: frames are drawn with matplotlib's Agg canvas and handed to Pillow or
to an ffmpeg pipe. Long runs are subsampled so that the animation lasts at most
``max_seconds`` (default 20 s) at ``fps`` frames per second; a 120 s run gives a GIF of a few
MB.

>>> import swarmnav, swarmnav.pictures.animate
>>> r = swarmnav.load_run("runs/paper-wall")
>>> swarmnav.pictures.animate.animate(r, "wall.gif", trail=5, vision=True, max_frames=20, progress=False)
PosixPath('wall.gif')
"""
from __future__ import annotations

import math
import os
import shutil
import subprocess
import tempfile
import typing
from pathlib import Path
from typing import Optional

import numpy as np

from . import plot as P
from .cost import check_sight

FORMATS = ("gif", "mp4")
FORCE_SCALE = 0.5  # arrow length in m = FORCE_SCALE * sqrt(|force| in m/s²)

FFMPEG_HINT = ("MP4 needs an ffmpeg binary: install Debian's `ffmpeg` (apt-get install ffmpeg) or "
               "`pip install imageio-ffmpeg`, or write a GIF (--format gif)")


class AnimationError(ValueError):
    """The animation cannot be made as asked (no ffmpeg for MP4, no introspection for forces...)."""


def ffmpeg_executable() -> Optional[str]:
    """Path of an ffmpeg binary: the one on PATH, else imageio-ffmpeg's, else None."""
    found = shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    try:
        exe = imageio_ffmpeg.get_ffmpeg_exe()
    except (RuntimeError, OSError):
        return None
    return exe if exe and os.path.exists(exe) else None


def format_for(path, fmt: Optional[str] = None) -> str:
    """The output format: ``fmt`` if given, else from the file suffix, else GIF."""
    if fmt:
        fmt = fmt.lower().lstrip(".")
        if fmt not in FORMATS:
            raise AnimationError(f"unknown animation format {fmt!r} (choose gif or mp4)")
        return fmt
    suffix = Path(path).suffix.lower().lstrip(".") if path is not None else ""
    return suffix if suffix in FORMATS else "gif"


def frame_plan(result, *, fps: float = 15.0, max_seconds: float = 20.0, speed: Optional[float] = None,
               max_frames: Optional[int] = None) -> tuple[np.ndarray, float]:
    """Which recorded frames to draw, and the playback speed (sim seconds per real second).

    By default the animation runs in real time when that lasts at most ``max_seconds``, faster
    otherwise; ``max_frames`` caps the frame count on top of that.
    """
    if fps <= 0:
        raise AnimationError(f"fps must be > 0 (got {fps:g})")
    times = np.asarray(result.times, float)
    total = float(times[-1] - times[0]) if len(times) > 1 else 0.0
    if speed is None:
        speed = max(1.0, total / max_seconds) if max_seconds > 0 else 1.0
    if speed <= 0:
        raise AnimationError(f"speed must be > 0 (got {speed:g})")
    count = max(1, int(math.floor(total / speed * fps)) + 1)
    if max_frames is not None:
        if max_frames < 1:
            raise AnimationError(f"max_frames must be >= 1 (got {max_frames})")
        if count > max_frames:
            count = max_frames
            speed = total / max(count - 1, 1) * fps if count > 1 else speed
    wanted = times[0] + np.arange(count) * (speed / fps)
    wanted = np.minimum(wanted, times[-1])
    frames = np.clip(np.searchsorted(times, wanted - 1e-9), 0, len(times) - 1)
    if frames[-1] != len(times) - 1:
        frames = np.append(frames, len(times) - 1)  # always end on the final state
    return frames, float(speed)


class _Scene:
    """The figure and the artists that change from frame to frame."""

    def __init__(self, result, *, trail: float, vision: bool, forces: bool, sight: bool, dpi: float,
                 width: float):
        plt = P._pyplot()
        from matplotlib.collections import EllipseCollection, LineCollection

        self.result = result
        self.trail = max(0.0, float(trail))
        self.show_sight = sight
        self.show_forces = forces
        n = result.positions.shape[1]
        self.colours = P.robot_colours(n)
        limits = P.scene_limits(result)
        aspect = (limits[0][1] - limits[0][0]) / (limits[1][1] - limits[1][0])
        height = min(max(width / aspect + 0.55, 3.0), width * 1.2)
        fig = plt.figure(figsize=(width, height), dpi=dpi, layout="constrained")
        ax = fig.add_subplot()
        self.fig, self.ax = fig, ax
        P.draw_obstacles(ax, result.scenario)
        P.draw_targets(ax, result.scenario)
        P._style_axes(ax, limits, labels=False)
        ax.tick_params(labelsize=7)
        radius = np.asarray(result.robots.radius, float)
        pos0 = result.positions[0]
        self.trails = LineCollection([], colors=self.colours, linewidths=1.2 if n <= 30 else 0.6, alpha=0.75,
                                     zorder=4)
        ax.add_collection(self.trails)
        self.sight = LineCollection([], colors=P.SIGHT_COLOUR, linewidths=0.7, alpha=0.5, zorder=5)
        ax.add_collection(self.sight)
        self.vision = None
        if vision:
            d = 2 * np.asarray(result.robots.vision_radius, float)
            self.vision = EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=pos0,
                                            offset_transform=ax.transData, facecolors="none",
                                            edgecolors=self.colours, linewidths=0.6, linestyles="--", alpha=0.55,
                                            zorder=5)
            ax.add_collection(self.vision)
        self.robots = P.draw_robots(ax, pos0, radius, self.colours, zorder=7, edge="0.1", linewidth=0.5)
        # Unicycle runs: each robot's heading, a black tick from its centre past its rim.
        self.headings = None
        self.heading_reach = 1.4 * radius
        if getattr(result, "headings", None) is not None:
            self.headings = LineCollection([], colors="black", linewidths=1.0, zorder=8)
            ax.add_collection(self.headings)
        self.arrows = None
        if forces:
            from .insight import contributions, term_colours, term_names

            self.contrib = contributions(result)  # F×N×T×2
            names = term_names(result)
            term_colour = term_colours(names)
            colours = [c for c in term_colour for _ in range(n)]
            zeros = np.zeros(len(names) * n)
            self.arrows = ax.quiver(np.tile(pos0[:, 0], len(names)), np.tile(pos0[:, 1], len(names)), zeros, zeros,
                                    color=colours, angles="xy", scale_units="xy", scale=1.0, width=0.0035, headwidth=3.5,
                                    headlength=4, headaxislength=3.5, zorder=8)
            from matplotlib.lines import Line2D

            handles = [Line2D([], [], color=c, linewidth=2, label=name) for name, c in zip(names, term_colour)]
            ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False,
                      title="force terms\n(length ∝ √|F|)", title_fontsize=7, borderaxespad=0.0)
        self.label = ax.set_title("", fontsize=9, loc="left")
        self.arrival_frame = np.where(result.arrival_step >= 0,
                                      P.frame_of_step_array(result, result.arrival_step), -1)
        self.frame_dt = float(result.times[-1] - result.times[0]) / max(len(result.times) - 1, 1)
        self.update(len(result.times) - 1, 99.9)  # the widest title, for the layout
        fig.canvas.draw()
        fig.set_layout_engine("none")  # freeze the layout: every frame has the same geometry
        # Robots smaller than a few pixels vanish: draw them at least 7 px across (5 px in
        # big swarms, where a bigger disk would hide the gaps between robots).
        px_per_m = ax.transData.transform((1.0, 0.0))[0] - ax.transData.transform((0.0, 0.0))[0]
        d = np.maximum(2 * radius, (7.0 if n <= 30 else 5.0) / max(px_per_m, 1e-9))
        self.robots.set_widths(d)
        self.robots.set_heights(d)
        self.heading_reach = 0.7 * d
        # Crop every frame to the drawn content (equal axes leave blank bands).
        box = fig.get_tightbbox(fig.canvas.get_renderer())
        h_px = int(round(fig.get_figheight() * fig.dpi))
        w_px = int(round(fig.get_figwidth() * fig.dpi))
        pad = 6
        self.crop = (max(0, int(h_px - box.y1 * fig.dpi) - pad), min(h_px, int(math.ceil(h_px - box.y0 * fig.dpi)) + pad),
                     max(0, int(box.x0 * fig.dpi) - pad), min(w_px, int(math.ceil(box.x1 * fig.dpi)) + pad))
        self.key_colours = ([tuple(c[:3]) for c in self.colours[:64]] +
                            [P.OBSTACLE_FACE, P.OBSTACLE_EDGE, P.SIGHT_COLOUR, "black"] +
                            list(P.group_colours(len(result.scenario.groups))))
        if forces:
            from .insight import term_colours, term_names

            self.key_colours += term_colours(term_names(result))

    def update(self, f: int, speed: float) -> None:
        r = self.result
        pos = r.positions
        n = pos.shape[1]
        p = pos[f]
        self.robots.set_offsets(p)
        if self.headings is not None:
            self.headings.set_segments(list(P.heading_segments(r, f, self.heading_reach)))
        if self.vision is not None:
            self.vision.set_offsets(p)
        if self.trail > 0:
            start = max(0, f - int(round(self.trail / max(self.frame_dt, 1e-12))))
            step = max(1, (f - start) // 200)  # at most ~200 points per trail
            idx = np.r_[np.arange(start, f, step), f]
            self.trails.set_segments([pos[idx, i] for i in range(n)])
        if self.show_sight:
            # A K×2×2 array is a sequence of K segments (matplotlib's stubs ask for a Sequence).
            self.sight.set_segments(typing.cast(typing.Any, P.sight_segments(p, r.sight_pairs(int(f)))))
        if self.arrows is not None:
            c = self.contrib[f]  # N×T×2
            mag = np.linalg.norm(c, axis=-1)
            scale = FORCE_SCALE * np.sqrt(mag) / np.maximum(mag, 1e-12)
            vec = (c * scale[..., None]).transpose(1, 0, 2).reshape(-1, 2)
            self.arrows.set_offsets(np.tile(p, (c.shape[1], 1)))
            self.arrows.set_UVC(vec[:, 0], vec[:, 1])
        arrived = int(((self.arrival_frame >= 0) & (self.arrival_frame <= f)).sum())
        speed_text = f" · ×{speed:.3g}" if abs(speed - 1.0) > 1e-6 else ""
        self.label.set_text(f"{r.scenario.name}   t = {r.times[f]:5.1f} s   arrived {arrived}/{n}{speed_text}")

    def rgb(self) -> np.ndarray:
        self.fig.canvas.draw()
        y0, y1, x0, x1 = self.crop
        return np.asarray(self.fig.canvas.buffer_rgba())[y0:y1, x0:x1, :3].copy()

    def close(self) -> None:
        P._pyplot().close(self.fig)


def animate(result, path, *, fps: float = 15.0, trail: float = 4.0, vision: bool = False,
            forces: bool = False, sight: bool = True, fmt: Optional[str] = None, speed: Optional[float] = None,
            max_seconds: float = 20.0, max_frames: Optional[int] = None, dpi: float = 90, width: float = 8.0,
            progress: Optional[bool] = None) -> Path:
    """Writes an animation of the run to ``path`` (GIF or MP4) and returns the path.

    ``trail``: seconds of path drawn behind each robot (0: none); ``vision``: vision circles;
    ``forces``: the weighted force terms as arrows (needs introspection); ``sight``: lines of
    sight; ``speed``: sim seconds per second of animation (default: real time, or faster to
    keep within ``max_seconds``); ``max_frames``: a cap on the frame count (default: none,
    180 for more than 50 robots); ``progress``: a tqdm bar (None: only on a terminal).
    """
    path = Path(path)
    kind = format_for(path, fmt)
    if forces and result.introspection is None:
        from .insight import NOT_RECORDED

        raise AnimationError(f"--forces needs the force terms, but {NOT_RECORDED}")
    ffmpeg = None
    if kind == "mp4":
        ffmpeg = ffmpeg_executable()
        if ffmpeg is None:
            raise AnimationError(FFMPEG_HINT)
    if max_frames is None and result.positions.shape[1] > 50:
        max_frames = 180  # every frame of a big swarm changes many pixels: keep the GIF at a few MB
    frames, speed = frame_plan(result, fps=fps, max_seconds=max_seconds, speed=speed, max_frames=max_frames)
    if sight:  # before the first frame: a huge vision radius would take hours, each frame in one go
        check_sight(result, [int(f) for f in frames], how_to_skip=P.NO_SIGHT, per_frame=True)
    from tqdm import tqdm

    scene = _Scene(result, trail=trail, vision=vision, forces=forces, sight=sight, dpi=dpi, width=width)
    bar = tqdm(total=len(frames), unit="frame", desc=f"animate {path.name}", leave=False,
               disable=None if progress is None else not progress)
    try:
        if kind == "gif":
            _write_gif(scene, frames, speed, fps, path, bar)
        else:
            assert ffmpeg is not None  # found above, or AnimationError was raised
            _write_mp4(scene, frames, speed, fps, path, bar, ffmpeg)
    finally:
        bar.close()
        scene.close()
    return path


def _pil_constants():
    from PIL import Image

    quantize = getattr(Image, "Quantize", Image)  # enums since Pillow 9.1, plain constants before
    dither = getattr(Image, "Dither", Image)
    return quantize.MEDIANCUT, dither.NONE


def gif_palette(first, key_colours, *, tints=(1.0, 0.7, 0.45, 0.22)):
    """One palette for the whole film, so nothing flickers and unchanged regions cost nothing.

    It holds every colour that is drawn (robots, obstacles, targets, force terms) with tints
    towards white for anti-aliased edges and translucent lines, a grey ramp, and what the
    first frame needs beyond that.
    """
    from matplotlib.colors import to_rgb
    from PIL import Image

    mediancut, no_dither = _pil_constants()
    entries = []
    for c in key_colours:
        rgb = np.asarray(to_rgb(c))
        for t in tints:
            entries.append(tuple(int(round(255 * v)) for v in t * rgb + (1 - t)))
    entries += [(g, g, g) for g in np.linspace(0, 255, 24).astype(int)]
    entries = list(dict.fromkeys(entries))[:200]
    rest = first.quantize(colors=256 - len(entries), method=mediancut, dither=no_dither)
    extra = rest.getpalette()[: 3 * (256 - len(entries))]
    flat = [v for e in entries for v in e] + extra
    flat += [255] * (768 - len(flat))
    pal = Image.new("P", (1, 1))
    pal.putpalette(flat[:768])
    return pal


def _write_gif(scene: _Scene, frames, speed, fps, path: Path, bar) -> None:
    from PIL import Image

    from ..atomic import atomic_open

    images = []
    palette = None
    _, no_dither = _pil_constants()
    for f in frames:
        scene.update(int(f), speed)
        img = Image.fromarray(scene.rgb())
        if palette is None:
            palette = gif_palette(img, scene.key_colours)
        images.append(img.quantize(palette=palette, dither=no_dither))
        bar.update(1)
    duration = max(20, int(round(1000.0 / fps / 10.0)) * 10)  # GIF delays are in 10 ms units
    durations = [duration] * len(images)
    durations[-1] = max(duration, 1500)  # hold the final state
    with atomic_open(path, "wb") as out:
        images[0].save(out, format="GIF", save_all=True, append_images=images[1:], duration=durations, loop=0,
                       optimize=False, disposal=1)


def _write_mp4(scene: _Scene, frames, speed, fps, path: Path, bar, ffmpeg: str) -> None:
    from ..atomic import OutputError

    first = None
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".mp4", dir=path.parent)
    os.close(fd)
    proc = None
    try:
        for f in frames:
            scene.update(int(f), speed)
            rgb = scene.rgb()
            if proc is None:
                first = rgb.shape
                cmd = [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
                       "-s", f"{rgb.shape[1]}x{rgb.shape[0]}", "-r", f"{fps:g}", "-i", "-",
                       "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white", "-c:v", "libx264",
                       "-pix_fmt", "yuv420p", "-crf", "23", "-movflags", "+faststart", "-f", "mp4", tmp]
                proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
            assert proc.stdin is not None and proc.stderr is not None  # both are pipes
            if rgb.shape != first:
                raise RuntimeError("animation frame size changed while recording")
            try:
                proc.stdin.write(np.ascontiguousarray(rgb).tobytes())
            except BrokenPipeError:
                break
            bar.update(1)
        # Hold the final state for a second.
        if proc is not None and proc.poll() is None:
            assert proc.stdin is not None
            for _ in range(int(round(fps))):
                try:
                    proc.stdin.write(np.ascontiguousarray(rgb).tobytes())
                except BrokenPipeError:
                    break
        if proc is not None:
            assert proc.stdin is not None and proc.stderr is not None
            proc.stdin.close()
            err = proc.stderr.read().decode(errors="replace").strip()
            if proc.wait() != 0:  # ffmpeg names the file it wrote: the temporary one, never shown
                last = err.splitlines()[-1].replace(tmp, str(path)) if err else "?"
                raise OutputError(f"cannot write {path}: ffmpeg failed: {last}")
        try:
            os.replace(tmp, path)
        except OSError as exc:  # its message would name the temporary file
            raise OutputError(exc.errno, f"cannot write {path}: {exc.strerror or exc}") from exc
    except BaseException:
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait()
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    finally:
        if proc is not None:
            for stream in (proc.stdin, proc.stderr):
                if stream and not stream.closed:
                    stream.close()
