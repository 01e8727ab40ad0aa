"""``--set KEY=VALUE``: one parser for every stage command."""

import argparse

import pytest

from cedex.errors import InputError
from cedex.overrides import apply_overrides


def test_nested_keys_and_yaml_values():
    data = {"weights": {"spf": 0.02}, "iterations": 200}
    out = apply_overrides(data, ["weights.spf=0.05", "iterations=100", "new.deep.key=[1, 2]", "flag=true", "name=abc"])
    assert out is data
    assert data == {"weights": {"spf": 0.05}, "iterations": 100, "new": {"deep": {"key": [1, 2]}}, "flag": True,
                    "name": "abc"}


@pytest.mark.parametrize("item", ["iterations", "=3", "weights.=1", ".spf=1"])
def test_malformed_items_name_the_option(item):
    with pytest.raises(InputError, match=r"field '--set': expected KEY=VALUE.*got"):
        apply_overrides({}, [item])


def test_a_scalar_is_not_a_section():
    with pytest.raises(InputError, match=r"'iterations' to be a section, got the value 200"):
        apply_overrides({"iterations": 200}, ["iterations.x=1"])


def test_bad_yaml_value():
    with pytest.raises(InputError, match="a YAML value"):
        apply_overrides({}, ["k=[1, 2"])


def _args(**kw):
    base = dict(config=None, set=[], seed=None, workers=None)
    base.update(kw)
    return argparse.Namespace(**base)


@pytest.mark.parametrize("module, item, attr, value", [
    ("cedex.optimize.cli", "weights.spf=0.05", ("weights", "spf"), 0.05),
    ("cedex.contact.cli", "train.lr=5e-4", ("train", "lr"), 5e-4),
    ("cedex.human.cli", "n_init=24", ("n_init",), 24),
    ("cedex.sim.cli", "solver_iterations=77", ("solver_iterations",), 77),
])
def test_every_stage_command_uses_it(module, item, attr, value):
    """Each command applies an override and rejects an item without '=' with the same message."""
    import importlib

    cli = importlib.import_module(module)
    cfg = cli._config(_args(set=[item]))
    if isinstance(cfg, tuple):  # the sim command's (SimConfig, RobustnessConfig)
        cfg = cfg[0]
    for a in attr:
        cfg = getattr(cfg, a)
    assert cfg == value
    with pytest.raises(InputError, match=r"field '--set': expected KEY=VALUE"):
        cli._config(_args(set=[item.split("=")[0]]))


def test_an_empty_yaml_section_takes_keys():
    data = {"sim": None}
    apply_overrides(data, ["sim.solver_iterations=5"])
    assert data == {"sim": {"solver_iterations": 5}}


def test_cross_field_error_names_the_config_file(tmp_path):
    """A check across fields (top_k <= n_init) runs in the dataclass, after the file is read: its
    error still names the file that set the fields."""
    import pytest

    from cedex.errors import InputError
    from cedex.optimize.config import OptimizeConfig

    cfg = tmp_path / "opt.yaml"
    cfg.write_text("optimize:\n  n_init: 2\n  top_k: 5\n")
    with pytest.raises(InputError) as e:
        OptimizeConfig.from_yaml(cfg)
    assert e.value.file == str(cfg) and e.value.field == "optimize.top_k"
    assert OptimizeConfig.from_dict({"n_init": 5, "top_k": 5}, cfg).top_k == 5
