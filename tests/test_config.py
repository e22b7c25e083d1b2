"""Config schema and validation: every bad config stops before any work, naming file, key, value."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from sweep import config as cfg
from sweep import schema
from sweep.trial import trial_seeds
from tests.conftest import ROOT, run_cli

BASE = {
    "name": "t",
    "trials": 2,
    "plant": {"name": "cannon"},
    "learner": {"name": "vip-i", "hyper": {"n_act": 5, "P_z": 10}},
    "budget": {"episodes": 20},
    "evaluation": {"every": 10, "n_eval": 3},
}


def write(tmp_path: Path, data: dict | str) -> Path:
    path = tmp_path / "c.yaml"
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def with_(**changes) -> dict:
    data = yaml.safe_load(yaml.safe_dump(BASE, sort_keys=False))
    for dotted, value in changes.items():
        node = data
        *parents, last = dotted.split("__")
        for part in parents:
            node = node.setdefault(part, {})
        node[last] = value
    return data


def test_sweep_grid_and_projection_mapping(tmp_path):
    data = with_(sweep={"projection": ["I", "M"], "n_act": [5, 10], "N": [100, 1000]})
    config = cfg.load(write(tmp_path, data))
    assert len(config.points) == 8
    assert {p.learner for p in config.points} == {"vip-i", "vip-m"}
    first = config.points[0]
    assert first.assignment == {"projection": "I", "n_act": 5, "N": 100}
    assert first.hyper == {"n_act": 5.0, "P_z": 10.0, "N": 100}
    assert len({config.point_key(p) for p in config.points}) == 8
    assert config.trials == 2 and config.seed == 0


def test_variants_cross_the_sweep_and_keep_their_own_hyperparameters(tmp_path):
    data = with_(
        variants={
            "VIP-I": {"learner": "vip-i", "hyper": {"n_act": 5}},
            "CRKR": {"learner": "crkr", "hyper": {"lam": 0.5}, "sweep": {"N": [50]}},
        },
        learner=None,
    )
    data.pop("learner")
    config = cfg.load(write(tmp_path, data))
    labels = [p.label for p in config.points]
    assert labels == ["VIP-I", "CRKR N=50"]
    assert config.points[1].hyper == {"lam": 0.5, "N": 50}


def test_1e5_is_a_float_and_overrides_apply(tmp_path):
    path = write(tmp_path, with_(sweep={"P_z": [10, 300, "PLACEHOLDER"]}))
    path.write_text(path.read_text().replace("PLACEHOLDER", "1e5"))
    config = cfg.load(path, ["trials=3", "budget.episodes=40", "sweep.n_act=[5, 7]"])
    assert sorted({p.hyper["P_z"] for p in config.points}) == [10.0, 300.0, 100000.0]
    assert config.trials == 3 and config.points[0].episodes == 40
    assert len(config.points) == 6


def test_situations_per_batch_is_part_of_the_point_only_where_set(tmp_path):
    """Unset, the point (and so its key and its trials in the store) is what it was before
    the option existed; set, in the budget or swept, it is another point."""
    plain = cfg.load(write(tmp_path, with_(budget__batch_size=10)))
    assert "situations_per_batch" not in plain.points[0].spec()
    assert plain.point_key(plain.points[0]) == schema.digest(
        {"seed": 0, **plain.points[0].resolved()}
    )
    one = cfg.load(write(tmp_path, with_(budget__batch_size=10, budget__situations_per_batch=1)))
    assert one.points[0].spec()["situations_per_batch"] == 1
    assert one.point_key(one.points[0]) != plain.point_key(plain.points[0])
    swept = cfg.load(
        write(tmp_path, with_(budget__batch_size=10, sweep={"budget.situations_per_batch": [1, 5]}))
    )
    assert [p.situations_per_batch for p in swept.points] == [1, 5]
    assert swept.point_key(swept.points[0]) == one.point_key(one.points[0])


def test_the_ramp_is_part_of_the_point_only_where_set_and_a_half_ramp_names_its_key(tmp_path):
    plain = cfg.load(write(tmp_path, with_()))
    assert "ramp_from" not in plain.points[0].spec()
    ramped = cfg.load(write(tmp_path, with_(budget__ramp_from=0.6, budget__ramp_episodes=10)))
    spec = ramped.points[0].spec()
    assert (spec["ramp_from"], spec["ramp_episodes"]) == (0.6, 10)
    assert ramped.point_key(ramped.points[0]) != plain.point_key(plain.points[0])
    swept = cfg.load(
        write(tmp_path, with_(sweep={"budget.ramp_from": [0.6, 1], "budget.ramp_episodes": [10]}))
    )
    assert [p.ramp_from for p in swept.points] == [0.6, 1.0]
    assert swept.points[0].label == "vip-i ramp_from=0.6 ramp_episodes=10"
    assert swept.point_key(swept.points[0]) == ramped.point_key(ramped.points[0])
    path = write(tmp_path, with_(sweep={"budget.ramp_from": [0.6]}))
    with pytest.raises(cfg.ConfigError) as err:
        cfg.load(path)
    assert "sweep.budget.ramp_from" in str(err.value) and "go together" in str(err.value)
    assert str(path) in str(err.value)
    with pytest.raises(cfg.ConfigError, match=r"budget.ramp_from.*\(0, 1\]"):
        cfg.load(write(tmp_path, with_(budget__ramp_from=0, budget__ramp_episodes=10)))


def test_a_hidden_context_is_part_of_the_point_only_where_set_and_must_be_a_bool(tmp_path):
    plain = cfg.load(write(tmp_path, with_()))
    assert "hide_context" not in plain.points[0].spec() and not plain.points[0].hide_context
    hidden = cfg.load(write(tmp_path, with_(budget__hide_context=True)))
    assert hidden.points[0].spec()["hide_context"] is True
    assert hidden.point_key(hidden.points[0]) != plain.point_key(plain.points[0])
    swept = cfg.load(write(tmp_path, with_(sweep={"budget.hide_context": [False, True]})))
    assert [p.hide_context for p in swept.points] == [False, True]
    assert swept.point_key(swept.points[0]) == plain.point_key(plain.points[0])
    assert swept.point_key(swept.points[1]) == hidden.point_key(hidden.points[0])
    assert not swept.warnings  # the two points run differently
    path = write(tmp_path, with_(sweep={"budget.hide_context": ["yes"]}))
    with pytest.raises(cfg.ConfigError) as err:
        cfg.load(path)
    assert err.value.key == "sweep.budget.hide_context" and "true or false" in err.value.reason
    assert str(path) in str(err.value) and "yes" in str(err.value)


def test_hiding_the_context_from_a_learner_of_one_plan_is_flagged(tmp_path):
    """CMA-ES ignores the situations, so its hidden and shown runs are the same trials."""
    sweep = {"budget.hide_context": [False, True]}
    one_plan = cfg.load(write(tmp_path, with_(learner={"name": "cmaes"}, sweep=sweep)))
    (warning,) = one_plan.warnings
    assert "sweep.budget.hide_context" in warning and "ignores the situations" in warning


def test_a_plant_option_added_later_is_part_of_the_point_only_where_set(tmp_path):
    """``torque_scale`` (plants' ``added_later``): unset, a 4-link point's key is what it was
    before the option existed; set, it is another point; a bad value stops the load naming
    the file, the key and the value."""
    four = {"plant__name": "four_link", "budget__batch_size": 2}
    plain = cfg.load(write(tmp_path, with_(**four)))
    resolved = plain.points[0].resolved()["plant_options"]
    assert "torque_scale" not in resolved and "force_noise" in resolved
    strong = cfg.load(write(tmp_path, with_(**four, plant__options={"torque_scale": 1.25})))
    assert strong.points[0].resolved()["plant_options"]["torque_scale"] == 1.25
    assert strong.point_key(strong.points[0]) != plain.point_key(plain.points[0])
    path = write(tmp_path, with_(**four, plant__options={"torque_scale": -1}))
    with pytest.raises(cfg.ConfigError) as err:
        cfg.load(path)
    assert err.value.key == "plant.options" and "torque_scale" in err.value.reason
    assert str(path) in str(err.value) and "-1" in str(err.value)


def test_a_set_that_a_variant_or_an_axis_shadows_is_said_and_not_applied(tmp_path, caplog):
    """``--set budget.episodes=...`` did not reach a variant sweeping its own
    ``budget.episodes``, silently; now it says where it does not reach (the variant's own
    setting defines it and stays), and says nothing where it reaches every point."""
    data = with_(
        sweep={"n_act": [5, 7]},
        variants={
            "plain": {},
            "short": {"sweep": {"budget.episodes": [10]}},
            "wide": {"hyper": {"P_z": 300}},
        },
    )
    path = write(tmp_path, data)
    overrides = ["budget.episodes=40", "learner.hyper.P_z=20", "learner.hyper.n_act=3"]
    config = cfg.load(path, overrides)
    episodes = {p.label: p.episodes for p in config.points}
    assert episodes["plain n_act=5"] == 40 and episodes["short n_act=5 episodes=10"] == 10
    said = [w for w in config.warnings if w.startswith("--set")]
    assert said == [
        "--set budget.episodes=40 does not reach 1 place(s) whose own setting their points "
        "keep: variant 'short' (sweep budget.episodes: [10])",
        "--set learner.hyper.P_z=20 does not reach 1 place(s) whose own setting their points "
        "keep: variant 'wide' (hyper.P_z: 300)",
        "--set learner.hyper.n_act=3 does not reach 1 place(s) whose own setting their points "
        "keep: the sweep's axis n_act [5, 7]",
    ]
    assert all(w in caplog.text for w in said) and str(path) in caplog.text
    assert not [w for w in cfg.load(path, ["trials=1"]).warnings if w.startswith("--set")]
    # only the variants that will run (--only), and a variant's own null is its setting
    only = cfg.load(path, ["budget.episodes=40"], only=["plain", "wide"])
    assert not [w for w in only.warnings if w.startswith("--set")]
    data["variants"]["wide"]["projection"] = "M"
    said = [w for w in cfg.load(write(tmp_path, data), ["learner.projection=I"]).warnings]
    assert (
        "--set learner.projection=I does not reach 1 place(s) whose own setting their "
        "points keep: variant 'wide' (projection: 'M')" in said
    )
    data["variants"]["plain"] = {"hyper": {"P_z": None}}
    assert "variant 'plain' (hyper.P_z: None)" in cfg.shadowed(data, "learner.hyper.P_z")


def test_point_key_ignores_trials_but_not_the_seed(tmp_path):
    a = cfg.load(write(tmp_path, with_()))
    b = cfg.load(write(tmp_path, with_(trials=7)))
    c = cfg.load(write(tmp_path, with_(seed=1)))
    assert a.point_key(a.points[0]) == b.point_key(b.points[0]) != c.point_key(c.points[0])


BAD = [
    ({"trialz": 3}, "trialz", "unknown key"),
    ({"trials": "many"}, "trials", "integer"),
    ({"trials": 0}, "trials", "integer >= 1"),
    ({"plant__name": "moon"}, "plant.name", "unknown plant"),
    ({"plant__colour": "red"}, "plant.colour", "unknown key"),
    ({"learner__name": "sgd"}, "learner", "unknown learner"),
    ({"learner__hyper__n_act": 0}, "learner.hyper.n_act", "n_act must be a positive number"),
    ({"learner__hyper__n_act": -3}, "learner.hyper.n_act", "n_act must be a positive number"),
    ({"learner__hyper__N": 3}, "learner.hyper.N", "must be >= n_act"),
    ({"learner__hyper__foo": 1}, "learner.hyper.foo", "no hyperparameter 'foo'"),
    (
        {"learner__hyper": {"policy_var_min": 0.5, "policy_var_max": 0.1}},
        "learner.hyper.policy_var_min",
        "policy_var_min must be <= policy_var_max, got 0.5 > 0.1",
    ),  # fmt: skip
    ({"learner__hyper__learn_sigma": "yes"}, "learner.hyper.learn_sigma", "true or false"),
    ({"learner__hyper__P_z": "big"}, "learner.hyper.P_z", "must be a number"),
    ({"learner__hyper__N": 10.5}, "learner.hyper.N", "must be an integer"),
    ({"sweep": {"n_act": [5, 0]}}, "sweep.n_act", "n_act must be a positive number"),
    ({"sweep": {"N": [1]}}, "sweep.N", "must be >= n_act"),
    ({"sweep": {"n_act": 5}}, "sweep.n_act", "non-empty list"),
    ({"sweep": {"projection": ["I", "X"]}}, "sweep.projection", "I or M"),
    (
        {"learner__name": "crkr", "learner__hyper": {}, "sweep": {"projection": ["I"]}},
        "sweep.projection",
        "has no projection",
    ),  # fmt: skip
    ({"budget__episodes": 0}, "budget.episodes", "integer >= 1"),
    ({"budget__situations_per_batch": 0}, "budget.situations_per_batch", "integer >= 1"),
    ({"budget__situations_per_batch": 2}, "budget.situations_per_batch", "<= budget.batch_size"),
    (
        {"budget__batch_size": 2, "sweep": {"budget.situations_per_batch": [1, 3]}},
        "sweep.budget.situations_per_batch",
        "<= budget.batch_size",
    ),
    ({"evaluation__every": 0}, "evaluation.every", "integer >= 1"),
    ({"plant__options": {"max_wind": -1.0}}, "plant.options", "positive"),
]


@pytest.mark.parametrize(("changes", "key", "reason"), BAD, ids=[b[1] for b in BAD])
def test_bad_configs_name_file_key_and_value(tmp_path, changes, key, reason):
    path = write(tmp_path, with_(**changes))
    with pytest.raises(cfg.ConfigError) as info:
        cfg.load(path)
    err = info.value
    assert err.path == str(path)
    assert err.key == key, str(err)
    assert reason in err.reason, str(err)
    assert str(path) in str(err) and f"'{key}'" in str(err)


def test_not_yaml_and_missing_file(tmp_path):
    with pytest.raises(cfg.ConfigError, match="not valid YAML"):
        cfg.load(write(tmp_path, "a: [1, 2"))
    with pytest.raises(cfg.ConfigError, match="no such file"):
        cfg.load(tmp_path / "nope.yaml")


def test_cli_exits_2_before_any_work(tmp_path):
    path = write(tmp_path, with_(learner__hyper__n_act=0))
    out = run_cli(["run", str(path)], cwd=tmp_path, timeout=120)
    assert out.returncode == 2, out.stderr
    assert str(path) in out.stderr and "learner.hyper.n_act" in out.stderr and "0" in out.stderr
    assert not (tmp_path / "mlflow.db").exists()  # nothing was started or written
    out = run_cli(
        ["run", str(path), "--set", "learner.hyper.n_act=5", "--set", "bogus=1"], tmp_path
    )
    assert out.returncode == 2 and "'bogus'" in out.stderr


@pytest.mark.parametrize("path", sorted((ROOT / "configs").glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_configs_validate(path):
    config = cfg.load(path)  # builds every plant and learner once
    assert config.points
    if path.stem.endswith("_smoke"):
        full = ROOT / "configs" / (path.stem[: -len("_smoke")] + ".yaml")
        assert full.exists(), f"{path.name} is the smoke variant of nothing"
        assert config.trials <= 3


def test_every_experiment_of_the_paper_has_a_config_and_a_smoke_variant():
    names = {p.stem for p in (ROOT / "configs").glob("*.yaml")}
    for stem in ["cannon_fig3", "two_link_fig4a", "two_link_fig4b", "two_link_fig5a",
                 "four_link_fig5b", "sweep_cannon"]:  # fmt: skip
        assert stem in names and f"{stem}_smoke" in names


def test_trial_seeds_depend_only_on_base_seed_and_index():
    seeds = [trial_seeds(0, i) for i in range(20)]
    assert seeds == [trial_seeds(0, i) for i in range(20)]
    flat = [s["learner_seed"] for s in seeds] + [s["env_seed"] for s in seeds]
    assert len(set(flat)) == 40
    assert trial_seeds(1, 0) != trial_seeds(0, 0)


VARIANTS = {
    "VIP-I": {"learner": "vip-i", "hyper": {"n_act": 5}},
    "CRKR": {"learner": "crkr", "hyper": {"lam": 0.5}},
}


@pytest.mark.parametrize(
    ("learner", "key", "value", "reason"),
    [
        ("nope", "learner", "nope", "unknown learner"),
        ({"name": "nope"}, "learner", "nope", "unknown learner"),
        ({"name": "vip-i", "hyper": {"n_act": 0}}, "learner.hyper.n_act", 0, "positive"),
        ({"name": "vip-i", "hyper": {"bogus": 1}}, "learner.hyper.bogus", 1, "no hyperparameter"),
        ({"name": "crkr", "projection": "I"}, "learner.projection", "I", "has no projection"),
    ],
)
def test_keys_a_variant_overrides_are_still_validated(tmp_path, learner, key, value, reason):
    data = with_(variants=VARIANTS)
    data["learner"] = learner
    path = write(tmp_path, data)
    with pytest.raises(cfg.ConfigError) as info:
        cfg.load(path)
    err = info.value
    assert (err.path, err.key, err.value) == (str(path), key, value), str(err)
    assert reason in err.reason, str(err)


def test_top_level_plant_options_a_variant_overrides_are_still_validated(tmp_path):
    data = with_(plant__options={"max_wind": -1.0})
    data["variants"] = {"a": {"plant": {"options": {"max_wind": 0.5}}}}
    with pytest.raises(cfg.ConfigError, match="max_wind") as info:
        cfg.load(write(tmp_path, data))
    assert info.value.key == "plant.options"


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n"])
def test_an_empty_file_says_it_is_empty(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(cfg.ConfigError, match="the file is empty") as info:
        cfg.load(path)
    assert info.value.path == str(path) and info.value.key == "<file>"


def test_a_swept_key_that_cannot_matter_is_flagged(tmp_path, caplog):
    # N beyond the samples the budget produces, P_z at M-projection points
    data = with_(sweep={"projection": ["I", "M"], "P_z": [10, 300], "N": [100, 1000]})
    with caplog.at_level("WARNING", logger="sweep.config"):
        config = cfg.load(write(tmp_path, data))
    assert len(config.points) == 8
    text = "\n".join(config.warnings)
    assert len(config.warnings) == 2, text
    assert "sweep.N cannot matter" in text and "budget.episodes = 20" in text
    assert "sweep.P_z cannot matter" in text and "used only with projection I, not by vip-m" in text
    assert all(w in caplog.text for w in config.warnings)  # logged, so the CLI shows them
    # where every value matters, nothing is flagged
    data = with_(sweep={"N": [10, 20]}, learner__hyper={"n_act": 5})
    assert cfg.load(write(tmp_path, data)).warnings == []


@pytest.mark.parametrize("path", sorted((ROOT / "configs").glob("*.yaml")), ids=lambda p: p.name)
def test_every_swept_key_of_the_shipped_configs_matters(path):
    assert cfg.load(path, dry_run=False).warnings == []


def test_no_regex_or_signature_guessing_left_in_the_config_modules():
    for name in ("config", "loading", "schema", "expansion", "effect"):
        text = (ROOT / "sweep" / f"{name}.py").read_text()
        assert "inspect" not in text and "re.findall" not in text, name
        assert len(text.splitlines()) < 400, name


@pytest.mark.parametrize("path", sorted((ROOT / "configs").glob("*.yaml")), ids=lambda p: p.name)
def test_a_config_round_trips_through_yaml_and_its_learners(path):
    import plants
    import vip

    config = cfg.load(path, dry_run=False)
    again = cfg.validate(
        yaml.safe_load(yaml.safe_dump(config.raw, sort_keys=False)), path, dry_run=False
    )
    assert [again.point_key(p) for p in again.points] == [
        config.point_key(p) for p in config.points
    ]
    for point in config.points:
        plant = plants.make(point.plant, **point.plant_options)
        learner = vip.make_learner(
            point.learner, context_dim=plant.context_dim, param_dim=plant.param_dim, **point.hyper
        )
        got = {k: v for k, v in learner.get_params().items() if k != "projection"}
        assert schema.keyed_hyper(point.learner, got) == point.resolved()["hyper"], point.label
        assert learner.clone().get_params() == learner.get_params()
