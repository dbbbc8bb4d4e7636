"""Animation of a results file (``flexsat animate RESULTS.h5 -o MOVIE.gif|.mp4``).

The deformed beams, rigid bodies and springs at the written steps, one frame each, drawn as the
``snapshots`` plot draws them (:mod:`flexsat.post.figure`: the same planes, observers, equal
scale and titles), with the initial shape of the beams in light grey and the time of the frame
in a corner. The axes keep the limits of the whole motion, so the frames line up. With a mode of
a modal analysis (``mode``) the frames are one period of that mode about the base state
(:mod:`flexsat.post.modes`), with its phase in the corner; they draw the beams only.

GIF through Pillow (matplotlib's PillowWriter; Pillow comes with matplotlib), MP4 through ffmpeg
when the suffix is ``.mp4``: the one on PATH, else the binary of imageio-ffmpeg (the ``movies``
extra), an error naming both when there is neither, :class:`EncoderError` when it fails. Figures
are made without pyplot.
"""

import logging
import shutil
import subprocess
from pathlib import Path

import numpy as np
from matplotlib import rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg

from ..errors import ModelError
from .bodies import body_series, series_arrays, spring_series
from .data import beam_series, fail, is_static, observer_field, steps
from .figure import bounds, finish_space, parse_plane, project, space_axes, title, view_text
from .magnify import magnified, rigid_motion
from .modes import describe, mode_cycle, mode_index
from .shapes import draw_rig, rig_lines

FORMATS = (".gif", ".mp4")
DEFAULT_FPS = 20
MAX_FRAMES = 300  # by default longer runs are subsampled evenly to this many frames
PERIOD_FRAMES = 36  # frames of one period of a mode (--mode), 10 degrees of phase apart
DPI_RANGE = (10.0, 1000.0)  # a frame of 1000 dpi is already tens of megapixels


class EncoderError(RuntimeError):
    """The movie encoder (ffmpeg) failed: its exit status and the last line it wrote on
    stderr."""


def frame_steps(n, every=None, max_frames=MAX_FRAMES):
    """Indices of the written steps drawn: every ``every``-th (default: all, or evenly spaced
    down to ``max_frames``); the last step is always drawn."""
    if every is None:
        every = max(1, int(np.ceil((n - 1) / max(1, max_frames - 1)))) if n > 1 else 1
    drawn = list(range(0, n, every))
    if drawn[-1] != n - 1:
        drawn.append(n - 1)
    return drawn


def _check_output(path):
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise ModelError("-o", f"{path}: unknown movie format {suffix or '(no suffix)'!r}; use "
                         f"{' or '.join(FORMATS)}")
    if suffix == ".mp4" and ffmpeg() is None:
        raise ModelError("-o", f"{path}: writing .mp4 needs ffmpeg, which is neither on PATH nor "
                         'installed with imageio-ffmpeg (pip install "flexsat[movies]", install '
                         "ffmpeg, or write a .gif)")
    return suffix


def ffmpeg():
    """The ffmpeg that encodes MP4: the one on PATH, else imageio-ffmpeg's binary (``pip install
    "flexsat[movies]"``, no system package needed); None without either."""
    on_path = shutil.which("ffmpeg")
    if on_path is not None:
        return on_path
    try:
        import imageio_ffmpeg
        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):  # not installed, or a platform without its binary
        return None


def _writer(suffix, fps):
    from matplotlib import animation

    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    return animation.FFMpegWriter(fps=fps, codec="h264", extra_args=["-pix_fmt", "yuv420p"])


def _written_steps(results, field, every, max_frames, motion=None):
    """The beams at the written steps (n, k, 3) each, the steps drawn, their labels, the
    initial shape, the title's subject and the bodies and springs, drawn as ``motion`` says
    (:mod:`.magnify`; None: as they are)."""
    beams = beam_series(results, field, "animate")
    rig = body_series(results, field, "animate"), spring_series(results, field, "animate")
    beams, *rig, _ = magnified(motion, results, beams, *rig)
    n = steps(results, *beams, *series_arrays(*rig))
    drawn = frame_steps(n, None if every is None else int(every), max_frames)
    t = results.time[:n]
    gaps = np.diff(t)[np.diff(t) > 0]
    decimals = int(np.clip(np.ceil(-np.log10(gaps.min()) - 1e-6), 0, 12)) if len(gaps) else 3
    symbol = "λ" if is_static(results) else "t"
    labels = [f"{symbol} = {t[k]:.{decimals}f}   step {k}/{n - 1}" for k in drawn]
    what = "deformed shape" + (f", {motion.text()}" if motion and motion.text() else "")
    return [b[:n] for b in beams], drawn, labels, [b[0] for b in beams], what, rig


def _mode_period(results, field, mode, every):
    """Mode ``mode`` over one period (as :func:`_written_steps`): PERIOD_FRAMES phases of
    base + a Re(φ e^{iθ}), the base state in grey."""
    index = mode_index(results, mode)
    if every is not None:
        fail(results, "--every", f"draws every n-th written step; with --mode the movie is one "
             f"period of the mode in {PERIOD_FRAMES} frames")
    base, beams, a, theta = mode_cycle(results, index, field, PERIOD_FRAMES)
    labels = [f"phase {np.degrees(th):5.1f}°" for th in theta]
    what = describe(results.modes, index) + (f", shape × {a:.3g}" if a else ", no translation")
    return beams, range(PERIOD_FRAMES), labels, base, what, ([], [])


def _move_rig(artists, rig, axes):
    """Put the bodies' and springs' artists (from :func:`draw_rig`) at one frame's lines."""
    (marks, spokes, frames, ties), (centres, arms, triads, lines) = artists, rig
    for artist, xy in zip(list(marks) + spokes + frames + ties,
                          [centres] * len(marks) + arms + triads + lines):
        if axes is None:
            artist.set_data_3d(*xy.T)
        else:
            artist.set_data(*xy.T)


def animate(results, output, plane="12", observer="inertial", fps=DEFAULT_FPS, every=None,
            dpi=100, max_frames=MAX_FRAMES, mode=None, magnify=None, relative_to=None):
    """Write the animation of ``results`` to ``output`` (.gif or .mp4); returns the number of
    frames. ``plane``: "12", "23", "13" or "3d"; ``observer``: "inertial" or "floating";
    ``every``: draw every n-th written step (default: all, at most ``max_frames``); ``mode``:
    instead of the written steps, mode ``mode`` of a modal analysis (from 1, as the modes plot
    numbers them) over one period, in PERIOD_FRAMES frames; ``magnify``, ``relative_to``: the
    deflection drawn F times from the structure's rigid fit or in a body's frame
    (:mod:`.magnify`)."""
    suffix = _check_output(output)
    if fps is None:
        fps = DEFAULT_FPS
    if not np.isfinite(fps) or fps <= 0:
        fail(results, "--fps", f"{fps!r} is not a positive number of frames per second")
    if every is not None and (not np.isfinite(every) or int(every) != every or every < 1):
        fail(results, "--every", f"{every!r} is not a positive whole number")
    if not (np.isfinite(dpi) and DPI_RANGE[0] <= dpi <= DPI_RANGE[1]):
        fail(results, "--dpi", f"{dpi!r} is not a resolution from {DPI_RANGE[0]:g} to "
             f"{DPI_RANGE[1]:g} dots per inch")
    axes = parse_plane(results, plane)
    field = observer_field(results, observer)
    if mode is not None and (magnify is not None or relative_to is not None):
        fail(results, "--magnify" if magnify is not None else "--relative-to", "draws the "
             "written steps; with --mode the movie draws the mode's own scaled shape")
    beams, drawn, labels, ghost, what, (bodies, springs) = (
        _written_steps(results, field, every, max_frames,
                       rigid_motion(results, field, "animate", magnify, relative_to))
        if mode is None else _mode_period(results, field, mode, every))
    shapes = [project(b, axes) for b in beams]  # (n, k, 2 or 3) each
    rigs = {k: rig_lines(bodies, springs, k, axes) for k in drawn} if bodies or springs else {}
    lo, hi = bounds(shapes + [x for rig in rigs.values() for lines in rig for x in lines])

    fig, ax = space_axes(axes, lo, hi)
    FigureCanvasAgg(fig)
    # the whole motion's extent, so that every frame has the same axes
    ax.plot(*np.array([lo, hi]).T, alpha=0.0)
    for g in ghost:
        ax.plot(*project(g, axes).T, color="0.75", lw=1.2, ls=(0, (4, 2)), zorder=1)
    lines = [ax.plot(*s[drawn[0]].T, color="tab:blue", lw=2.2, solid_capstyle="round",
                     zorder=2)[0] for s in shapes]
    moving = draw_rig(ax, *rigs[drawn[0]], 0.85) if rigs else ([], [], [], [])
    body = str(relative_to).strip() if mode is None and relative_to is not None else None
    finish_space(fig, ax, axes, lo, hi, title(results, f"{what}\n"
                                              + view_text(axes, observer, body)))
    if axes is None:  # 3d: the axes' corner may lie outside the cropped figure
        label = fig.text(0.01, 0.01, "", ha="left", va="bottom", fontsize="small",
                         family="monospace")
    else:
        label = ax.text(0.02, 0.97, "", transform=ax.transAxes, ha="left", va="top",
                        fontsize="small", family="monospace")
    fig.canvas.draw()  # fix the layout: the frames must not move from one to the next
    fig.set_layout_engine("none")
    if suffix == ".mp4":  # even pixel sizes for yuv420p
        w, h = np.ceil(fig.get_size_inches() * dpi / 2.0) * 2.0 / dpi
        fig.set_size_inches(w, h)
    ax.set_autoscale_on(False)

    writer = _writer(suffix, fps)
    log = logging.getLogger("matplotlib.animation")  # it logs ffmpeg's stderr: ours says it
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        # absolute: a name starting with '-' must not reach ffmpeg as an option
        # matplotlib's FFMpegWriter runs the ffmpeg that this rcParam names
        encoder = {"animation.ffmpeg_path": ffmpeg()} if suffix == ".mp4" else {}
        with rc_context(encoder), writer.saving(fig, str(Path(output).absolute()), dpi):
            for k, text in zip(drawn, labels):
                for line, s in zip(lines, shapes):
                    if axes is None:
                        line.set_data_3d(*s[k].T)
                    else:
                        line.set_data(*s[k].T)
                if rigs:
                    _move_rig(moving, rigs[k], axes)
                label.set_text(text)
                writer.grab_frame()
    except subprocess.CalledProcessError as exc:
        said = [line for line in (exc.stderr or "").splitlines() if line.strip()]
        raise EncoderError(f"ffmpeg failed (exit status {exc.returncode})"
                           + (f": {said[-1].strip()}" if said else "")) from None
    except OSError as exc:
        raise ModelError("-o", f"cannot write the movie {output}: {exc}") from None
    finally:
        log.setLevel(level)
    return len(drawn)
