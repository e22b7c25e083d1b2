"""What the MLflow 3 UI shows of a sweep (issue 10, item 10).

- **Model training, not GenAI.** The UI of MLflow 3.18 decides between its "GenAI" and
  "Model training" pages by a global switch (the sidebar's GenAI / Model training toggle,
  kept in the browser's localStorage ``mlflow.workflowType``, default ``genai``; the URL
  parameter ``workflowType=machine_learning`` sets it). Only with that switch turned off
  by a feature flag (off in no 3.18 build: ``Z0 = () => true`` in its bundle) does it read
  the experiment tag ``mlflow.experimentKind`` (``custom_model_development`` = "Machine
  learning", ``genai_development`` = "GenAI apps & agents"). So every link below carries
  ``workflowType=machine_learning``, and every vip experiment is also tagged
  ``mlflow.experimentKind=custom_model_development`` (:data:`KIND_TAGS`) for the UIs and
  API clients that read the tag.
- **A view of the comparison.** The UI's "Share" button stores a view as the experiment
  tag ``mlflow.sharedViewState.<key>`` (JSON of the search facets and the UI state) and
  opens it with ``?viewStateShareKey=<key>``. :func:`save_comparison_view` writes such a
  view, key ``vip-comparison``: only the parent runs (one per sweep point), sorted by
  ``final_cost_median``, the swept params and the final medians as the table's columns,
  every run visible in the charts and a Parallel Coordinates chart over the swept
  numeric params and ``final_cost_median``. :func:`comparison_urls` are the links
  ``vip-sweep ui`` prints: the table, and the same view on the Chart tab.
"""

from __future__ import annotations

import json

from sweep import tracking
from sweep.aggregates import swept_keys, typed

KIND_TAGS = {"mlflow.experimentKind": "custom_model_development"}
VIEW_KEY = "vip-comparison"
VIEW_TAG = f"mlflow.sharedViewState.{VIEW_KEY}"
PARENTS_FILTER = f"tags.`{tracking.ROLE}` = 'point'"
SECTION = "vip-sweep"  # uuid of the chart section that holds the comparison


def comparison_view(parents) -> dict:
    """The shared view state of an experiment whose sweep points are ``parents``."""
    swept = swept_keys(parents)
    metrics = sorted(
        {
            k
            for p in parents
            for k in p.data.metrics
            if k.startswith("final_") and k.endswith("_median")
        },
        key=lambda k: (k != "final_cost_median", k),
    )
    numeric = [
        k
        for k in swept
        if all(isinstance(typed(p.data.params.get(k, "nan")), (int, float)) for p in parents)
    ]
    chart = {
        "uuid": "vip-parallel-coordinates",
        "type": "PARALLEL",
        "runsCountToCompare": 100,
        "metricSectionId": SECTION,
        "deleted": False,
        "isGenerated": False,
        "selectedParams": numeric,
        "selectedMetrics": metrics[:1],
        "showAllRuns": True,
    }
    return {
        "searchFilter": PARENTS_FILTER,
        "orderByKey": "metrics.`final_cost_median`",
        "orderByAsc": True,
        "selectedColumns": [f"params.`{k}`" for k in swept] + [f"metrics.`{k}`" for k in metrics],
        "runsHiddenMode": "SHOW_ALL",
        "compareRunCharts": [chart],
        "compareRunSections": [
            {
                "uuid": SECTION,
                "name": "Sweep points",
                "display": True,
                "isReordered": False,
                "deleted": False,
                "isGenerated": False,
            }
        ],
        "hideEmptyCharts": True,
    }


def save_comparison_view(client, exp_id: str) -> None:
    """Write (or refresh) the ``vip-comparison`` view of the experiment."""
    parents = tracking.search(client, [exp_id], PARENTS_FILTER)
    value = json.dumps(comparison_view(parents), separators=(",", ":"))
    exp = client.get_experiment(exp_id)
    for key, tag_value in KIND_TAGS.items():
        if exp.tags.get(key) != tag_value:
            tracking.set_experiment_tag(client, exp_id, key, tag_value)
    if exp.tags.get(VIEW_TAG) != value:
        tracking.set_experiment_tag(client, exp_id, VIEW_TAG, value)


def comparison_urls(base: str, exp_id: str) -> dict[str, str]:
    """Links into the UI at ``base`` (``http://127.0.0.1:5000``): the parent runs' table
    with the swept params as columns, and the same runs on the Chart tab."""
    page = (
        f"{base}/#/experiments/{exp_id}/runs?workflowType=machine_learning"
        f"&viewStateShareKey={VIEW_KEY}"
    )
    return {"table": page, "chart": page + "&compareRunsMode=CHART"}
