"""What ``run`` writes beside the store: the comparison figure and the table of the sweep
points, to ``output_dir`` (or the config's ``output.plot`` / ``output.table``).

There is no per-config "summary" run in MLflow any more (issue 10, item 10): it showed up in
the runs table and in Parallel Coordinates as a run without params, and two drivers of one
config raced on it. The MLflow UI compares the parent runs itself (``vip-sweep ui`` prints
the link). Files are written to a temporary name and renamed, so two drivers finishing at
once leave one whole file, not a torn one.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from sweep import tracking
from sweep.aggregates import aggregate


def write_outputs(client, exp_id, config, states, rows, output_dir, store_dir):
    """The figure (None if no point has a finished trial) and the table; their paths."""
    import matplotlib.pyplot as plt

    from sweep.plots import comparison_figure
    from sweep.point_runs import finished_trials

    aggs = {}
    for point in config.points:
        state = states[config.point_key(point)]
        if any(c is None for c in state.curves.values()):
            done = finished_trials(client, exp_id, config, point)
            for i in state.curves:
                state.curves[i] = tracking.load_result(client, done[i])["curve"]
        curves = [state.curves[i] for i in sorted(state.curves)]
        if curves:
            aggs[point.label] = aggregate(curves)
    buffer = io.StringIO()
    if rows:
        # rows differ in their series (only CMA-ES has best_train_cost): every column once
        fieldnames = list(dict.fromkeys(key for row in rows for key in row))
        writer = csv.DictWriter(buffer, fieldnames=fieldnames)
        writer.writeheader()
        writer.writerows(rows)
    output_dir = Path(output_dir)
    # relative paths in the config are relative to the store directory
    plot_path = Path(store_dir, config.plot) if config.plot else output_dir / f"{config.name}.png"
    table_path = (
        Path(store_dir, config.table) if config.table else output_dir / f"{config.name}.csv"
    )
    _replace(table_path, lambda tmp: tmp.write_text(buffer.getvalue()))
    if not aggs:
        return None, str(table_path)
    fig = comparison_figure(aggs, config.name, config.metric)
    _replace(plot_path, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    plt.close(fig)
    return str(plot_path), str(table_path)


def _replace(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    write(tmp)
    os.replace(tmp, path)
