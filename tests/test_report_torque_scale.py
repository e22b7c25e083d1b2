"""``sweep.report_torque_scale``: Figure 5b-start's lines on a robot with larger torque limits
get a section of their own and stay out of the rows and checks of our robot."""

from __future__ import annotations

from sweep import report_context, report_single_push, report_torque_scale
from sweep.report_data import Experiment, Point
from sweep.report_lines import Context

VIP = "VIP-I N 3000"
CMA = "CMA-ES 25 N s"
ONE = "VIP-I 1 direction"
STRONG = " torque x1.25"


def point(variant, learner, params, finals, costs):
    """A 5b-start point whose trials end at balanced fractions ``finals`` and ``costs``."""
    curves = [
        {"episodes": [0, 600], "cost": [30000.0, c], "metrics": {"success": [0.0, s]}}
        for s, c in zip(finals, costs, strict=True)
    ]
    params = {"plant": "four_link", "plant.start_kp": "0.7", "episodes": 60000, **params}
    n = len(curves)
    return Point("fig5b-four-link-start", variant + " label", variant, learner, params, n,
                 curves, list(range(n)), [60.0] * n, ["c0ffee00"] * n, False)  # fmt: skip


def counted(*balanced):
    return [{"balanced": b, "of": 16, "which": list(range(b))} for b in balanced]


POINTS = [
    point(VIP, "vip-i", {}, [0.1, 0.2, 0.1], [25000, 24000, 26000]),
    point(VIP + STRONG, "vip-i", {"plant.torque_scale": "1.25"}, [1.0, 0.9], [900, 1100]),
    point(CMA, "cmaes", {}, [0.0, 0.1], [21000, 20000]),
    point(CMA + STRONG, "cmaes", {"plant.torque_scale": "1.25"}, [0.3, 0.2], [9000, 9500]),
    point(
        ONE + STRONG, "vip-i", {"plant.torque_scale": "1.25", "plant.n_forces": "1"}, [1.0], [5e3]
    ),
]
COUNTS = {
    VIP + " label": counted(3, 2, 3),
    VIP + STRONG + " label": counted(16, 15),
    CMA + " label": counted(1, 1),
    CMA + STRONG + " label": counted(5, 4),
    ONE + STRONG + " label": [{"balanced": 1, "of": 1, "which": [0]}],  # its twin not run
}


class Reader:
    def __init__(self, exp):
        self.exp = exp

    def experiment(self, name):
        return self.exp if name == self.exp.name else None


def ctx(tmp_path, monkeypatch):
    exp = Experiment("fig5b-four-link-start", "c", POINTS)
    for module in (report_torque_scale, report_single_push, report_context):
        monkeypatch.setattr(module, "exact_counts", lambda ctx, key="5b": COUNTS)
    return Context(reader=Reader(exp), out=tmp_path, png_dir="")


def test_a_point_on_another_robot_is_known_by_its_logged_torque_scale():
    scales = [report_torque_scale.torque_scale(p) for p in POINTS]
    assert scales == [None, "1.25", None, "1.25", "1.25"]
    exp = Experiment("e", "c", POINTS[:4])
    assert report_torque_scale.set_apart_labels(exp) == {
        VIP + STRONG + " label",
        CMA + STRONG + " label",
    }
    assert report_torque_scale.set_apart_labels(None) == set()
    hidden = point("h", "vip-i", {"hide_context": "True"}, [0.0], [1.0])  # on our robot
    assert report_torque_scale.set_apart(hidden.params)
    assert report_torque_scale.set_apart_labels(Experiment("e", "c", [hidden])) == {"h label"}
    ones = point("x", "vip-i", {"plant.torque_scale": "[1, 1.0, 1, 1]"}, [0.0], [1.0])
    assert report_torque_scale.torque_scale(ones) is None  # our robot, written out


def test_each_stronger_robot_line_stands_beside_its_line_on_ours(tmp_path, monkeypatch):
    c = ctx(tmp_path, monkeypatch)
    text = report_torque_scale.robot_section(c)
    assert f"| `{VIP + STRONG}` | x1.25 | 15.5 [15, 16] of 16 (2 trials) | 3 [2, 3] of 16" in text
    assert f"| `{CMA + STRONG}` | x1.25 | 4.5 [4, 5] of 16 (2 trials) | 1 [1, 1] of 16" in text
    assert "x1.25 against ours" in text and "stronger robot against our robot" in text
    # a line of 1 direction: in the table, of 1, not in the summary's row of 16
    assert f"| `{ONE + STRONG}` | x1.25 | 1 [1, 1] of 1 (1 trial) | - |" in text
    (summary,) = c.rows
    assert summary["figure"] == "5b (robot)"
    assert summary["ours"].endswith(
        f"{VIP + STRONG}: 15.5 (2) vs 3 (3); {CMA + STRONG}: 4.5 (2) vs 1 (2)"
    )
    assert (
        summary["check"]
        == f">= 90 % of the 16 (counted), VIP: yes: {VIP + STRONG} (15.5 of 16, 2 trials)"
    )
    empty = Experiment("fig5b-four-link-start", "c", [POINTS[0], POINTS[2]])
    assert report_torque_scale.robot_section(Context(Reader(empty), tmp_path, "")) == ""


def test_our_robots_rows_and_checks_leave_the_stronger_robot_out(tmp_path, monkeypatch):
    """Without the exclusion the 5b (start) check would say yes for the x1.25 line's 15.5 of
    16, and its best lines and the context's 25 N s row would be the stronger robot's."""
    c = ctx(tmp_path, monkeypatch)
    text = report_single_push.figure_5b_start(c)
    (start,) = c.rows
    assert start["figure"] == "5b (start)"
    assert STRONG not in start["ours"] and start["check"] == ">= 90 % of the 16 (counted): **no**"
    assert f"{VIP + STRONG}, stiff start" in text  # the section's table has every line
    names = [e.name for e in report_context.entries(c)]
    assert names == [VIP, CMA]


def test_a_line_with_the_push_hidden_stands_beside_the_shown_line_and_one_plan_cma_es(
    tmp_path, monkeypatch
):
    """ "push hidden" (``budget.hide_context``): no line on our robot; the how-sure table sets
    it beside the same line with the push shown and beside one-plan CMA-ES, on its robot."""
    hidden = VIP + " push hidden" + STRONG
    params = {"plant.torque_scale": "1.25", "hide_context": "True"}
    extra = point(hidden, "vip-i", params, [0.6, 0.7], [8000, 8500])
    monkeypatch.setattr(report_torque_scale, "exact_counts", lambda ctx, key="5b": {
        **COUNTS, hidden + " label": counted(10, 11)})  # fmt: skip
    exp = Experiment("fig5b-four-link-start", "c", [*POINTS, extra])
    c = Context(reader=Reader(exp), out=tmp_path, png_dir="")
    text = report_torque_scale.robot_section(c)
    assert f"| `{hidden}` | x1.25 | 10.5 [10, 11] of 16 (2 trials) | - |" in text
    assert "push hidden against the other line" in text
    shown = text.split("hidden against shown (x1.25)", 1)[1].split("\n", 1)[0]
    assert f"`{hidden}` 8.25e+03 (2)" in shown and f"`{VIP + STRONG}` 1e+03 (2)" in shown
    plan = text.split("VIP one plan against CMA-ES one plan (x1.25)", 1)[1].split("\n", 1)[0]
    assert f"`{CMA + STRONG}` 9.25e+03 (2)" in plan
    assert CMA + " " not in plan.replace(CMA + STRONG, "")  # not the line on our robot
    assert f"{hidden}: 10.5 (2) (push hidden: one plan)" in c.rows[0]["ours"]
    assert hidden not in c.rows[0]["check"]  # the check is about pi(w | s0)
    assert "situations hidden from the learner" in c.rows[0]["budget"]


def test_a_line_with_the_push_hidden_on_our_robot_stays_out_of_our_robots_rows(
    tmp_path, monkeypatch
):
    """One plan learned by VIP is not Figure 5b's pi(w | s0): not a contextual line of the
    context section, not one of the 5b (start) check's lines."""
    hidden = point("VIP-I push hidden", "vip-i", {"hide_context": "True"}, [1.0], [500])
    counts = {**COUNTS, "VIP-I push hidden label": counted(16)}
    for module in (report_torque_scale, report_single_push, report_context):
        monkeypatch.setattr(module, "exact_counts", lambda ctx, key="5b": counts)
    c = Context(Reader(Experiment("fig5b-four-link-start", "c", [*POINTS, hidden])), tmp_path, "")
    assert [e.name for e in report_context.entries(c)] == [VIP, CMA]
    report_single_push.figure_5b_start(c)
    assert c.rows[0]["check"] == ">= 90 % of the 16 (counted): **no**"


def paired(tmp_path, monkeypatch, extra, name):
    """The robot section with ``extra`` points, and the how-sure row ``name`` (x1.25), which
    must appear once."""
    monkeypatch.setattr(report_torque_scale, "exact_counts", lambda ctx, key="5b": COUNTS)
    exp = Experiment("fig5b-four-link-start", "c", [*POINTS, *extra])
    text = report_torque_scale.robot_section(Context(Reader(exp), tmp_path, ""))
    assert text.count(f"{name} (x1.25)") == 1
    return text, text.split(f"{name} (x1.25)", 1)[1].split("\n", 1)[0]


def test_two_hidden_lines_that_differ_in_one_hyperparameter_stand_side_by_side(
    tmp_path, monkeypatch
):
    """ "sigma2 0.005 ... push hidden" against "sigma2 0.002 ... push hidden": the larger
    value first, once; a hidden line that also differs in the plant is not paired."""
    base = {"plant.torque_scale": "1.25", "hide_context": "True"}
    wide = VIP + " wide push hidden" + STRONG
    narrow = VIP + " push hidden" + STRONG
    other_push = VIP + " 20 N s push hidden" + STRONG
    extra = [
        point(wide, "vip-i", {**base, "init_action_var": "0.005"}, [0.6, 0.7], [7000, 7400]),
        point(narrow, "vip-i", {**base, "init_action_var": "0.002"}, [0.5, 0.4], [8000, 9000]),
        point(other_push, "vip-i", {**base, "init_action_var": "0.001",
                                    "plant.force_norm": "20"}, [0.9], [3000]),
    ]  # fmt: skip
    text, pair = paired(tmp_path, monkeypatch, extra, "init_action_var 0.005 against 0.002")
    assert f"`{wide}` 7.2e+03 (2)" in pair and f"`{narrow}` 8.5e+03 (2)" in pair
    assert "against 0.001" not in text and "0.002 against" not in text
    # both sides have the push hidden: a table of its own, not the "push hidden" side's
    table = text.split("the first line against the second line, how sure", 1)[1]
    assert "| comparison | the first line | the second line |" in table
    assert "init_action_var 0.005 against 0.002 (x1.25)" in table.split("\n\n")[1]
    assert (
        "init_action_var 0.005 against 0.002"
        not in text.split("push hidden against", 1)[1].split("the first line against", 1)[0]
    )


def test_a_hidden_line_that_sets_an_option_stands_beside_the_one_that_leaves_it_unset(
    tmp_path, monkeypatch
):
    """ "C_0 bounded ... push hidden" sets ``c0_growth_max``, which the older line did not
    log (declared later): the set line first, once, against "unset"."""
    base = {"plant.torque_scale": "1.25", "hide_context": "True", "init_action_var": "0.002"}
    bounded = VIP + " C_0 bounded push hidden" + STRONG
    plain = VIP + " push hidden" + STRONG
    extra = [
        point(bounded, "vip-i", {**base, "c0_growth_max": "1.0"}, [0.6, 0.7], [7000, 7400]),
        point(plain, "vip-i", base, [0.5, 0.4], [8000, 9000]),
    ]
    text, pair = paired(tmp_path, monkeypatch, extra, "c0_growth_max 1.0 against unset")
    assert f"`{bounded}` 7.2e+03 (2)" in pair and f"`{plain}` 8.5e+03 (2)" in pair
    assert "against 1.0" not in text and "None" not in text


def test_shown_lines_stand_beside_one_plan_cma_es_and_beside_each_other(tmp_path, monkeypatch):
    """With the push shown: VIP's pi(w | s0) beside one-plan CMA-ES on its robot, in a table
    of its own (CMA-ES not beside itself); two shown lines that differ in ``use_rho`` alone
    side by side, ``True`` first, the row saying "push shown"."""
    base = {"plant.torque_scale": "1.25", "N": "3000"}
    with_rho = VIP + " 3000" + STRONG
    no_rho = VIP + " 3000 no rho" + STRONG
    extra = [
        point(with_rho, "vip-i", {**base, "use_rho": "True"}, [0.3, 0.4], [8000, 9000]),
        point(no_rho, "vip-i", {**base, "use_rho": "False"}, [0.6, 0.7], [7000, 7400]),
    ]
    text, pair = paired(tmp_path, monkeypatch, extra, "use_rho True against False, push shown")
    assert f"`{with_rho}` 8.5e+03 (2)" in pair and f"`{no_rho}` 7.2e+03 (2)" in pair
    assert "False against True" not in text
    table = text.split("VIP, push shown against one-plan CMA-ES, how sure", 1)[1]
    rows = table.split("\n\n")[1]
    assert f"contextual VIP against CMA-ES one plan (x1.25) | `{VIP + STRONG}`" in rows
    assert {r.count("|") for r in rows.splitlines()} == {8}  # no "|" inside a cell
    assert f"`{no_rho}` 7.2e+03 (2) | `{CMA + STRONG}` 9.25e+03 (2)" in rows
    assert f"`{ONE + STRONG}`" not in rows  # one direction: other plant options
    assert f"| `{CMA + STRONG}` 9.25e+03 (2) | `{CMA + STRONG}`" not in text
    settings = text.split("the first line against the second line, how sure", 1)[1]
    assert "use_rho True against False, push shown (x1.25)" in settings.split("\n\n")[1]
