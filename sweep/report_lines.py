"""What the report's sections share: the context, a curve with its numbers, the tables.

Each section (:mod:`sweep.report_cannon`, :mod:`sweep.report_robots`) returns its
Markdown and appends its row(s) to the summary (``ctx.rows``). A line's numbers are the
final evaluation: the median [25 %, 75 %] over trials of the last point of the curve.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sweep.report_data import StoreReader, aggregate, averaged_over_points

# figure -> (experiment name, config file); the smoke render appends -smoke / _smoke
EXPERIMENTS = {
    "3": ("fig3-cannon", "cannon_fig3"),
    "fdpg": ("cannon-fdpg", "cannon_fdpg"),
    "tw": ("cannon-target-weights", "cannon_target_weights"),
    "4a": ("fig4a-two-link-single-force", "two_link_fig4a"),
    "4b": ("fig4b-two-link-noisy-force", "two_link_fig4b"),
    "5a": ("fig5a-two-link-multi-force", "two_link_fig5a"),
    "5b": ("fig5b-four-link", "four_link_fig5b"),
    "sweep": ("sweep-cannon-nact-pz-n", "sweep_cannon"),
    "sweep2": ("sweep-two-link-nact-pz", "sweep_two_link"),
    "ls": ("cannon-line-search", "cannon_line_search"),
    "single": ("four-link-single-push", "four_link_single"),
    "ladder": ("four-link-push-ladder", "four_link_ladder"),
    "start": ("four-link-start-ladder", "four_link_start"),
    "5b-start": ("fig5b-four-link-start", "four_link_fig5b_start"),
    "sigma": ("four-link-sigma", "four_link_sigma"),
    "sigma4a": ("two-link-sigma", "two_link_sigma"),
    "settings4a": ("two-link-settings", "two_link_settings"),
    "plans4a": ("fig4a-two-link-plans", "two_link_fig4a_plans"),
}
PAPER_FIG3 = {"VIP-I": "0.08 m", "VIP-M": "0.26 m", "CRKR": "> VIP-M", "FD-PG": "~1e5 ep"}
PAPER_5A = (-51.2, -62.1)  # final rewards of the I- and the M-projection
PAPER_TIME = {"VIP-full": 10 * 3600.0, "VIP-diag": 90 * 60.0}


@dataclass
class Context:
    reader: StoreReader
    out: Path
    png_dir: str
    smoke: bool = False
    rows: list[dict] = field(default_factory=list)

    def exp(self, key: str):
        return self.reader.experiment(self.name(key))

    def name(self, key: str) -> str:
        return EXPERIMENTS[key][0] + ("-smoke" if self.smoke else "")

    def config(self, key: str) -> str:
        return f"configs/{EXPERIMENTS[key][1]}{'_smoke' if self.smoke else ''}.yaml"

    def png(self, stem: str) -> tuple[Path, str]:
        return self.out / self.png_dir / f"{stem}.png", f"{self.png_dir}/{stem}.png"

    def not_run(self, figure: str, paper: str, key: str) -> str:
        hint = f"not run yet (`vip-sweep run {self.config(key)}`)"
        self.rows.append({"figure": figure, "paper": paper, "ours": hint, "check": "-"})
        return f"## Figure {figure}\n\n{hint}."


# -- numbers and their text ---------------------------------------------------------------


def num(x) -> str:
    return "nan" if x is None or not np.isfinite(x) else f"{x:.3g}"


def duration(seconds: float) -> str:
    if not np.isfinite(seconds):
        return "?"
    if seconds < 10:
        return f"{seconds:.1f} s"
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.1f} min" if seconds < 7200 else f"{seconds / 3600:.1f} h"


def n_trials(n: int) -> str:
    """``1 trial``, ``3 trials``: a count of trials in prose."""
    return f"{n} trial" if n == 1 else f"{n} trials"


def trials_text(n: int, of: int, reused: int = 0, clipped: int = 0) -> str:
    """``n/of (k reused; m clipped mean)``: what a trial count is made of."""
    notes = [f"{reused} reused"] * bool(reused) + [f"{clipped} clipped mean"] * bool(clipped)
    return f"{n}/{of}" + (f" ({'; '.join(notes)})" if notes else "")


@dataclass
class Line:
    """One curve: the aggregate over trials and what is said beside it."""

    name: str
    episodes: np.ndarray
    agg: dict
    final: tuple[float, float, float]  # median, q25, q75
    n_trials: int
    of: int
    budget: str
    seconds: float
    commits: list[str]
    dirty: bool = False
    reused: int = 0  # of the trials, those kept from older code or settings (--reuse-stale)
    clipped: int = 0  # of the trials, CMA-ES ones evaluated at the clipped mean
    per_trial: np.ndarray | None = None  # each trial's final value (sweep.report_stats)

    @property
    def trials_text(self) -> str:
        """``n/of``, plus how many of the n were recorded under older code or settings."""
        return trials_text(self.n_trials, self.of, self.reused, self.clipped)

    @property
    def final_text(self) -> str:
        med, q25, q75 = self.final
        return f"{num(med)} [{num(q25)}, {num(q75)}]"

    def commit_text(self) -> str:
        return (", ".join(c[:8] for c in self.commits) or "?") + (" (dirty)" if self.dirty else "")

    def legend(self, paper: str | None = None, unit: str = "", note: str | None = None) -> str:
        theirs = f" (paper {paper})" if paper else (f" ({note})" if note else "")
        return (
            f"{self.name}: {num(self.final[0])}{unit}{theirs} | {self.trials_text} trials"
            f" | {self.budget} | {duration(self.seconds)}/trial | {self.commit_text()}"
        )


def line(name: str, points, series: str) -> Line | None:
    """A curve from one sweep point, or the per-trial mean over several (VIP-single)."""
    points = [p for p in points if p.curves]
    if not points:
        return None
    if len(points) == 1:
        stack, episodes = points[0].series(series), points[0].episodes
    else:
        both = averaged_over_points(points, series)
        stack, episodes = (None, None) if both is None else (both[1], both[0])
    if stack is None or stack.size == 0:
        return None
    agg = aggregate(stack)
    finals = np.percentile(stack[:, -1], [50, 25, 75])
    p0 = points[0]
    budget = f"{p0.param('episodes')} ep x {p0.param('batch_size')}"
    notes = []
    situations = p0.param("situations_per_batch")
    if situations is not None:  # a batch of repeated situations (vip.run_experiment)
        notes.append(f"{situations} situation{'' if str(situations) == '1' else 's'} a batch")
    ramp_from = p0.param("ramp_from")
    if ramp_from is not None:  # the curriculum of vip.run_experiment
        notes.append(f"situations scaled from {ramp_from} to 1 by {p0.param('ramp_episodes')} ep")
    if context_hidden(p0.params):  # vip.shown_contexts: one plan for all
        notes.append("situations hidden from the learner")
    if notes:
        budget += f" ({'; '.join(notes)})"
    seconds = float(np.median([s for p in points for s in p.seconds] or [np.nan]))
    commits = list(dict.fromkeys(c for p in points for c in p.commits))
    return Line(
        name,
        episodes,
        agg,
        tuple(finals),
        stack.shape[0],
        min(p.trials_expected for p in points),
        budget,
        seconds,
        commits,
        any(p.dirty for p in points),
        sum(p.reused for p in points),
        sum(p.clipped for p in points),
        stack[:, -1].copy(),
    )


def context_hidden(params: dict) -> bool:
    """Whether a sweep point's learner was shown zeros for the push (``budget.hide_context``,
    from its logged params)."""
    return str(params.get("hide_context")) == "True"


def row(ctx, figure, paper, ours, check, lines) -> None:
    lines = [x for x in lines if x is not None]
    ctx.rows.append(
        {
            "figure": figure,
            "paper": paper,
            "ours": ours,
            "check": check,
            "trials": trials_column(lines),
            "budget": ", ".join(sorted({x.budget for x in lines})),
            "time": ", ".join(
                f"{x.name} {duration(x.seconds)}" for x in lines if "best so far" not in x.name
            ),
            "commit": ", ".join(sorted({c[:8] for x in lines for c in x.commits}))
            + (" (dirty)" if any(x.dirty for x in lines) else ""),
        }
    )


def trials_column(lines: list[Line]) -> str:
    """The summary's trial counts: one text if every line has it, else each line's, named
    (a bare "1/1, 3/3" does not say which line has 1)."""
    texts = {x.trials_text for x in lines}
    if len(texts) <= 1:
        return "".join(texts)
    return ", ".join(f"{x.name} {x.trials_text}" for x in lines if "best so far" not in x.name)


def yes(ok: bool) -> str:
    return "yes" if ok else "**no**"


def table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def lines_table(lines: list[Line], paper: dict, what: str) -> str:
    rows = [
        [
            x.name,
            paper.get(x.name, "-"),
            x.final_text,
            x.trials_text,
            x.budget,
            duration(x.seconds),
            x.commit_text(),
        ]
        for x in lines
    ]
    head = ["line", "paper", f"ours: final {what}", "trials", "budget", "time/trial", "commit"]
    return table(head, rows)


def effective_target_weights(point) -> str:
    tw = point.param("target_weights", "None")
    if tw in (None, "None", ""):
        return "model" if point.learner == "vip-i" else "v"
    return tw


def unfinished_text(exp, config: str) -> str:
    """The experiment's unfinished trials and their checkpoints; empty if there are none."""
    if exp is None or not exp.unfinished:
        return ""
    items = "\n".join(f"- {x}" for x in exp.unfinished)
    return (
        f"\n\nNot in the numbers above, unfinished (`vip-sweep run {config}` resumes them, "
        f"with the same options as their run):\n\n{items}"
    )
