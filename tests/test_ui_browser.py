"""The MLflow UI in a real browser (issue 10, items 10 and 11): headless Chromium opens the
links ``vip-sweep ui`` prints, and the page it renders lists the parent runs (one per sweep
point, not the trials) with their swept params, on the Model training side of the UI, and
the comparison as Parallel Coordinates over the swept params."""

from __future__ import annotations

import os
import re
import signal
import subprocess

import pytest
from mlflow.tracking import MlflowClient

from sweep import tracking, ui_view
from tests.headless_chromium import CHROMIUM, Chromium
from tests.test_processes import Ui, wait_for
from tests.test_sweep import small_config, sweep

pytestmark = pytest.mark.skipif(
    CHROMIUM is None,
    reason="headless Chromium is not installed (Debian package `chromium`; .ci/run installs it)",
)


def rendered_text(url: str, tmp_path, ready) -> str:
    """The page's text once ``ready(text)`` holds (or after 120 s), in a browser with a
    fresh profile: the UI keeps its GenAI / Model training switch in localStorage, so an
    old profile could make a link pass that a new user's would not."""
    browser = Chromium(tmp_path)
    try:
        return browser.page_text(url, ready, timeout=120)
    finally:
        browser.stop()


def test_the_printed_links_show_the_sweep_points_with_their_swept_params(ray_client, tmp_path):
    config, _ = small_config(tmp_path, name="ui-points", trials=1, sweep={"N": [200, 300]})
    report, client = sweep(config, tmp_path)
    exp_id = report.experiment_id
    exp = client.get_experiment(exp_id)
    assert exp.tags["mlflow.experimentKind"] == "custom_model_development"
    assert ui_view.VIEW_TAG in exp.tags
    parents = tracking.search(client, [exp_id], ui_view.PARENTS_FILTER)
    children = tracking.search(client, [exp_id], "tags.`vip.role` = 'trial'")
    assert len(parents) == 4 and len(children) == 4

    # a view written by an older vip-sweep (or none at all): `ui` writes it afresh
    MlflowClient(tracking.default_tracking_uri(tmp_path)).delete_experiment_tag(
        exp_id, ui_view.VIEW_TAG
    )
    ui = Ui(tmp_path, tmp_path / "ui.log", MLFLOW_SERVER_ENABLE_JOB_EXECUTION="false")
    try:
        wait_for(ui.ready, 180, "the UI's URL")
        wait_for(lambda: "compare:" in ui.text(), 30, "the links")
        base = f"http://127.0.0.1:{ui.port}"
        urls = ui_view.comparison_urls(base, exp_id)
        assert f"ui-points:\n  sweep points: {urls['table']}\n  compare:      {urls['chart']}" in (
            ui.text()
        )
        assert ui_view.VIEW_TAG in client.get_experiment(exp_id).tags

        names = [p.info.run_name for p in parents]
        page = rendered_text(
            urls["table"],
            tmp_path,
            lambda t: "Parameters" in t and "final_cost_median" in t and all(n in t for n in names),
        )
        assert "Model training" in page and "Send your first trace" not in page, page[:2000]
        assert f"{len(parents)} matching runs" in page, page[:3000]
        for parent in parents:  # every sweep point, by name, with its swept values
            assert parent.info.run_name in page
        for child in children:  # and no trial
            assert child.info.run_name not in page
        # the swept params are columns, with the values of each point
        header = page[page.index("Parameters") : page.index("Hide run")]
        for column in ("learner", "projection", "N", "final_cost_median"):
            assert re.search(rf"\b{column}\b", header), header
        for value in ("vip-i", "vip-m", "200", "300"):
            assert re.search(rf"\b{value}\b", page[page.index("Hide run") :])

        chart = rendered_text(
            urls["chart"],
            tmp_path,
            lambda t: "final_cost_median" in t.partition("Parallel Coordinates")[2],
        )
        assert "Sweep points" in chart and "Parallel Coordinates" in chart, chart[:3000]
        # its axes, drawn as SVG text: the swept numeric param and the final cost
        card = chart.partition("Parallel Coordinates")[2].partition("Add section")[0]
        assert re.search(r"\bN\b", card) and "final_cost_median" in card, card
    finally:
        if ui.proc.poll() is None:
            ui.proc.send_signal(signal.SIGTERM)
            try:
                ui.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                pass
        ui.finish()
        assert not os.path.exists(f"/proc/{ui.proc.pid}")
