"""A sweep point's aggregates on its parent run, and the per-point rows read back from the
store (``run``'s table, ``compare``).

A row carries the point's swept keys as columns of their own (:func:`swept_keys`: the
params that differ between the experiment's sweep points, e.g. ``n_act``, ``P_z``, ``N``,
``projection``, ``learner``, ``plant.<option>``), typed back from MLflow's strings.
"""

from __future__ import annotations

import time

import numpy as np
import yaml
from mlflow.entities import Metric
from mlflow.exceptions import MlflowException

from sweep.tracking import POINT_KEY, ROLE, current_point_runs, log_batch, search

AGGREGATED_BY = "vip.aggregated_by"  # param: the driver that aggregates (written once)
# params of a parent that name it rather than say what was swept
NOT_SWEPT = {"label", "variant", "trials", "seed"}


def aggregate(curves: list[dict]) -> dict:
    """Median and quartiles over trials of every series, at the shared evaluation episodes."""
    episodes = curves[0]["episodes"]
    # series every trial has (trials logged before a series was added lack it)
    names = ["cost", *(k for k in curves[0]["metrics"] if all(k in c["metrics"] for c in curves))]
    out = {"episodes": episodes}
    for name in names:
        stack = np.array([c["cost"] if name == "cost" else c["metrics"][name] for c in curves])
        q25, med, q75 = np.percentile(stack, [25, 50, 75], axis=0)
        out[name] = {"median": med.tolist(), "q25": q25.tolist(), "q75": q75.tolist()}
    return out


def finalize_point(
    client, parent_id, config, point, curves: list[dict], n_failed: int, owner: str
) -> bool:
    """Aggregates, config and plot on the parent; FINISHED only if every trial finished.

    Several drivers may see the point complete at once; the first to write the param
    ``vip.aggregated_by`` aggregates (params cannot change in MLflow: the store refuses
    the others), so no metric history is doubled. Returns whether this driver did."""
    from sweep.plots import point_figure

    try:
        client.log_param(parent_id, AGGREGATED_BY, owner)
    except MlflowException:
        return False
    agg = aggregate(curves)
    now = int(time.time() * 1000)
    metrics = []
    for name in [k for k in agg if k != "episodes"]:
        for stat in ("median", "q25", "q75"):
            values = agg[name][stat]
            for step, value in zip(agg["episodes"], values, strict=True):
                metrics.append(Metric(f"{name}_{stat}", float(value), now, int(step)))
            metrics.append(Metric(f"final_{name}_{stat}", float(values[-1]), now, 0))
    metrics.append(Metric("trials_finished", float(len(curves)), now, 0))
    metrics.append(Metric("trials_failed", float(n_failed), now, 0))
    log_batch(client, parent_id, metrics=metrics)
    client.log_text(parent_id, yaml.safe_dump(config.raw, sort_keys=False), "config.yaml")
    client.log_dict(
        parent_id, {"point": point.__dict__, "key": config.point_key(point)}, "point.json"
    )
    fig = point_figure(agg, point.label, config.metric)
    client.log_figure(parent_id, fig, "learning_curve.png")
    import matplotlib.pyplot as plt

    plt.close(fig)
    done = n_failed == 0 and len(curves) >= config.trials
    client.set_terminated(parent_id, "FINISHED" if done else "FAILED")
    return True


def summary_rows(client, exp_id: str, metric: str | None = None) -> list[dict]:
    """Per sweep point: trials and the median / quartiles of the final cost and metric."""
    parents = search(client, [exp_id], f"tags.`{ROLE}` = 'point'")
    children = search(client, [exp_id], f"tags.`{ROLE}` = 'trial'")
    by_key: dict[str, list] = {}
    failed: dict[str, int] = {}
    limit = {p.data.tags.get(POINT_KEY): int(p.data.params.get("trials", 0)) for p in parents}
    for child in children:
        key = child.data.tags.get(POINT_KEY)
        if int(child.data.tags.get("vip.trial", -1)) >= limit.get(key, 0):
            continue  # beyond this config's trials (an earlier, larger run)
        if child.info.status == "FINISHED":
            by_key.setdefault(key, []).append(child)
        elif child.info.status == "FAILED":
            failed[key] = failed.get(key, 0) + 1
    parents = current_point_runs(parents, children)  # not the empty ones of old keys
    swept = swept_keys(parents)
    rows = []
    for parent in parents:
        key = parent.data.tags.get(POINT_KEY)
        runs = by_key.get(key, [])
        p = parent.data.params
        row = {"point": p.get("label", parent.info.run_name), "learner": p.get("learner")}
        row.update({k: typed(p[k]) for k in swept if k in p and k != "learner"})
        row.update(
            {
                "trials": len(runs),
                "of": int(p.get("trials", 0)),
                "failed": failed.get(key, 0),
            }
        )
        names = ["cost"]
        if runs:
            names += sorted(
                k[len("final_") :]
                for k in runs[0].data.metrics
                if k.startswith("final_") and k != "final_cost"
            )
        if metric:
            names = ["cost"] + [metric] + [n for n in names[1:] if n != metric]
        for name in names:
            values = [r.data.metrics.get(f"final_{name}") for r in runs]
            values = [v for v in values if v is not None]
            if values:
                q25, med, q75 = np.percentile(values, [25, 50, 75])
            else:
                q25 = med = q75 = float("nan")
            row[f"{name}_median"], row[f"{name}_q25"], row[f"{name}_q75"] = med, q25, q75
        rows.append(row)
    rows.sort(key=lambda r: (np.isnan(r["cost_median"]), r["cost_median"]))
    return rows


def swept_keys(parents) -> list[str]:
    """The params whose values differ between the sweep points (in the order logged), and
    ``learner``/``projection`` always: what a sweep point is, as columns."""
    order: dict[str, None] = {}
    values: dict[str, set] = {}
    for parent in parents:
        for key, value in parent.data.params.items():
            if key in NOT_SWEPT or key == AGGREGATED_BY:
                continue
            order.setdefault(key, None)
            values.setdefault(key, set()).add(value)
    missing = {k for k in order if any(k not in p.data.params for p in parents)}
    varying = [k for k in order if len(values[k]) > 1 or k in missing]
    always = [k for k in ("learner", "projection") if k in order]
    return always + [k for k in varying if k not in always]


def typed(text: str):
    """A param's string as the value it was (``"5"`` -> 5, ``"0.5"`` -> 0.5)."""
    if text in ("True", "False"):
        return text == "True"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text
