"""The FMU's icon, drawn by the build (package.sh): a hysteresis loop M(H)
with a minor loop inside it, and below it the two operators of the FMU as
blocks, the compensator N^-1 (u_d -> v) feeding the actuator N (H -> M).

    python3 build_support/icon.py OUT_DIR

writes OUT_DIR/icon.svg and OUT_DIR/icon.png (200 x 200 pixels). The FMI 2.0
archive ships the PNG as model.png, the FMI 3.0 archive both as
terminalsAndIcons/icon.png and icon.svg. The loop is a picture of a
hysteresis loop (two shifted tanh branches), not a simulation: the icon must
read at 32 pixels, where a loop of the paper's material would be a thin
slanted line. The files are reproducible: no dates, fixed SVG ids.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch  # noqa: E402

BLUE = "#1f5fa8"
ORANGE = "#d2691e"
INK = "#222222"


def branch(h, coercive, width, sign):
    """One branch of the loop: the ascending (sign -1) or descending (+1)."""
    return np.tanh((h + sign * coercive) / width)


def draw(out: Path) -> None:
    plt.rcParams["svg.hashsalt"] = "JilesAtherton"
    plt.rcParams["svg.fonttype"] = "path"
    fig = plt.figure(figsize=(2.0, 2.0), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.axis("off")
    ax.add_patch(FancyBboxPatch((0.03, 0.03), 0.94, 0.94, boxstyle="round,pad=0,rounding_size=0.08",
                                facecolor="white", edgecolor=INK, linewidth=2.0))

    # The loop, in the upper part: axes, major loop, one minor loop.
    cx, cy, sx, sy = 0.5, 0.64, 0.36, 0.25
    ax.plot([cx - sx, cx + sx], [cy, cy], color="#888888", linewidth=1.0)
    ax.plot([cx, cx], [cy - sy, cy + sy], color="#888888", linewidth=1.0)
    h = np.linspace(-1.0, 1.0, 200)
    for sign in (-1, 1):
        m = 0.9 * branch(3 * h, 0.9, 1.0, sign)
        ax.plot(cx + sx * h, cy + sy * m, color=BLUE, linewidth=2.6, solid_capstyle="round")
    # A minor loop: a lens between two reversal points inside the major loop.
    t = np.linspace(-1.0, 1.0, 80)
    (h0, m0), (h1, m1) = (-0.05, -0.35), (0.45, 0.55)
    hm = h0 + (h1 - h0) * (t + 1) / 2
    mid = m0 + (m1 - m0) * (t + 1) / 2
    for bulge in (-0.13, 0.13):
        ax.plot(cx + sx * hm, cy + sy * (mid + bulge * (1 - t**2)), color=ORANGE, linewidth=1.8)
    ax.text(cx + sx + 0.005, cy - 0.055, "H", fontsize=9, color=INK, ha="right", va="center")
    ax.text(cx + 0.03, cy + sy - 0.01, "M", fontsize=9, color=INK, ha="left", va="center")

    # The operators: N^-1 feeds N.
    for x, label in ((0.1, r"$N^{-1}$"), (0.58, r"$N$")):
        ax.add_patch(FancyBboxPatch((x, 0.1), 0.32, 0.2, boxstyle="round,pad=0,rounding_size=0.04",
                                    facecolor="#e8eff8", edgecolor=BLUE, linewidth=1.6))
        ax.text(x + 0.16, 0.2, label, fontsize=13, color=INK, ha="center", va="center")
    ax.add_patch(FancyArrowPatch((0.42, 0.2), (0.58, 0.2), arrowstyle="-|>", mutation_scale=10,
                                 color=INK, linewidth=1.4))
    ax.text(0.5, 0.255, "v", fontsize=8, color=INK, ha="center", va="bottom")

    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "icon.svg", metadata={"Date": None, "Creator": None})
    fig.savefig(out / "icon.png", dpi=100, metadata={"Software": None})
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    draw(Path(sys.argv[1]))
