"""Learning-curve figures (PNG, Agg backend): one per sweep point and one per config."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _band(ax, episodes, series, label=None):
    line = ax.plot(episodes, series["median"], label=label)[0]
    ax.fill_between(episodes, series["q25"], series["q75"], color=line.get_color(), alpha=0.2)


def _axes(metric):
    n = 2 if metric else 1
    fig, axes = plt.subplots(1, n, figsize=(5.5 * n, 4), squeeze=False)
    return fig, axes[0]


def point_figure(agg: dict, title: str, metric: str | None = None):
    """Median cost (and metric) over trials with the 25-75% band, against episodes."""
    metric = metric if metric in agg else None
    fig, axes = _axes(metric)
    _band(axes[0], agg["episodes"], agg["cost"])
    axes[0].set(xlabel="episodes", ylabel="cost (median, 25-75%)", yscale="log", title=title)
    if metric:
        _band(axes[1], agg["episodes"], agg[metric])
        axes[1].set(xlabel="episodes", ylabel=f"{metric} (median, 25-75%)")
    fig.tight_layout()
    return fig


def comparison_figure(aggs: dict[str, dict], title: str, metric: str | None = None):
    """Every sweep point's median curve on shared axes (a figure of the paper)."""
    first = next(iter(aggs.values()))
    metric = metric if metric in first else None
    fig, axes = _axes(metric)
    for label, agg in aggs.items():
        _band(axes[0], agg["episodes"], agg["cost"], label)
        if metric:
            _band(axes[1], agg["episodes"], agg[metric], label)
    axes[0].set(xlabel="episodes", ylabel="cost (median, 25-75%)", yscale="log", title=title)
    if metric:
        axes[1].set(xlabel="episodes", ylabel=f"{metric} (median, 25-75%)")
        if np.all([np.all(np.asarray(a[metric]["median"]) > 0) for a in aggs.values()]):
            axes[1].set_yscale("log")
    axes[-1].legend(fontsize=8)
    fig.tight_layout()
    return fig
