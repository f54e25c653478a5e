"""Rendering ``Picture`` data with matplotlib (Agg): deterministic PNG, SVG and GIF bytes.

Fixed figure size, dpi, fonts and hash salt, and no dates or software names in the metadata,
so two runs on the same input write identical files. Output goes through a temporary file in
the target folder and is renamed into place, so a failed run leaves no half-written file.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, Polygon as PolygonPatch  # noqa: E402

from lts2smv.errors import InputError  # noqa: E402
from lts2smv.pictures.picture import Picture, grid_shape  # noqa: E402
from lts2smv.outputs import atomic_save  # noqa: E402

DPI = 100
FORMATS = ("png", "svg")
# One colour per robot (colour-blind-safe Okabe-Ito order), cycled beyond eight robots.
COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")
STYLE = {
    "font.family": "DejaVu Sans",
    "font.size": 9,
    "axes.titlesize": 9,
    "svg.hashsalt": "lts2smv",
    "svg.fonttype": "path",
    "path.simplify": False,
    "hatch.linewidth": 0.8,
    "hatch.color": "#555555",
    "figure.dpi": DPI,
    "savefig.dpi": DPI,
    "savefig.facecolor": "white",
    "text.hinting": "default",
    "text.antialiased": True,
}
METADATA = {
    "png": {"Software": None},
    "svg": {"Creator": None, "Date": None, "Format": None, "Type": None},
    "gif": {},
}


def colour(i: int) -> str:
    return COLOURS[i % len(COLOURS)]


def _xy(p) -> tuple[float, float]:
    return float(p.x), float(p.y)


def _extent(pic: Picture) -> float:
    xs = [float(p.x) for p in pic.polygon]
    ys = [float(p.y) for p in pic.polygon]
    return max(max(xs) - min(xs), max(ys) - min(ys)) or 1.0


def _outward(pic: Picture, i: int) -> tuple[float, float]:
    """Unit vector at vertex i pointing out of the (clockwise) polygon: the edges' outer normals."""
    n = len(pic.polygon)
    a, v, b = (_xy(pic.polygon[j % n]) for j in (i - 1, i, i + 1))
    normals = []
    for (x0, y0), (x1, y1) in ((a, v), (v, b)):
        dx, dy = x1 - x0, y1 - y0
        length = math.hypot(dx, dy) or 1.0
        normals.append((-dy / length, dx / length))  # left of a clockwise edge is outside
    nx, ny = normals[0][0] + normals[1][0], normals[0][1] + normals[1][1]
    length = math.hypot(nx, ny)
    if length < 1e-9:
        return normals[0]
    return nx / length, ny / length


def draw_frame(ax, pic: Picture, small: bool = False) -> None:
    """Draw one frame onto ``ax``: regions, boundary and ticks, vertices, orientation, robots, motion."""
    size = _extent(pic)
    fs = 7 if small else 9
    poly = [_xy(p) for p in pic.polygon]
    _draw_regions(ax, pic, poly)
    _draw_ticks(ax, pic, 0.018 * size)
    _draw_vertices(ax, pic, poly, size, fs, small)
    _draw_orientation(ax, poly, size)
    _draw_robots(ax, pic, size, fs, small)
    if pic.motion is not None:
        _draw_motion(ax, pic, size)
    xs, ys = [p[0] for p in poly], [p[1] for p in poly]
    pad = 0.1 * size
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(min(ys) - pad, max(ys) + pad)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(pic.title, fontsize=fs)


def _draw_regions(ax, pic: Picture, poly) -> None:
    """The polygon's interior, each robot's visibility polygon, the hatched uncovered parts, the boundary."""
    ax.add_patch(PolygonPatch(poly, closed=True, facecolor="#f4f4f4", edgecolor="none", zorder=0))
    for i, vis in enumerate(pic.visibility):
        if len(vis) >= 3:
            ax.add_patch(PolygonPatch([_xy(p) for p in vis], closed=True, facecolor=colour(i), alpha=0.18, edgecolor="none", zorder=1))
    for ring in pic.uncovered:
        ax.add_patch(PolygonPatch(list(ring), closed=True, facecolor="white", edgecolor="#C00000", hatch="///", linewidth=0.8, zorder=2))
    ax.add_patch(PolygonPatch(poly, closed=True, facecolor="none", edgecolor="black", linewidth=1.4, zorder=3))


def _draw_ticks(ax, pic: Picture, tick: float) -> None:
    """Event ticks: short strokes across the boundary."""
    n = len(pic.polygon)
    for t in pic.ticks:
        (x0, y0), (x1, y1) = _xy(pic.polygon[t.edge]), _xy(pic.polygon[(t.edge + 1) % n])
        dx, dy = x1 - x0, y1 - y0
        length = math.hypot(dx, dy) or 1.0
        nx, ny = -dy / length * tick, dx / length * tick
        x, y = _xy(t.point)
        ax.plot([x - nx, x + nx], [y - ny, y + ny], color="#333333", linewidth=1.0, solid_capstyle="butt", zorder=4)


def _draw_vertices(ax, pic: Picture, poly, size: float, fs: int, small: bool) -> None:
    """Vertices, numbered; p1 bold, reflex vertices as open red squares."""
    for i, (x, y) in enumerate(poly):
        ox, oy = _outward(pic, i)
        ax.text(x + ox * 0.05 * size, y + oy * 0.05 * size, f"p{i + 1}", ha="center", va="center", fontsize=fs,
                fontweight="bold" if i == 0 else "normal", zorder=6)
    ax.plot([poly[0][0]], [poly[0][1]], marker="o", markersize=6 if not small else 4, color="black", zorder=5)
    if pic.reflex:
        ax.plot([poly[i][0] for i in pic.reflex], [poly[i][1] for i in pic.reflex], linestyle="none", marker="s",
                markersize=7 if not small else 5, markerfacecolor="none", markeredgecolor="#C00000", markeredgewidth=1.3, zorder=5)


def _draw_orientation(ax, poly, size: float) -> None:
    """The clockwise arrow along the first edge, just inside."""
    (x0, y0), (x1, y1) = poly[0], poly[1]
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy) or 1.0
    ix, iy = dy / length * 0.04 * size, -dx / length * 0.04 * size  # right of a clockwise edge is inside
    span = min(0.35, 0.12 * size / length)
    ax.add_patch(FancyArrowPatch((x0 + dx * 0.1 + ix, y0 + dy * 0.1 + iy), (x0 + dx * (0.1 + span) + ix, y0 + dy * (0.1 + span) + iy),
                                 arrowstyle="-|>", mutation_scale=10, color="#444444", linewidth=1.0, zorder=5))


def _draw_robots(ax, pic: Picture, size: float, fs: int, small: bool) -> None:
    """Windows, the visibility graph, then the robots with their names (the moving one outlined)."""
    for w in pic.windows:
        ax.plot([float(w.start.x), float(w.end.x)], [float(w.start.y), float(w.end.y)], color=colour(w.robot), linestyle="--", linewidth=1.1, zorder=7)
    for i, j in pic.see_edges:
        a, b = pic.robots[i].point, pic.robots[j].point
        ax.plot([float(a.x), float(b.x)], [float(a.y), float(b.y)], color="#222222", linewidth=0.9, linestyle=":", zorder=8)
    for i, r in enumerate(pic.robots):
        x, y = _xy(r.point)
        moving = pic.motion is not None and pic.motion.robot == i
        ax.plot([x], [y], marker="o", markersize=(10 if moving else 8) if not small else (8 if moving else 6), color=colour(i),
                markeredgecolor="black" if moving else "white", markeredgewidth=2.0 if moving else 1.0, zorder=10)
        ox, oy = _robot_offset(pic, i)
        ax.text(x + ox * 0.06 * size, y + oy * 0.06 * size, r.name, ha="center", va="center", fontsize=fs, color=colour(i),
                fontweight="bold", zorder=11)


def _draw_motion(ax, pic: Picture, size: float) -> None:
    """The arrow from the moving robot toward where it goes."""
    x, y = _xy(pic.robots[pic.motion.robot].point)
    tx, ty = _xy(pic.motion.toward)
    dx, dy = tx - x, ty - y
    length = math.hypot(dx, dy) or 1.0
    step = min(length, 0.14 * size)
    ax.add_patch(FancyArrowPatch((x, y), (x + dx / length * step, y + dy / length * step), arrowstyle="-|>", mutation_scale=14,
                                 color="black", linewidth=2.0, zorder=12))


def _robot_offset(pic: Picture, i: int) -> tuple[float, float]:
    """Outward normal of the robot's edge, so its name sits outside the polygon."""
    n = len(pic.polygon)
    e = pic.robots[i].edge
    (x0, y0), (x1, y1) = _xy(pic.polygon[e]), _xy(pic.polygon[(e + 1) % n])
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy) or 1.0
    return -dy / length, dx / length


def _legend(fig) -> None:
    fig.text(0.01, 5 / (fig.get_size_inches()[1] * DPI), "square: reflex vertex   tick: event point   dashed: window   dotted: robots see each other   hatched: uncovered",
             fontsize=6.5, color="#444444", ha="left", va="bottom")


def _atomic_save(path: Path, save) -> None:
    atomic_save(path, save)


def output_format(path: Path | str, allowed: Sequence[str] = FORMATS) -> str:
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in allowed:
        raise InputError(f"{path}: unknown picture format {'.' + suffix if suffix else '(no suffix)'}; use {' or '.join('.' + a for a in allowed)}")
    return suffix


def _check_size(size: tuple[int, int]) -> None:
    w, h = size
    if not (50 <= w <= 20000 and 50 <= h <= 20000):
        raise InputError(f"picture size {w}x{h} is out of range; use 50..20000 pixels per side")


def _figure(size: tuple[int, int]):
    _check_size(size)
    w, h = size
    return plt.figure(figsize=(w / DPI, h / DPI), dpi=DPI)


def _save(fig, path: Path, fmt: str) -> None:
    _atomic_save(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=DPI, metadata=METADATA[fmt]))


TITLE_PX = 46  # room above a frame for its two-line title
LEGEND_PX = 22  # room below everything for the legend line
HEADING_PX = 40  # room above a filmstrip or animation for its heading


def aspect(pic: Picture) -> float:
    """Height / width of the drawn area (polygon's bounding box plus the margin draw_frame adds)."""
    xs = [float(p.x) for p in pic.polygon]
    ys = [float(p.y) for p in pic.polygon]
    pad = 0.2 * _extent(pic)
    return (max(ys) - min(ys) + pad) / (max(xs) - min(xs) + pad)


def default_size(frames: Sequence[Picture], mode: str, columns: int = 4) -> tuple[int, int]:
    """The image size when --size is not given: fixed widths, heights from the polygon's shape."""
    a = aspect(frames[0])
    if mode == "frame":
        return 800, round(780 * a) + TITLE_PX + LEGEND_PX
    if mode == "gif":
        return 600, round(580 * a) + TITLE_PX + HEADING_PX + LEGEND_PX
    rows, cols = grid_shape(len(frames), columns)
    return cols * 400, rows * (round(390 * a) + TITLE_PX) + HEADING_PX + LEGEND_PX


def _axes(fig, size: tuple[int, int], left: float, bottom: float, width: float, height: float):
    """Axes for one frame in a pixel box (origin bottom left); the title goes in its top strip."""
    w, h = size
    inner = max(height - TITLE_PX, 10.0)
    return fig.add_axes((left / w + 0.005, bottom / h, width / w - 0.01, inner / h))


def render(pic: Picture, path: Path | str, size: tuple[int, int] | None = None) -> None:
    """Write one frame as PNG or SVG (by suffix) of exactly ``size`` pixels."""
    fmt = output_format(path)
    size = size or default_size([pic], "frame")
    with matplotlib.rc_context(STYLE):
        fig = _figure(size)
        try:
            draw_frame(_axes(fig, size, 0, LEGEND_PX, size[0], size[1] - LEGEND_PX), pic)
            _legend(fig)
            _save(fig, Path(path), fmt)
        finally:
            plt.close(fig)


def render_filmstrip(frames: Sequence[Picture], path: Path | str, title: str = "", size: tuple[int, int] | None = None, columns: int = 4) -> None:
    """A grid of frames, one per trace step, left to right, top to bottom."""
    fmt = output_format(path)
    rows, cols = grid_shape(len(frames), columns)
    size = size or default_size(frames, "film", columns)
    with matplotlib.rc_context(STYLE):
        fig = _figure(size)
        try:
            cell_w = size[0] / cols
            cell_h = (size[1] - HEADING_PX - LEGEND_PX) / rows
            for k, pic in enumerate(frames):
                r, c = divmod(k, cols)
                draw_frame(_axes(fig, size, c * cell_w, LEGEND_PX + (rows - 1 - r) * cell_h, cell_w, cell_h), pic, small=True)
            if title:
                fig.text(0.5, 1 - (HEADING_PX / 2) / size[1], title, ha="center", va="center", fontsize=11)
            _legend(fig)
            _save(fig, Path(path), fmt)
        finally:
            plt.close(fig)


def render_gif(frames: Sequence[Picture], path: Path | str, title: str = "", size: tuple[int, int] | None = None, seconds_per_frame: float = 1.0) -> None:
    """An animated GIF, one frame per trace step (matplotlib PillowWriter)."""
    from matplotlib.animation import PillowWriter

    output_format(path, ("gif",))
    size = size or default_size(frames, "gif")
    with matplotlib.rc_context(STYLE):
        fig = _figure(size)
        try:
            writer = PillowWriter(fps=1.0 / seconds_per_frame, metadata=METADATA["gif"])

            def save(tmp: str) -> None:
                with writer.saving(fig, tmp, DPI):
                    for pic in frames:
                        fig.clear()
                        draw_frame(_axes(fig, size, 0, LEGEND_PX, size[0], size[1] - LEGEND_PX - HEADING_PX), pic)
                        if title:
                            fig.text(0.5, 1 - (HEADING_PX / 2) / size[1], title, ha="center", va="center", fontsize=10)
                        _legend(fig)
                        writer.grab_frame()

            _atomic_save(Path(path), save)
        finally:
            plt.close(fig)
