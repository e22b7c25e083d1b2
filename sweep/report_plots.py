"""The report's figures (PNG, Agg): median and quartiles over trials against episodes, in
the paper's layout, and the sweep's heat maps."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# tab10 first (every figure with up to 10 lines keeps its colours), then tab20's light
# shades, so that figures with more lines do not repeat a colour
COLORS = list(plt.get_cmap("tab10").colors) + list(plt.get_cmap("tab20").colors[1::2])
# Legend labels longer than this (characters, at fontsize 6.5) are wider than one of two
# side-by-side panels, so curves_figure stacks the panels instead.
LONG_LABEL = 95


def band(ax, episodes, agg, label, style="-", color=None):
    """Median line and the 25-75 % band."""
    line = ax.plot(episodes, agg["median"], style, label=label, color=color, lw=1.6)[0]
    ax.fill_between(episodes, agg["q25"], agg["q75"], color=line.get_color(), alpha=0.18)


def _colour(label: str, palette: dict) -> str:
    """One colour per line name (the text before ':'), shared by its "best so far" twin."""
    key = label.split(":")[0].replace(" best so far", "")
    return palette.setdefault(key, COLORS[len(palette) % len(COLORS)])


def curves_figure(panels: list[dict], title: str):
    """``panels``: ``{"ylabel", "lines": [(episodes, agg, label, style)], "log": bool,
    "xlog": bool}``; one axes each, side by side (stacked when a legend label is too
    long for half the width), the legends below the axes."""
    panels = [p for p in panels if p["lines"]]
    n = len(panels)
    n_lines = max(len(p["lines"]) for p in panels)
    longest = max(len(label) for p in panels for _, _, label, _ in p["lines"])
    if n > 1 and longest > LONG_LABEL:
        # side by side, long legends run into each other: stack the panels, full width each
        fig, axes = plt.subplots(n, 1, figsize=(11.0, n * (4.0 + 0.2 * n_lines)), squeeze=False)
        axes = axes.T
    else:
        fig, axes = plt.subplots(1, n, figsize=(6.2 * n, 4.4 + 0.28 * n_lines), squeeze=False)
    palette: dict = {}
    for ax, panel in zip(axes[0], panels, strict=True):
        for episodes, agg, label, style in panel["lines"]:
            band(ax, episodes, agg, label, style, _colour(label, palette))
        ax.set(xlabel="episodes", ylabel=panel["ylabel"])
        if panel.get("log") and all(np.all(a["q25"] > 0) for _, a, _, _ in panel["lines"]):
            ax.set_yscale("log")
        if panel.get("xlog"):
            ax.set_xscale("symlog", linthresh=100)
            ax.set_xlim(left=0)
        if panel.get("fraction"):
            ax.set_ylim(-0.03, 1.03)
        for y, text in panel.get("hlines", []):
            ax.axhline(y, color="gray", ls=":", lw=1)
            ax.annotate(text, (ax.get_xlim()[1], y), ha="right", va="bottom", fontsize=7)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def heatmaps(
    panels: dict, row_values, col_values, row_name, col_name, title, unit="", panel_name="N"
):
    """``panels``: ``{(panel_row, panel_col): 2-d array (rows x cols)}``, NaN = not run;
    a panel is titled "panel_row, panel_name = panel_col"."""
    prow = sorted({k[0] for k in panels})
    pcol = sorted({k[1] for k in panels}, key=float)
    values = np.concatenate([np.ravel(v) for v in panels.values()])
    finite = values[np.isfinite(values)]
    vmin, vmax = (finite.min(), finite.max()) if finite.size else (0, 1)
    fig, axes = plt.subplots(
        len(prow),
        len(pcol),
        figsize=(3.3 * len(pcol) + 1, 2.9 * len(prow) + 0.5),
        squeeze=False,
        layout="constrained",
    )
    image = None
    for i, r in enumerate(prow):
        for j, c in enumerate(pcol):
            ax = axes[i][j]
            grid = panels.get((r, c))
            if grid is None:
                ax.set_axis_off()
                continue
            image = ax.imshow(grid, cmap="viridis_r", vmin=vmin, vmax=vmax, aspect="auto")
            for (a, b), v in np.ndenumerate(grid):
                text = "-" if not np.isfinite(v) else f"{v:.3g}"
                dark = np.isfinite(v) and (v - vmin) > 0.5 * (vmax - vmin)  # viridis_r: dark
                colour = "white" if dark else "black"
                ax.text(b, a, text, ha="center", va="center", fontsize=8, color=colour)
            ax.set_xticks(range(len(col_values)), [f"{x:g}" for x in col_values])
            ax.set_yticks(range(len(row_values)), [f"{x:g}" for x in row_values])
            ax.set_xlabel(col_name, fontsize=8)
            ax.set_ylabel(row_name, fontsize=8)
            ax.set_title(f"{r}, {panel_name} = {c}", fontsize=9)
    if image is not None:
        fig.colorbar(image, ax=axes.ravel().tolist(), shrink=0.8, label=unit)
    fig.suptitle(title, fontsize=10)
    return fig


def counts_by_push(sides: dict, others, title: str, n_of: int = 16):
    """Counted pushes (of ``n_of``) against the push size: ``sides`` ``{label: [(size,
    per-trial counts)]}``, each drawn as its trials (dots) and their medians (a line);
    ``others`` ``[(size, median)]``, every other line's median, in grey. Trials are drawn
    as crosses beside their median, each side shifted a little so that they do not hide
    one another."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    if others:
        xs, ys = zip(*others, strict=True)
        ax.plot(xs, ys, "o", color="0.75", ms=4, label="other contextual lines (median)")
    for k, (label, points) in enumerate(sides.items()):
        colour = COLORS[k % len(COLORS)]
        shift = 0.3 * (k - (len(sides) - 1) / 2)  # side by side, not on top of each other
        for size, counts in points:
            ax.plot([size + shift] * len(counts), counts, "x", color=colour, alpha=0.7, ms=5)
        sizes = [size for size, _ in points]
        ax.plot(sizes, [np.median(c) for _, c in points], "-o", color=colour, label=label)
    ax.axhline(0.9 * n_of, color="gray", ls=":", lw=1, label=f"90 % of {n_of}")
    ax.set_xticks(sorted({size for points in sides.values() for size, _ in points}))
    ax.set(xlabel="push size [N s]", ylabel=f"pushes counted (of {n_of})", ylim=(-0.5, n_of + 0.5))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def save(fig, path) -> None:
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
