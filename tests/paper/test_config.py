"""The config's `paper:` section: the settings, hands and objects of the tables, each setting's
optimiser settings, and errors that name the file and the field."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from cedex.errors import InputError
from cedex.paper.config import SETTINGS, paper_plan

REPO = Path(__file__).resolve().parents[2]
SPLITS = {"cube_s": "test", "sphere_s": "test", "cube_m": "train"}


def _config(**paper):
    return {"seed": 3, "device": "cpu", "hands": ["barrett", "allegro"], "optimize": {"n_init": 4, "top_k": 2},
            "paper": paper}


def test_defaults_every_setting_on_the_test_split():
    plan = paper_plan(_config(), SPLITS)
    assert plan.settings == tuple(SETTINGS) and plan.objects == ("cube_s", "sphere_s") and plan.split == "test"
    assert plan.hands_of("agnostic") == plan.hands_of("paper") == ("barrett", "allegro")
    assert plan.timing_hands == ("barrett", "allegro") and plan.timing_setting() == "paper"


def test_each_setting_is_the_run_optimize_section_with_its_overrides():
    cfg = _config(ablation_hands=["allegro"], overrides={"agnostic": {"iterations": 7}})
    plan = paper_plan(cfg, SPLITS)
    assert plan.hands_of("default") == ("barrett", "allegro") and plan.hands_of("physics_spf") == ("allegro",)
    opt = {s: plan.optimize_settings(cfg, s)["optimize"] for s in plan.settings}
    assert opt["default"] == {"n_init": 4, "top_k": 2, "seed": 3, "device": "cpu"}  # the run's, as `all` writes it
    assert opt["paper"] == {**opt["default"], "alignment": "aligned", "physics_losses": "all", "selection": "energy"}
    assert opt["agnostic"] == {**opt["default"], "alignment": "agnostic", "physics_losses": "all",
                               "selection": "energy", "iterations": 7}
    assert opt["physics_none"]["physics_losses"] == "none" and opt["physics_none"]["selection"] == "energy"
    # changing one setting's overrides changes that setting's settings file only
    cfg2 = _config(ablation_hands=["allegro"], overrides={"agnostic": {"iterations": 9}})
    opt2 = {s: paper_plan(cfg2, SPLITS).optimize_settings(cfg2, s)["optimize"] for s in plan.settings}
    assert [s for s in plan.settings if opt[s] != opt2[s]] == ["agnostic"]


def test_objects_by_id_and_subsets():
    plan = paper_plan(_config(objects=["cube_m"], settings=["paper", "agnostic"], timing={"enabled": False}), SPLITS)
    assert plan.objects == ("cube_m",) and plan.split is None and plan.settings == ("paper", "agnostic")
    assert plan.timing_hands == ()


@pytest.mark.parametrize("paper, field, expected", [
    ({"objects": ["mug"]}, "paper.objects", "object ids of the list"),
    ({"ablation_hands": ["shadow"]}, "paper.ablation_hands", "hands of config 'hands'"),
    ({"timing": {"hands": ["leap"]}}, "paper.timing.hands", "hands of config 'hands'"),
    ({"split": "train", "objects": None}, None, None),
    ({"overrides": {"agnostic": {"top_k": 9}}}, "paper.overrides.agnostic.top_k", "at most n_init (4)"),
    ({"overrides": {"paper": {"colour": 1}}}, "paper.overrides.paper.colour", "one of the keys"),
])
def test_errors_name_the_file_and_field(tmp_path, paper, field, expected):
    f = tmp_path / "run.yaml"
    cfg = _config(**paper)
    f.write_text(yaml.safe_dump(cfg))
    if field is None:  # a valid variant
        assert paper_plan(cfg, SPLITS, [f]).objects == ("cube_m",)
        return
    with pytest.raises(InputError, match=re.escape(expected)) as e:
        paper_plan(cfg, SPLITS, [f])
    assert e.value.file == str(f) and e.value.field == field


def test_empty_split_is_an_error_where_the_split_is_set(tmp_path):
    with pytest.raises(InputError, match="a split with objects"):
        paper_plan(_config(split="test"), {"cube_m": "train"})  # the split asked for explicitly


def test_shipped_paper_config_is_an_overlay_with_its_own_results():
    cfg = yaml.safe_load((REPO / "config" / "paper.yaml").read_text())
    assert cfg["results"] != "results"  # never mixes files with the default run
    assert set(cfg["paper"]) <= {"split", "objects", "ablation_hands", "settings", "overrides", "timing"}


def test_shipped_default_tables_config_runs_the_default_runs_method():
    """config/paper_default.yaml over config/config.yaml: Table I's two settings on the default run's test
    objects and hands, its `default` setting exactly the run's optimize section (so that row is the run's
    method) and its `paper` setting the same section with the paper's selection only."""
    import csv

    from cedex.settings import run_stage_settings

    base = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    overlay = yaml.safe_load((REPO / "config" / "paper_default.yaml").read_text())
    assert set(overlay) == {"paper"}  # the run's results folder, hands and sizes
    cfg = {**base, **overlay}
    with open(REPO / base["objects"], newline="") as f:
        splits = {r["object_id"]: r["split"] for r in csv.DictReader(f, delimiter="\t")}
    plan = paper_plan(cfg, splits)
    assert plan.settings == ("default", "paper") and plan.timing_hands == ()
    assert plan.objects == tuple(sorted(o for o, s in splits.items() if s == "test")) and len(plan.objects) == 7
    assert plan.hands_of("default") == tuple(base["hands"])
    run = run_stage_settings(dict(base), "optimize")["optimize"]
    assert plan.optimize_settings(cfg, "default")["optimize"] == run
    paper = plan.optimize_settings(cfg, "paper")["optimize"]
    assert {k: v for k, v in paper.items() if run.get(k) != v} == {"alignment": "aligned", "physics_losses": "all",
                                                                   "selection": "energy"}


def test_no_test_objects_and_no_paper_section_is_no_tables():
    """A run whose list has no test objects still builds its DAG (`all`); its plan has no setting."""
    plan = paper_plan({"hands": ["allegro"]}, {"cube_m": "train"})
    assert plan.objects == () and plan.settings == () and plan.timing_hands == ()


def test_no_paper_section_is_no_tables_even_with_test_objects():
    """Without a `paper:` section the run defines no setting's rules (a large list's test objects would
    otherwise multiply the DAG's rules by the settings); an empty section is every setting."""
    assert paper_plan({"hands": ["allegro"]}, SPLITS).settings == ()
    assert paper_plan({"hands": ["allegro"], "paper": {}}, SPLITS).settings == tuple(SETTINGS)


def test_published_numbers_are_keyed_by_the_tables_settings():
    """A published number under a name no setting has would silently drop out of its table."""
    from cedex.paper import published as P
    from cedex.paper.config import TABLE3_SETTINGS, TABLE4_SETTINGS

    assert set(P.TABLE3) <= set(TABLE3_SETTINGS) and set(P.TABLE4) == set(TABLE4_SETTINGS)
