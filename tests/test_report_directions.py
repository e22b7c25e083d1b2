"""``sweep.report_directions``: Figure 5b-start's per-push counts beside the oracle's effort."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import stats

from sweep import report_directions as rd


def _oracle(tmp_path, effort, replay):
    records = [
        {"index": i, "effort": e, "sim_balanced": r}
        for i, (e, r) in reversed(list(enumerate(zip(effort, replay, strict=True))))
    ]  # stored out of order: the section orders them by index
    (tmp_path / rd.FEASIBILITY).write_text(json.dumps({"default": records}))
    return tmp_path


def test_the_oracles_pushes_are_read_by_index_and_a_missing_or_partial_file_is_none(tmp_path):
    assert rd.oracle_pushes(tmp_path) is None and rd.oracle_pushes(None) is None
    _oracle(tmp_path, np.arange(16.0), [True] * 16)
    assert [r["effort"] for r in rd.oracle_pushes(tmp_path)] == list(range(16))
    (tmp_path / rd.FEASIBILITY).write_text(json.dumps({"default": [{"index": 0, "effort": 1}]}))
    assert rd.oracle_pushes(tmp_path) is None
    (tmp_path / rd.FEASIBILITY).write_text(json.dumps({"forces": [{"index": 0}]}))
    assert rd.oracle_pushes(tmp_path) is None


def test_only_16_direction_lines_that_balance_something_and_record_which_are_listed():
    counts = {
        "VIP A": [{"of": 16, "which": [0, 1]}, {"of": 16, "which": [1]}],
        "VIP zero": [{"of": 16, "which": []}],
        "VIP four": [{"of": 4, "which": [0]}],
        "VIP old": [{"of": 16, "balanced": 2}],  # counted before figure6 recorded the indices
        "C-REPS": [{"of": 16, "which": [3]}],  # a peer: not VIP's question
    }
    listed, at_zero = rd.listed_lines(counts)
    assert list(listed) == ["VIP A"] and at_zero == 1
    share = rd.balanced_share(listed)
    assert share[0] == pytest.approx(0.5) and share[1] == pytest.approx(1.0)
    assert share[2:].sum() == 0


def test_the_section_ranks_the_directions_by_the_oracles_effort(tmp_path, monkeypatch):
    effort = np.arange(16.0) * 1000 + 1000
    _oracle(tmp_path, effort, [i < 12 for i in range(16)])
    # the easiest 8 directions balanced by both trials, the next 4 by one, the rest by none
    counts = {"VIP L": [{"of": 16, "which": list(range(12))}, {"of": 16, "which": list(range(8))}]}
    counts["VIP strong"] = [{"of": 16, "which": list(range(12, 16))}]  # another robot
    monkeypatch.setattr(rd, "exact_counts", lambda ctx, key: counts)
    monkeypatch.setattr(rd, "set_apart_labels", lambda exp: {"VIP strong"})
    no_store = SimpleNamespace(exp=lambda key: None)
    text = rd.directions_section(no_store, tmp_path)
    assert "VIP strong" not in text  # the oracle's robot is ours: its lines only
    share = np.r_[np.ones(8), np.full(4, 0.5), np.zeros(4)]
    rho = stats.spearmanr(effort, share)[0]
    assert rho < -0.8 and f"rho = {rho:.2f}" in text
    assert "| 9 | 1e+04 | yes | 1/2 | 0.50 |" in text
    assert "| 15 | 1.6e+04 | no | 0/2 | 0.00 |" in text
    monkeypatch.setattr(rd, "exact_counts", lambda ctx, key: {})
    assert rd.directions_section(no_store, tmp_path) == ""


def test_the_summary_check_names_the_lines_that_balance_90_percent_of_16_counted():
    from sweep.report_single_push import best_count_check

    assert best_count_check({}) == "-"
    counts = {
        "A": [{"of": 16, "balanced": 16}, {"of": 16, "balanced": 14}],  # median 15: yes
        "B": [{"of": 16, "balanced": 14}],  # 87.5 %: no
        "four": [{"of": 4, "balanced": 4}],  # not a 16-push line
    }
    assert best_count_check(counts) == ">= 90 % of the 16 (counted): yes: A (15 of 16, 2 trials)"
    assert best_count_check({"B": counts["B"]}).endswith("**no**")
