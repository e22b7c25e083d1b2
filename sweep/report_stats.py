"""How sure a comparison of two lines is: I against M from their trials' final costs.

The report's margins (``(C_M - C_I) / |C_M|`` of the medians, ``sweep.report_5a.margin``)
come from a handful of trials, so the report says how far they could move:

- a percentile-bootstrap interval of the margin: both lines' trials resampled with
  replacement, each on its own (I's trial ``i`` and M's trial ``i`` share seeds, but the two
  learners go different ways from them, so the trials are not paired);
- a one-sided Mann-Whitney U test of "I's final costs are lower than M's" (rank-based: a
  fall costs 2000 (T-5)^2, so the costs are far from normal).

The bootstrap's generator has a fixed seed, so re-rendering gives the same text.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from sweep.report_lines import num, table

N_BOOT = 10_000
LEVEL = 0.9


@dataclass(frozen=True)
class Comparison:
    """I against M from their per-trial final costs (lower is better)."""

    n_i: int
    n_m: int
    median_i: float
    median_m: float
    margin: float  # (median_M - median_I) / |median_M|
    low: float  # the margin's bootstrap interval at ``level``
    high: float
    p: float  # one-sided Mann-Whitney U: I's costs lower than M's
    level: float = LEVEL

    def text(self) -> str:
        """``19.4 % (90 % interval [-5.1, 48.2] %, p = 0.17, 4 vs 4 trials)``."""
        return (
            f"{100 * self.margin:.1f} % ({100 * self.level:.0f} % interval "
            f"[{100 * self.low:.1f}, {100 * self.high:.1f}] %, p = {self.p:.2g}, "
            f"{self.n_i} vs {self.n_m} trials)"
        )


def _margin(med_i, med_m):
    return (med_m - med_i) / np.abs(med_m)


def compare(
    costs_i, costs_m, level: float = LEVEL, n_boot: int = N_BOOT, seed: int = 0
) -> Comparison | None:
    """Compare two lines' final costs; None if either has fewer than two finite trials
    (no interval or test means anything there)."""
    c_i = np.asarray(costs_i, dtype=float)
    c_m = np.asarray(costs_m, dtype=float)
    c_i, c_m = c_i[np.isfinite(c_i)], c_m[np.isfinite(c_m)]
    if c_i.size < 2 or c_m.size < 2:
        return None
    rng = np.random.default_rng(seed)
    boot_i = np.median(c_i[rng.integers(0, c_i.size, (n_boot, c_i.size))], axis=1)
    boot_m = np.median(c_m[rng.integers(0, c_m.size, (n_boot, c_m.size))], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):  # a resampled median of 0
        boot = _margin(boot_i, boot_m)
    boot = boot[np.isfinite(boot)]
    tail = 100 * (1 - level) / 2
    low, high = np.percentile(boot, [tail, 100 - tail]) if boot.size else (np.nan, np.nan)
    med_i, med_m = float(np.median(c_i)), float(np.median(c_m))
    p = stats.mannwhitneyu(c_i, c_m, alternative="less").pvalue
    return Comparison(
        c_i.size,
        c_m.size,
        med_i,
        med_m,
        float(_margin(med_i, med_m)),
        float(low),
        float(high),
        float(p),
        level,
    )


def how_sure_text(
    pairs: list, what: str = "final costs", note: str = "", first: str = "I", second: str = "M"
) -> str:
    """The report's table of ``(comparison, I line, M line)`` pairs (``sweep.report_lines.Line``,
    compared on ``per_trial``); ``note`` follows the test's description. ``first`` and
    ``second`` name the two sides where they are not the projections (the 5b-start noise
    check compares a line without the push noise against the same line with it)."""
    rows = []
    for name, x_i, x_m in pairs:
        sure = compare(x_i.per_trial, x_m.per_trial)
        if sure is None:
            rows.append([name, x_i.name, x_m.name, "-", "-", "-", "fewer than 2 trials"])
            continue
        rows.append(
            [
                name,
                f"`{x_i.name}` {num(sure.median_i)} ({sure.n_i})",
                f"`{x_m.name}` {num(sure.median_m)} ({sure.n_m})",
                f"{100 * sure.margin:.1f} %",
                f"[{100 * sure.low:.1f}, {100 * sure.high:.1f}] %",
                f"{sure.p:.2g}",
                "yes" if sure.p < 0.05 else "not yet",
            ]
        )
    level = f"{100 * LEVEL:.0f} %"
    return (
        f"{first} against {second}, how sure (`sweep.report_stats`): the margin "
        f"(C_{second} - C_{first}) / |C_{second}| of the "
        f"median {what}, its {level} bootstrap interval (each line's trials resampled "
        f"on their own), and a one-sided Mann-Whitney U test of {first}'s {what} being lower "
        f"than {second}'s (p{note}). Median (trials) in the line columns.\n\n"
        + table(
            [
                "comparison",
                first,
                second,
                "margin",
                f"{level} interval",
                f"p ({first} lower)",
                "p < 0.05",
            ],
            rows,
        )
    )
