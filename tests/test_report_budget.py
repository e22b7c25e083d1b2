"""Figure 5b's budget a direction against the single pushes' first balance (the report)."""

from __future__ import annotations

from sweep.report_budget import first_balanced, per_direction_text
from sweep.report_data import Experiment, Point


def point(label, params, successes, episodes=(0, 600, 1200)):
    curves = [
        {"episodes": list(episodes), "cost": [1.0] * len(episodes), "metrics": {"success": s}}
        for s in successes
    ]
    return Point("e", label, label, "vip-i", params, len(curves), curves,
                 list(range(len(curves))), [1.0] * len(curves), [], False)  # fmt: skip


class Ctx:
    def __init__(self, exps):
        self.exps = exps

    def exp(self, key):
        return self.exps.get(key)

    def config(self, key):
        return f"configs/{key}.yaml"


def test_the_first_balanced_evaluation_of_each_25_Ns_trial_and_never():
    pts = [
        point("a", {"plant.force_norm": 25.0}, [[0, 1, 1], [0, 0, 0.5]]),
        point("b", {"plant.force_norm": 10.0}, [[1, 1, 1]]),  # not 25 N s: left out
        point("c", {"plant.force_norm": "25.0"}, [[0, 0, 1]]),  # params are logged as text
    ]
    assert first_balanced(pts) == [("a", 600.0, 1200.0), ("a", None, 1200.0), ("c", 1200.0, 1200.0)]


def test_the_paragraph_compares_them_with_the_budget_a_direction():
    fig5b = Experiment("5b", "c", [point("VIP-I", {"plant.n_forces": 16, "episodes": 16000}, [])])
    single = Experiment("s", "c", [point("x", {"plant.force_norm": 25}, [[0, 1, 1], [0, 0, 0]])])
    text = per_direction_text(Ctx({"5b": fig5b, "single": single}))
    assert "16,000 episodes over 16 directions are 1,000 a direction" in text
    assert "first balanced in 1 of them (median 600 episodes), within 1,000 episodes in 1" in text
    assert "| `configs/single.yaml` x | never | 1,200 |" in text
    assert per_direction_text(Ctx({"single": single})) == ""  # no Figure 5b run
