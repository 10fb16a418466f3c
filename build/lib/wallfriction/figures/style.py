"""One look for every figure: a colour per mu_pw, a marker per (M~, V~) group, headless output
with fixed metadata (byte-stable PNG, PDF without a creation date)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MU_COLOURS = {0.05: "#1b9e77", 0.1: "#d95f02", 0.2: "#7570b3", 0.3: "#e7298a"}
_EXTRA = ["#66a61e", "#e6ab02", "#a6761d", "#666666"]
GROUP_MARKERS = {(0.2, 0.1): "o", (0.2, 1.0): "s", (0.2, 10.0): "^", (2.0, 1.0): "D"}


def colour(mu_pw: float) -> str:
    key = round(float(mu_pw), 6)
    if key in MU_COLOURS:
        return MU_COLOURS[key]
    return _EXTRA[int(key * 1000) % len(_EXTRA)]


def marker(M: float, V: float) -> str:
    return GROUP_MARKERS.get((round(float(M), 6), round(float(V), 6)), "v")


def mu_label(mu_pw: float) -> str:
    return rf"$\mu_{{pw}}={float(mu_pw):g}$"


def group_label(M: float, V: float) -> str:
    return rf"$\tilde M={float(M):g}$, $\tilde V={float(V):g}$"


def figure(ncols: int, width: float = 3.4, height: float = 3.0):
    plt.rcParams.update({"font.size": 8, "axes.labelsize": 9, "legend.fontsize": 7,
                         "svg.hashsalt": "wallfriction"})
    return plt.subplots(1, ncols, figsize=(width * ncols, height), constrained_layout=True)


def save(fig, path_pdf: str) -> None:
    """Write PDF and PNG next to each other with fixed metadata."""
    fig.savefig(path_pdf, metadata={"CreationDate": None, "Producer": None, "Creator": None})
    fig.savefig(str(path_pdf)[:-4] + ".png", dpi=150, metadata={"Software": None})
    plt.close(fig)
