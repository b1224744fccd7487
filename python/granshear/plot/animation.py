"""The flow in motion: an animation of frames of the sliding cell, with its sliding images.

matplotlib is imported inside the function, so granshear runs without it. A ``.gif`` is written
with Pillow (which matplotlib needs anyway); an ``.mp4`` needs ffmpeg on the PATH.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from .microstructure import sliding_images

__all__ = ["animate", "check_animation", "WRITERS"]

#: File suffix -> matplotlib's animation writer.
WRITERS = {".gif": "pillow", ".mp4": "ffmpeg"}


def check_animation(name: str, path: str | os.PathLike) -> Path:
    """Refuse an animation that could not be written (before a run, or before drawing), with a
    ParameterError naming ``name`` (the option as the user wrote it): a suffix without a
    writer, a folder that is not there or takes no files, no matplotlib, an ``.mp4`` without
    ffmpeg."""
    from ..checkpoint import check_writable
    from ..errors import ParameterError

    path = Path(path)
    if WRITERS.get(path.suffix.lower()) is None:
        raise ParameterError(f"{name} {os.fspath(path)}: an animation is written as one of "
                             f"{sorted(WRITERS)}")
    check_writable(name, path)
    try:
        from matplotlib import animation
    except ImportError as err:
        raise ParameterError(f'{name} {os.fspath(path)}: animations need matplotlib: '
                             'pip install "granshear[plot]"') from err
    if WRITERS[path.suffix.lower()] == "ffmpeg" and not animation.writers.is_available("ffmpeg"):
        raise ParameterError(f"{name} {os.fspath(path)}: {_NO_FFMPEG}")
    return path


_NO_FFMPEG = ("an .mp4 needs ffmpeg on the PATH (apt-get install ffmpeg, or conda install "
              "ffmpeg); write a .gif instead")


def _get(frame: Any, name: str, default: Any = None) -> Any:
    if isinstance(frame, dict):
        return frame.get(name, default)
    return getattr(frame, name, default)


def animate(frames: Iterable[Any], path: str | os.PathLike, *, L: float | None = None,
            diameters=None, shear_rate: float | None = None, fps: float = 10.0,
            margin: float = 0.3, dpi: float = 80.0, title: str | None = None,
            progress: bool | None = False) -> Path:
    """Write an animation of the sliding cell: the disks of the cell dark, their images in the
    cells around it pale (the row above slides right by the offset D, the one below left),
    the cell's border and those of its neighbours, and the strain gamma t of each frame.

    Parameters
    ----------
    frames : iterable
        Frames with ``positions`` (J, 2), ``offset`` and ``time``: ``Result.snapshots``, the
        frames of :func:`granshear.trajectory.read_gsd`, or dicts of your own.
    path : str or path-like
        ``.gif`` (Pillow) or ``.mp4`` (ffmpeg).
    L : float, optional
        Side of the cell, in d; by default that of the frames (``frames.L`` or each frame's
        ``L``).
    diameters : array_like (J,), optional
        Disk diameters in d; by default each frame's own, else 1.
    shear_rate : float, optional
        gamma, for the strain in the title (default: that of the frames, else 1).
    fps : float
        Frames per second of the animation, > 0.
    margin : float
        Width of the band of images shown around the cell, as a fraction of L, 0 <= margin <= 1.
    dpi : float
        Resolution of the frames, 10 <= dpi <= 1000.
    title : str, optional
        Shown above the strain.
    progress : bool, optional
        A tqdm bar of the frames drawn; ``None``: only when stderr is a terminal. Off by
        default.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    from matplotlib import animation
    from matplotlib.collections import EllipseCollection, LineCollection
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    from ..checks import array_option, bool_option, path_option, real_option
    from ..errors import ParameterError

    path = check_animation("path =", path_option("path", path))
    writer = WRITERS[path.suffix.lower()]
    fps = real_option("fps", fps, 0.0, lo_open=True)
    margin = real_option("margin", margin, 0.0, 1.0)
    # matplotlib's fonts fail at 1 or 2 dpi; a frame at 1000 dpi takes seconds to draw.
    dpi = real_option("dpi", dpi, 10.0, 1000.0)
    progress = bool_option("progress", progress, none="only when stderr is a terminal")
    if L is None:
        L = getattr(frames, "L", None)
    if shear_rate is None:
        shear_rate = getattr(frames, "shear_rate", None)
    frames = list(frames)
    if not frames:
        raise ParameterError("frames: no frames to animate")
    if L is None:
        L = _get(frames[0], "L")
    side = real_option("L", L, 0.0, lo_open=True, why=" (give the side of the cell, in d)")
    gamma = 1.0 if shear_rate is None else real_option("shear_rate", shear_rate, 0.0,
                                                       why=" (gamma)")
    if diameters is not None:
        diameters = array_option("diameters", diameters, shape=(None,), lo=0.0, hi=side,
                                 lo_open=True, why=" (disk diameters, in d, none wider than "
                                 "the cell)")
        for k, frame in enumerate(frames):
            pos = _get(frame, "positions")
            n = len(pos) if hasattr(pos, "__len__") else None
            if n != len(diameters):
                raise ParameterError(f"diameters has {len(diameters)} disks, frame {k} has "
                                     f"{'no' if n is None else n} positions")
    lo, hi = -margin * side, (1.0 + margin) * side

    fig = Figure(figsize=(5.0, 5.4))
    ax = fig.add_subplot()
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_aspect("equal")
    ax.set_xlabel("x / d")
    ax.set_ylabel("y / d")
    drawn: list[Any] = []  # the present frame's disks
    borders = LineCollection([], colors="0.4", linewidths=0.8, linestyles="dashed")
    ax.add_collection(borders)
    ax.add_patch(Rectangle((0.0, 0.0), side, side, fill=False, edgecolor="black",
                           linewidth=1.4))
    label = ax.set_title("")

    def draw(k: int):
        frame = frames[k]
        offset = float(_get(frame, "offset", 0.0))
        sizes = diameters if diameters is not None else _get(frame, "diameters")
        centres, d, own, _ = sliding_images(_get(frame, "positions"), side, offset, sizes, lo, hi)
        for old in drawn:
            old.remove()
        disks = EllipseCollection(
            widths=d, heights=d, angles=0.0, units="xy", offsets=centres,
            offset_transform=ax.transData, linewidths=0.2, edgecolors="0.2",
            facecolors=np.where(own[:, None], [0.20, 0.35, 0.65, 1.0], [0.72, 0.78, 0.88, 1.0]))
        ax.add_collection(disks)
        drawn[:] = [disks]
        # The borders of the rows of cells above and below, slid by +/- D.
        lines = []
        for m in (-1, 1):
            for n in range(-2, 3):
                x = n * side + (m * offset) % side
                y0, y1 = (side, hi) if m == 1 else (lo, 0.0)
                lines.append([(x, y0), (x, y1)])
        borders.set_segments(lines)
        time = float(_get(frame, "time", float("nan")))
        head = f"{title}\n" if title else ""
        label.set_text(f"{head}strain gamma t = {gamma * time:.2f}, D / L = {offset / side:.2f}")
        return disks, borders, label

    anim = animation.FuncAnimation(fig, draw, frames=len(frames), blit=False)
    if progress is None:
        progress = sys.stderr.isatty()
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(frames), unit="frame", desc=f"granshear animate {path.name}",
                   leave=False)
    try:
        # matplotlib's stubs say an int fps; its writers take a float (its default is one).
        anim.save(os.fspath(path), writer=writer, fps=fps, dpi=dpi,  # type: ignore[arg-type]
                  progress_callback=None if bar is None else lambda i, n: bar.update(1))
    finally:
        if bar is not None:
            bar.close()
    return path
