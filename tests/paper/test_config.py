"""config/paper.yaml: defaults, overrides, and errors that name the file and the field."""

from __future__ import annotations

from pathlib import Path

import pytest

from cedex.cli import main
from cedex.errors import InputError
from cedex.paper.config import load_config

REPO = Path(__file__).resolve().parents[2]


def test_shipped_config_loads():
    cfg = load_config(REPO / "config" / "paper.yaml")
    assert cfg.hands == ("barrett", "allegro", "shadow", "robotiq3f", "leap")
    assert cfg.ablation_hands == cfg.hands and cfg.split == "test"
    assert cfg.settings() == ["main", "agnostic", "physics_none", "physics_spf", "physics_spf_erf"]
    assert cfg.optimize_config("agnostic").alignment == "agnostic"
    assert cfg.optimize_config("physics_spf").physics_losses == "spf"
    assert cfg.hash() == load_config(REPO / "config" / "paper.yaml").hash()
    over = load_config(REPO / "config" / "paper.yaml", ["optimize.n_init=8", "ablations.hands=[allegro]"])
    assert over.optimize_config("main").n_init == 8 and over.ablation_hands == ("allegro",)
    assert over.hash() != cfg.hash()


@pytest.mark.parametrize("text, field", [
    ("paper:\n  ablations:\n    hand: [allegro]\n", "paper.ablations.hand"),
    ("paper:\n  optimize:\n    n_iters: 3\n", "paper.optimize.n_iters"),
    ("paper:\n  optimize:\n    alignment: agnostic\n", "paper.optimize.alignment"),
    ("paper:\n  sim:\n    frictoin: 2\n", "paper.sim.frictoin"),
    ("paper:\n  contact:\n    k: two\n", "paper.contact.k"),
    ("paper:\n  hands: [allegro]\n  ablations:\n    hands: [shadow]\n", "paper.ablations.hands"),
    ("paper:\n  split: val\n", "paper.split"),
    ("paper:\n  tables: [I]\n", "paper.tables"),
    ("paper:\n  seed: 0\nextra: 1\n", "extra"),
])
def test_bad_key_names_file_and_field(tmp_path, text, field, capsys):
    p = tmp_path / "bad_paper.yaml"
    p.write_text(text)
    with pytest.raises(InputError) as e:
        load_config(p)
    assert str(p) in str(e.value) and f"field '{field}'" in str(e.value)
    # and through the command line: exit 1, the message on stderr
    assert main(["bench", "--config", str(p), "--out", str(tmp_path / "o"), "--dry-run"]) == 1
    err = capsys.readouterr().err
    assert str(p) in err and field in err


def test_unknown_object_id(tmp_path, capsys):
    assert main(["bench", "--config", str(REPO / "config" / "paper.yaml"), "--out", str(tmp_path / "o"),
                 "--objects", "no_such_object", "--dry-run"]) == 1
    assert "no_such_object" in capsys.readouterr().err
