"""A contextual line against a line learned per situation, push by push, in the same
bands of the situation: ``vip-sweep force-bands``.

    vip-sweep force-bands --store results --experiment fig5a-two-link-multi-force \\
        --line VIP-I --line VIP-M --line C-CMA-ES --single VIP-single

Figure 5a's VIP-single is the mean over 10 sweep points, each a VIP-I that learned the
pushes ``f + U[-1.25, 1.25]`` N s (``f = 2.5, 5, ..., 25``) and was evaluated there; VIP-I
learned ``F ~ U[0, 25]`` and is evaluated at 20 pushes drawn from that range, different
in every trial. The two final costs therefore average different pushes, and the cost rises
steeply with the push (VIP-single's points: from about 75 at 2.5 N s to 2600 at 25 N s).
This command takes every finished trial that kept its final policy means at its own
evaluation pushes (:func:`sweep.trial.final_policy_means`), simulates each plan once at its
push (one cost per push, which the curve only keeps as a mean), and compares the two lines
within each single-situation point's box of pushes.

Decisions (ours; the paper only plots the average of the single-force curves):

- The bands are the single line's sweep points: each point's plant box
  ``[context_low, context_high]`` (``f -+ 1.25``), cut to the contextual line's box
  (``[0, 25]``): a push either line could not have met in training is left out of both.
  The contextual line's pushes below the first band (``[0, 1.25)``) are therefore out.
- A single-line trial ``k`` is the union of trial ``k`` of every point; only indices that
  every point has finished count, so each counted trial covers every band.
- The band-matched cost of a line is the mean over the bands of its mean cost in the band
  (all its counted trials' pushes pooled), weighted by the bands' widths (the last band,
  cut at 25, is half as wide), so that it weighs the pushes as ``U[0, 25]`` would over the
  bands' range, for both lines alike. The mean, as
  the curves' final cost is a mean over the evaluation pushes; the medians per band are
  shown beside it, since one fall costs as much as many balanced pushes.
- How sure: a cluster bootstrap (each line's trials resampled with replacement, on their
  own, their pushes pooled), 90 % percentile interval of the margin ``(C_single - C_line) /
  |C_single|`` (positive: the contextual line lower, the paper's ordering), ``N_BOOT``
  draws from a fixed seed; a draw where a band has no push of one line leaves that band
  out of both lines' means in that draw.
- Each re-simulated trial's mean cost is compared with the final cost its curve recorded,
  and the summary says in how many trials they agree (they should: the plan and the pushes
  are the same; the simulator is deterministic).
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np

from sweep import tracking
from sweep.figure6 import trials_on_their_plants
from sweep.report_5a import margin  # (C_single - C_line) / |C_single|
from sweep.report_data import StoreReader

ROLE = "force_bands"
N_BOOT = 2000
LEVEL = 0.9


def push_costs(plant, contexts, means) -> dict:
    """Cost (and success, where the plant reports it) of each kept plan at its own push,
    simulated once; pushes whose mean could not be computed (None) are left out."""
    keep = [j for j, m in enumerate(means) if m is not None]
    contexts = np.asarray(contexts, dtype=float)[keep]
    if not keep:
        return {"context": [], "cost": [], "success": None}
    plans = np.asarray([means[j] for j in keep], dtype=float)
    result = plant.evaluate(contexts, plans)
    success = result.metrics.get("success")
    return {
        "context": contexts[:, 0].tolist(),
        "cost": np.asarray(result.cost, dtype=float).tolist(),
        "success": None if success is None else np.asarray(success, dtype=float).tolist(),
    }


def _trials(reader: StoreReader, experiment: str, names: tuple[str, ...], echo=None) -> dict:
    """``{line: {point: {"box": (lo, hi), "trials": {k: row}}}}`` of the lines ``names``;
    ``echo`` (if given) hears every 25th simulated trial (the whole of Figure 5a's store
    takes about a minute and a half)."""
    lines: dict[str, dict] = {name: {} for name in names}
    done = 0
    for run, label, params, plant, policy in trials_on_their_plants(reader, experiment):
        name = params.get("variant", label)
        if name not in lines or "vip.trial" not in run.data.tags:
            continue
        if np.size(plant.context_low) != 1:
            raise ValueError(f"{experiment}: line {name!r} has a {np.size(plant.context_low)}-D "
                             "situation; force bands need a 1-D one")  # fmt: skip
        point = lines[name].setdefault(
            label,
            {"box": (float(plant.context_low[0]), float(plant.context_high[0])), "trials": {}},
        )
        trial = int(run.data.tags["vip.trial"])
        if trial in point["trials"]:
            raise ValueError(f"{experiment}: point {label!r} has two finished trials {trial}")
        row = push_costs(plant, policy["contexts"], policy["means"])
        row["final_cost"] = run.data.metrics.get("final_cost")
        point["trials"][trial] = row
        done += 1
        if echo is not None and done % 25 == 0:
            echo(f"{done} trials simulated")
    for name, points in lines.items():
        if not points:
            raise LookupError(
                f"no finished trial of line {name!r} in {experiment!r} kept its final policy "
                "means (trials run before they did so have none)"
            )
    return lines


def band_means(pushes: list[dict], bands: list[tuple[float, float]], stat=np.mean, key="cost"):
    """``stat`` of ``key`` (``cost`` or ``success``) in each band over the pooled ``pushes``
    (NaN: none), and the counts; a push at a band's upper edge belongs to the next band."""
    F = np.concatenate([np.asarray(p["context"], dtype=float) for p in pushes])
    C = np.concatenate([np.asarray(p[key], dtype=float) for p in pushes])
    out, counts = [], []
    for i, (lo, hi) in enumerate(bands):
        inside = (F >= lo) & ((F < hi) if i < len(bands) - 1 else (F <= hi))
        counts.append(int(inside.sum()))
        out.append(float(stat(C[inside])) if inside.any() else np.nan)
    return np.array(out), counts


def matched(line_rows: list[dict], single_rows: list[dict], bands, stat=np.mean):
    """Band-matched costs ``(C_line, C_single)``: each line's mean, weighted by the bands'
    widths, over the bands where both lines have pushes, of its ``stat`` in the band."""
    a, _ = band_means(line_rows, bands, stat)
    b, _ = band_means(single_rows, bands, stat)
    both = np.isfinite(a) & np.isfinite(b)
    if not both.any():
        return np.nan, np.nan
    width = np.array([hi - lo for lo, hi in bands])[both]
    return float(np.average(a[both], weights=width)), float(np.average(b[both], weights=width))


def bootstrap(line_rows, single_rows, bands, stat=np.mean, n_boot=N_BOOT, seed=0):
    """The ``LEVEL`` percentile interval of the margin, trials resampled per line."""
    rng = np.random.default_rng(seed)
    draws = []
    for _ in range(n_boot):
        a = [line_rows[i] for i in rng.integers(0, len(line_rows), len(line_rows))]
        b = [single_rows[i] for i in rng.integers(0, len(single_rows), len(single_rows))]
        c_a, c_b = matched(a, b, bands, stat)
        if np.isfinite(c_a) and np.isfinite(c_b) and c_b != 0:
            draws.append(margin(c_a, c_b))
    if not draws:
        return np.nan, np.nan
    tail = 100 * (1 - LEVEL) / 2
    low, high = np.percentile(draws, [tail, 100 - tail])
    return float(low), float(high)


def _agrees(row: dict) -> bool | None:
    """Whether the re-simulated plans cost what the curve's last evaluation recorded, to
    1e-6 relative: the kept means come from one ``policy`` call per push, the evaluation's
    from one batched call, which should agree to rounding (``vip.batch_policy``), and a
    simulated fall turns a difference in the 13th digit into one in the 8th-9th. Where they
    do not (found 2026-12-21 in some trials of three Figure 5a lines), the band table is of
    the kept plans, not of the evaluated ones, and the report says so. Traced: the two
    calls are two rounding paths, and at some pushes VIP's policy jumps under rounding
    (:func:`sweep.trial.final_policy_means`); trials run since keep the evaluated batch."""
    if row["final_cost"] is None or not row["cost"]:
        return None
    return bool(abs(np.mean(row["cost"]) - row["final_cost"]) <= 1e-6 * abs(row["final_cost"]))


def _single_rows(points: list[dict], trials: list[int]) -> list[dict]:
    """Trial ``k`` of the single line: the pushes of trial ``k`` of every point."""
    return [
        {
            key: sum((p["trials"][k][key] or [] for p in points), [])
            for key in ("context", "cost", "success")
        }
        for k in trials
    ]


def _line_stats(rows: list[dict], single_rows: list[dict], bands, n_boot, seed) -> dict:
    """One contextual line's band statistics and band-matched margins against the single."""
    out = {"trials": len(rows), "final_costs": [r["final_cost"] for r in rows]}
    for name, stat in (("mean", np.mean), ("median", np.median)):
        per_band, pushes = band_means(rows, bands, stat)
        c_line, c_single = matched(rows, single_rows, bands, stat)
        low, high = bootstrap(rows, single_rows, bands, stat, n_boot, seed)
        out[name] = {
            "bands": per_band.tolist(),
            "matched": c_line,
            "matched_single": c_single,
            "margin": margin(c_line, c_single),
            "low": low,
            "high": high,
        }
        out["pushes"] = pushes
    if all(r["success"] for r in rows):
        out["success"] = band_means(rows, bands, np.mean, "success")[0].tolist()
    return out


def _agreement(rows: list[dict]) -> dict:
    """How many of ``rows`` cost, re-simulated, what their curves recorded (:func:`_agrees`),
    of how many could be checked, and the largest relative difference."""
    checks = [_agrees(r) for r in rows]
    diffs = [
        abs(np.mean(r["cost"]) - r["final_cost"]) / abs(r["final_cost"])
        for r, c in zip(rows, checks, strict=True)
        if c is not None and r["final_cost"] != 0
    ]
    return {
        "agrees": sum(c is True for c in checks),
        "checked": sum(c is not None for c in checks),
        "max_rel_diff": float(max(diffs, default=0.0)),
    }


def compare_bands(lines: dict, single: dict, n_boot: int = N_BOOT, seed: int = 0) -> dict:
    """The comparison of :func:`force_bands` from the lines' trials (:func:`_trials`): every
    contextual line of ``lines`` against the single line ``single``, in the same bands."""
    boxes = [tuple(p["box"]) for points in lines.values() for p in points.values()]
    box = (max(b[0] for b in boxes), min(b[1] for b in boxes))  # every line could meet it
    points = sorted(single.values(), key=lambda p: p["box"][0])
    bands = [(max(p["box"][0], box[0]), min(p["box"][1], box[1])) for p in points]
    bands = [b for b in bands if b[0] < b[1]]
    if not bands:
        raise ValueError(f"the single line's boxes do not overlap the lines' box {box}")
    single_trials = sorted(set.intersection(*(set(p["trials"]) for p in points)))
    if not single_trials:
        raise LookupError("no trial index is finished at every point of the single line")
    single_rows = _single_rows(points, single_trials)
    out_single = {"trials": single_trials}
    for name, stat in (("mean", np.mean), ("median", np.median)):
        per_band, out_single["pushes"] = band_means(single_rows, bands, stat)
        out_single[name] = {"bands": per_band.tolist()}  # as a line's, without the margins
    if all(r["success"] for r in single_rows):
        out_single["success"] = band_means(single_rows, bands, np.mean, "success")[0].tolist()
    out_single["final_costs"] = [
        float(np.mean([p["trials"][k]["final_cost"] for p in points])) for k in single_trials
    ]
    out_lines = {}
    out_single["agreement"] = _agreement([r for p in points for r in p["trials"].values()])
    for name, line_points in lines.items():
        rows = [row for p in line_points.values() for _, row in sorted(p["trials"].items())]
        out_lines[name] = _line_stats(rows, single_rows, bands, n_boot, seed)
        out_lines[name]["agreement"] = _agreement(rows)
    totals = [out_single["agreement"]] + [x["agreement"] for x in out_lines.values()]
    return {
        "bands": [list(b) for b in bands],
        "line_box": list(box),
        "single": out_single,
        "lines": out_lines,
        "final_cost_agrees": sum(t["agrees"] for t in totals),
        "final_cost_checked": sum(t["checked"] for t in totals),
        "n_boot": n_boot,
        "seed": seed,
        "level": LEVEL,
    }


def force_bands(
    reader: StoreReader, experiment: str, lines: list[str], single: str, echo=None, **kw
) -> dict:
    """:func:`compare_bands` of the contextual ``lines`` of ``experiment`` against its
    ``single`` line, logged as a ``force_bands`` run (``force_bands.json``) that supersedes
    the earlier one."""
    lines = list(dict.fromkeys(lines))
    if not lines or single in lines:
        raise ValueError(f"need at least one line other than {single!r}, got {lines}")
    found = _trials(reader, experiment, (*lines, single), echo)
    summary = {
        "experiment": experiment,
        "single_line": single,
        **compare_bands({name: found[name] for name in lines}, found[single], **kw),
    }
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "force_bands.json"
        path.write_text(json.dumps(summary, indent=1))
        summary["run"] = tracking.log_superseding(reader.client, experiment, ROLE, [path])
    return summary
