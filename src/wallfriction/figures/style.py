"""One look for every figure: a colour per mu_pw, a marker per (M~, V~) group, headless output
with fixed metadata (byte-stable PNG, PDF without a creation date)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MU_COLOURS = {0.05: "#1b9e77", 0.1: "#d95f02", 0.2: "#7570b3", 0.3: "#e7298a"}
_EXTRA = ["#66a61e", "#e6ab02", "#a6761d", "#666666"]
# the paper's (figure 4's caption): squares V~ = 0.1, diamonds V~ = 1, downward triangles
# V~ = 10 (M~ = 0.2), circles M~ = 2, so that its "orange squares, diamonds, and triangles" read
# the same here
GROUP_MARKERS = {(0.2, 0.1): "s", (0.2, 1.0): "D", (0.2, 10.0): "v", (2.0, 1.0): "o"}


def colour(mu_pw: float) -> str:
    key = round(float(mu_pw), 6)
    if key in MU_COLOURS:
        return MU_COLOURS[key]
    return _EXTRA[int(key * 1000) % len(_EXTRA)]


def marker(M: float, V: float) -> str:
    return GROUP_MARKERS.get((round(float(M), 6), round(float(V), 6)), "^")


def mu_label(mu_pw: float) -> str:
    return rf"$\mu_{{pw}}={float(mu_pw):g}$"


def group_label(M: float, V: float) -> str:
    return rf"$\tilde M={float(M):g}$, $\tilde V={float(V):g}$"


# printed widths (inches) of one and two PRL columns, 8.6 cm and 17.8 cm
SINGLE = 8.6 / 2.54
DOUBLE = 17.8 / 2.54


def setup() -> None:
    plt.rcParams.update({"font.size": 7, "axes.labelsize": 7, "legend.fontsize": 6,
                         "xtick.labelsize": 6, "ytick.labelsize": 6, "axes.titlesize": 7,
                         "svg.hashsalt": "wallfriction"})


def figure(ncols: int, width: float = DOUBLE, height: float = 2.4):
    """``ncols`` panels side by side in a figure ``width`` wide (the whole figure's width)."""
    setup()
    return plt.subplots(1, ncols, figsize=(width, height), constrained_layout=True)


def save(fig, path_pdf, notes: str = ""):
    """Write PDF and PNG next to each other with fixed metadata (``notes``, what the shown
    runs' checks flagged, as the PDF's Subject and the PNG's Description); with no path, return
    the figure (for the layout test)."""
    if path_pdf is None:
        return fig
    fig.savefig(path_pdf, metadata={"CreationDate": None, "Producer": None, "Creator": None,
                                    "Subject": notes or None})
    fig.savefig(str(path_pdf)[:-4] + ".png", dpi=150, metadata={"Software": None,
                                                                 "Description": notes or None})
    plt.close(fig)
    return None


def drawn_texts(fig) -> list:
    """The texts a render of ``fig`` shows: visible and non-empty, and of an axes with its
    axis switched off only the title and the texts placed on it."""
    fig.canvas.draw()
    tick_labels, drawn_ticks = set(), []
    for ax in fig.findobj(matplotlib.axes.Axes):  # insets too (they are not in fig.axes)
        for axis in ax._axis_map.values():
            for tick in axis.majorTicks + axis.minorTicks:
                tick_labels.update((id(tick.label1), id(tick.label2)))
            if ax.axison and ax.get_visible():
                # the ticks inside the view limits: the others exist but are not drawn
                lo, hi = sorted(axis.get_view_interval())
                slack = 1e-9 * max(abs(lo), abs(hi), 1e-300)
                inside = [t for t in axis._update_ticks() if lo - slack <= t.get_loc() <= hi + slack]
                drawn_ticks += [lab for tick in inside for lab in (tick.label1, tick.label2)]
    out = []
    for t in [t for t in fig.findobj(matplotlib.text.Text) if id(t) not in tick_labels] + drawn_ticks:
        if not t.get_visible() or not t.get_text().strip() or t.get_alpha() == 0:
            continue
        ax = t.axes
        if ax is not None and not ax.get_visible():
            continue
        if ax is not None and not ax.axison and t not in (ax.title, ax._left_title, ax._right_title) \
                and t not in ax.texts:
            continue
        out.append(t)
    return out


def text_overlaps(fig, pad: float = 0.5) -> list[tuple[str, str]]:
    """Pairs of visible, non-empty texts of ``fig`` whose rendered boxes overlap by more than
    ``pad`` points each way: tick labels, axis labels, titles, legends, annotations."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    px = pad * fig.dpi / 72.0
    boxes = []
    for t in drawn_texts(fig):
        bb = t.get_window_extent(renderer)
        if bb.width <= 0 or bb.height <= 0:
            continue
        boxes.append((t.get_text(), bb))
    out = []
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            a, b = boxes[i][1], boxes[j][1]
            if (min(a.x1, b.x1) - max(a.x0, b.x0) > px) and (min(a.y1, b.y1) - max(a.y0, b.y0) > px):
                out.append((boxes[i][0], boxes[j][0]))
    return out


def outside_figure(fig) -> list[str]:
    """Visible texts that stick out of the figure (clipped when printed)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    W, H = fig.bbox.width, fig.bbox.height
    from mpl_toolkits.mplot3d.art3d import Text3D

    out = []
    for t in drawn_texts(fig):
        if isinstance(t, Text3D):  # placed after projection: its 2D extent is not where it shows
            continue
        bb = t.get_window_extent(renderer)
        if bb.x0 < -1 or bb.y0 < -1 or bb.x1 > W + 1 or bb.y1 > H + 1:
            out.append(t.get_text())
    return out


def _data_points(ax, renderer, step_px: float = 2.0):
    """Where ``ax`` draws data, in display pixels: every marker, and every line sampled every
    ``step_px`` along its segments (a curve crosses a label between its vertices too); only
    what lies inside the axes' own box."""
    import numpy as np

    pts = []
    for line in ax.get_lines():
        if not line.get_visible() or len(line.get_xydata()) == 0:
            continue
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), float))
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        if line.get_marker() not in (None, "None", "", " "):
            pts.append(xy)
        if line.get_linestyle() not in ("None", "", " ") and len(xy) > 1:
            for a, b in zip(xy[:-1], xy[1:], strict=True):
                n = max(2, int(np.hypot(*(b - a)) / step_px) + 1)
                pts.append(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a))
    for coll in ax.collections:
        if coll.get_visible() and hasattr(coll, "get_offsets") and len(coll.get_offsets()):
            xy = coll.get_offset_transform().transform(np.asarray(coll.get_offsets(), float))
            pts.append(xy[np.all(np.isfinite(xy), axis=1)])
    if not pts:
        return np.zeros((0, 2))
    xy = np.concatenate(pts)
    bb = ax.get_window_extent(renderer)
    inside = (xy[:, 0] >= bb.x0) & (xy[:, 0] <= bb.x1) & (xy[:, 1] >= bb.y0) & (xy[:, 1] <= bb.y1)
    return xy[inside]


def _legends(ax) -> list:
    """Every legend of ``ax``: ax.get_legend() is only the last one, and a figure with two
    (colours and markers) keeps the first as a plain artist."""
    found = [a for a in ax.get_children() if isinstance(a, matplotlib.legend.Legend)]
    return list({id(lg): lg for lg in found}.values())  # ax.legend_ may also be a child


def _legend_boxes(legend, renderer) -> list:
    """(name, display box) of a legend's texts and handles: what of it can hide data (a
    frameless legend's blank space between entries hides nothing)."""
    boxes = [(f"legend: {t.get_text()}", t.get_window_extent(renderer)) for t in legend.get_texts()]
    boxes += [(f"legend handle {k}", h.get_window_extent(renderer))
              for k, h in enumerate(legend.legend_handles) if h is not None]
    return boxes


def _points_in(xy, bb, px: float = 0.0) -> int:
    return int(((xy[:, 0] > bb.x0 + px) & (xy[:, 0] < bb.x1 - px)
                & (xy[:, 1] > bb.y0 + px) & (xy[:, 1] < bb.y1 - px)).sum())


LEGEND_PLACES = ("upper left", "center left", "lower left", "upper right", "center right",
                 "lower right", "upper center", "lower center")


def place_legend(ax, places=LEGEND_PLACES, **kwargs):
    """``ax.legend(**kwargs)`` at the first of ``places`` under whose texts and handles the
    fewest data points and curves lie (:func:`_data_points`, the measure of
    :func:`data_under_text`) and which overlaps none of the axes' other legends and insets
    (matplotlib's "best" sees neither). Draw the data, the insets and any earlier legend (kept
    with ``ax.add_artist``) first."""
    fig = ax.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    xy = _data_points(ax, renderer)
    taken = [lg.get_window_extent(renderer) for lg in _legends(ax)]
    taken += [child.get_window_extent(renderer) for child in ax.child_axes if child.get_visible()]
    scores = []
    for loc in places:
        legend = ax.legend(loc=loc, **kwargs)
        legend.draw(renderer)  # lays out its texts and handles (the saved figure is drawn anew)
        box = legend.get_window_extent(renderer)
        clash = any(box.overlaps(other) for other in taken)
        hidden = sum(_points_in(xy, bb) for _, bb in _legend_boxes(legend, renderer))
        scores.append((clash, hidden))
        legend.remove()
    best = places[min(range(len(places)), key=lambda k: scores[k])]  # ties: the first
    return ax.legend(loc=best, **kwargs)


def data_under_text(fig, pad: float = 0.5) -> list[tuple[str, int]]:
    """What hides data: (the text, legend or inset, the number of data points under it) for
    every legend, text, tick label drawn inside an axes, and inset axes of ``fig`` whose box
    holds points or curves of the axes it sits in (markers, and lines sampled along their
    length: :func:`_data_points`). A legend over real points, or a tick label a curve runs
    through, is found here; text against text is :func:`text_overlaps`."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    px = pad * fig.dpi / 72.0
    # the axes each tick label belongs to (a polar axes' tick labels have no .axes of their own)
    owner = {}
    for ax in fig.findobj(matplotlib.axes.Axes):
        for axis in ax._axis_map.values():
            for tick in axis.majorTicks + axis.minorTicks:
                owner[id(tick.label1)] = owner[id(tick.label2)] = ax
    drawn = drawn_texts(fig)
    out = []
    for ax in fig.findobj(matplotlib.axes.Axes):
        if not ax.get_visible() or ax.name == "3d":
            continue
        xy = _data_points(ax, renderer)
        if not len(xy):
            continue
        abb = ax.get_window_extent(renderer)
        covers = []
        # every legend of the axes: ax.get_legend() is only the last one, and a figure with
        # two (colours and markers) keeps the first as a plain artist
        for legend in (lg for lg in _legends(ax) if lg.get_visible()):
            covers += _legend_boxes(legend, renderer)
        # its texts and its insets' (their labels and tick labels) drawn inside the plot: polar
        # radial labels, an inset's axis label over the main curves
        owners = (ax, *ax.child_axes)
        titles = (ax.title, ax._left_title, ax._right_title)
        texts = [t for t in drawn if owner.get(id(t), t.axes) in owners and t not in titles]
        for t in texts:
            bb = t.get_window_extent(renderer)
            if bb.x0 >= abb.x0 and bb.x1 <= abb.x1 and bb.y0 >= abb.y0 and bb.y1 <= abb.y1:
                covers.append((t.get_text(), bb))
        covers += [(f"inset of {ax.get_title() or 'axes'}", child.get_window_extent(renderer))
                   for child in ax.child_axes if child.get_visible()]
        for name, bb in covers:
            if bb.width <= 0 or bb.height <= 0:
                continue
            n = _points_in(xy, bb, px)
            if n:
                out.append((name, n))
    return out


def unlabelled_axes(fig) -> list[str]:
    """Axes (insets too) with a labelled x or y axis but no tick label drawn on it: a log axis
    spanning less than a decade shows only unlabelled minor ticks, and a reader cannot read
    its values."""
    fig.canvas.draw()
    shown = {id(t) for t in drawn_texts(fig)}
    out = []
    for ax in fig.findobj(matplotlib.axes.Axes):
        if not ax.get_visible() or not ax.axison or ax.name != "rectilinear":
            continue
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            if not axis.label.get_text() or not axis.get_visible():
                continue
            labels = [t.label1 for t in axis.majorTicks + axis.minorTicks] + \
                     [t.label2 for t in axis.majorTicks + axis.minorTicks]
            if not any(id(lab) in shown for lab in labels):
                out.append(f"{axis.label.get_text()} ({name} axis of {ax.get_title() or 'an axes'})")
    return out
