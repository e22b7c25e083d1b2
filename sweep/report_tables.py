"""The report's tables that span figures: the summary, the per-task learner table and the
feasibility section (``docs/feasibility_*.json``, produced outside the store)."""

from __future__ import annotations

import json
from pathlib import Path

from sweep.report_lines import Context, duration, line, num, table, trials_text

SUMMARY_KEYS = ["figure", "paper", "ours", "check", "trials", "budget", "time", "commit"]


def summary_table(ctx: Context) -> str:
    """One row per figure, in the order the sections added them."""
    rows = [[r.get(k, "") for k in SUMMARY_KEYS] for r in ctx.rows]
    head = ["figure", "paper", "ours", "check", "trials", "budget", "time/trial", "commit"]
    return table(head, rows)


def _task(point) -> str:
    opts = {k[len("plant.") :]: v for k, v in point.params.items() if k.startswith("plant.")}
    text = ", ".join(f"{k}={v}" for k, v in sorted(opts.items()))
    return f"{point.param('plant', '?')}" + (f" ({text})" if text else "")


def learner_table(ctx: Context) -> str:
    """Every sweep point of every experiment in the store, grouped by task (plant+options).

    Accuracy is the final cost and the plant's headline metric (``distance`` on the Cannon,
    ``success`` on the robots); time is the median wall time of a trial's learning loop.
    """
    names = [n for n in ctx.reader.experiment_names() if n.endswith("-smoke") == ctx.smoke]
    by_task: dict[str, list] = {}
    for name in names:
        exp = ctx.reader.experiment(name)
        for p in [] if exp is None else exp.points:
            by_task.setdefault(_task(p), []).append(p)
    if not by_task:
        return "## Every learner, per task\n\nno experiments in this store yet."
    out = ["## Every learner, per task", ""]
    for task in sorted(by_task):
        rows = []
        for p in by_task[task]:
            c = line(p.label, [p], "cost")
            metric = next((m for m in ("distance", "success") if p.series(m) is not None), None)
            m = None if metric is None else line(p.label, [p], metric)
            rows.append(
                [
                    p.experiment,
                    p.label,
                    p.learner,
                    trials_text(p.n_trials, p.trials_expected, p.reused, p.clipped)
                    + (f" ({p.failed} failed)" if p.failed else ""),
                    "-" if c is None else c.final_text,
                    "-" if m is None else f"{metric} {m.final_text}",
                    "-" if c is None else c.budget,
                    duration(p.seconds_median),
                ]
            )
        out += [f"### {task}", ""]
        out.append(
            table(
                [
                    "experiment",
                    "point",
                    "learner",
                    "trials",
                    "final cost",
                    "final metric",
                    "budget",
                    "time/trial",
                ],
                rows,
            )
        )
        out.append("")
    return "\n".join(out)


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _cell(v) -> str:
    if isinstance(v, float):
        return num(v)
    if isinstance(v, (list, tuple)) and len(v) > 8:
        return f"[{len(v)} values]"
    return str(v)


def feasibility(directory) -> str:
    """``feasibility_*.json`` as tables: a list of records, or a (nested) mapping."""
    files = [] if directory is None else sorted(Path(directory).glob("feasibility_*.json"))
    out = ["## Feasibility (which pushes can be balanced at all)", ""]
    if not files:
        return "\n".join(out + ["no `feasibility_*.json` yet."])
    for path in files:
        out += [f"### {path.name}", ""]
        try:
            data = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            out += [f"unreadable: {exc}", ""]
            continue
        records = data if isinstance(data, list) else None
        if isinstance(data, dict):
            lists = [
                v
                for v in data.values()
                if isinstance(v, list) and v and all(isinstance(x, dict) for x in v)
            ]
            scalars = {
                k: v for k, v in _flat(data).items() if not isinstance(v, list) or len(v) <= 8
            }
            if scalars:
                out += [table(["key", "value"], [[k, _cell(v)] for k, v in scalars.items()]), ""]
            records = lists[0] if lists else None
        if records and all(isinstance(x, dict) for x in records):
            keys = list(dict.fromkeys(k for r in records for k in _flat(r)))
            rows = [[_cell(_flat(r).get(k, "")) for k in keys] for r in records]
            out += [table(keys, rows), ""]
        elif not isinstance(data, dict):
            out += [f"`{_cell(data)}`", ""]
    return "\n".join(out)
