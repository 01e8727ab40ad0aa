"""The dataset card: a fresh render passes the check; edits the check must catch."""

from __future__ import annotations

import base64
import re
import shutil

import pytest

from cedex.dataset.card import check_card, render_card_text

from .fake_results import HANDS, run_cli


@pytest.fixture()
def copy(dataset_dir, tmp_path):
    out = tmp_path / "dataset"
    shutil.copytree(dataset_dir, out)
    return out


def _edit(root, old: str, new: str, count: int = 1) -> None:
    card = root / "README.md"
    text = card.read_text()
    assert old in text, old
    card.write_text(text.replace(old, new, count))


def _check(root, capsys) -> tuple[int, str]:
    rc = run_cli(["card", "check", "--dataset", str(root)])
    return rc, capsys.readouterr().err


def test_fresh_render_passes(dataset_dir, capsys):
    rc, err = _check(dataset_dir, capsys)
    assert rc == 0, err


def test_render_is_reproducible(dataset_dir, fake_tree):
    text = render_card_text(dataset_dir, fake_tree / "results" / "stats")
    assert text == (dataset_dir / "README.md").read_text()


def test_header_is_valid_card_metadata(dataset_dir):
    from datasets.utils.metadata import MetadataConfigs
    from huggingface_hub import DatasetCard

    card = DatasetCard.load(dataset_dir / "README.md")
    data = card.data.to_dict()
    assert data["task_categories"] == ["robotics"] and data["license"] == "mit"
    assert data["size_categories"] == ["n<1K"] and data["pretty_name"]
    configs = MetadataConfigs.from_dataset_card_data(card.data)
    assert list(configs) == [*HANDS, "objects", "contacts"]
    assert [n for n, c in configs.items() if c.get("default")] == [next(iter(HANDS))]
    assert configs["leap"]["data_files"] == [{"split": "train", "path": "data/leap/train-*.parquet"},
                                             {"split": "test", "path": "data/leap/test-*.parquet"}]
    for section in ("## Dataset Details", "## Uses", "## Dataset Structure", "## Dataset Creation",
                    "## Dataset Statistics", "## Bias, Risks, and Limitations", "## Citation"):
        assert section in card.text
    assert "arXiv:2509.24661" in card.text and "@article{wu2025cedex" in card.text


def test_figures_are_embedded_pngs(dataset_dir):
    text = (dataset_dir / "README.md").read_text()
    images = re.findall(r"!\[[^\]]+\]\(data:image/png;base64,([A-Za-z0-9+/=]+)\)", text)
    assert len(images) == 6  # success, diversity, displacement + the stats stage's three plots
    assert all(base64.b64decode(i)[:8] == b"\x89PNG\r\n\x1a\n" for i in images)
    for name in ("success_per_hand.png", "diversity_per_hand.png", "penetration_hist.png", "summary.json"):
        assert name in text


def test_figures_by_url(dataset_dir, fake_tree, tmp_path):
    out = tmp_path / "dataset"
    shutil.copytree(dataset_dir, out)
    rc = run_cli(["card", "render", "--dataset", str(out), "--stats", str(fake_tree / "results" / "stats"),
                  "--figure-base-url", "https://example.org/figs", "--figure-dir", str(tmp_path / "figs")])
    assert rc == 0
    text = (out / "README.md").read_text()
    assert "data:image" not in text and "](https://example.org/figs/success_rate.png)" in text
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == [
        "displacement.png", "diversity.png", "stats_diversity_per_hand.png", "stats_penetration_hist.png",
        "stats_success_per_hand.png", "success_rate.png"]
    assert check_card(out) == []


def test_removed_column_fails(copy, capsys):
    card = copy / "README.md"
    card.write_text("\n".join(ln for ln in card.read_text().splitlines() if not ln.startswith("| `q_after_close`")))
    rc, err = _check(copy, capsys)
    assert rc == 1
    for hand in HANDS:
        assert f"config '{hand}': column 'q_after_close' is in the parquet files but not documented" in err


def test_documented_column_that_does_not_exist_fails(copy, capsys):
    _edit(copy, "| `penetration_m` |", "| `grip_force` | float32 | `[]` | N | - | made up |\n| `penetration_m` |")
    rc, err = _check(copy, capsys)
    assert rc == 1 and "column 'grip_force' is documented in the card but not in the parquet files" in err


def test_wrong_shape_or_dtype_fails(copy, capsys):
    _edit(copy, "| `wrist_pos` | float32 | `[3]` |", "| `wrist_pos` | float64 | `[4]` |")
    rc, err = _check(copy, capsys)
    assert rc == 1
    assert "column 'wrist_pos': the card says dtype 'float64'" in err
    assert "column 'wrist_pos': the card says shape `[4]`" in err


def test_edited_statistic_fails(copy, capsys):
    text = (copy / "README.md").read_text()
    row = next(ln for ln in text.splitlines() if ln.startswith("| leap | all |"))
    cells = row.split("|")
    cells[6] = " 99.9 "  # success (%)
    _edit(copy, row, "|".join(cells))
    rc, err = _check(copy, capsys)
    assert rc == 1
    assert "statistics table: config 'leap', split 'all', column 'success (%)': the card says 99.9" in err


def test_missing_statistics_row_fails(copy, capsys):
    text = (copy / "README.md").read_text()
    row = next(ln for ln in text.splitlines() if ln.startswith("| gripper2 | test |"))
    _edit(copy, row + "\n", "")
    rc, err = _check(copy, capsys)
    assert rc == 1 and "no row for config 'gripper2', split 'test'" in err


def test_header_mismatches_fail(copy, capsys):
    _edit(copy, "    path: data/leap/test-*.parquet", "    path: data/leap/tst-*.parquet")
    _edit(copy, "    num_examples: 6\n", "    num_examples: 7\n")
    (copy / "data" / "notes.txt").write_text("x")
    rc, err = _check(copy, capsys)
    assert rc == 1
    assert "config 'leap', split 'test': data_files ['data/leap/tst-*.parquet'] match no file" in err
    assert "file data/leap/test-00000-of-00001.parquet is matched by no config's data_files" in err
    assert "num_examples 7, the parquet files have 6 rows" in err
    assert "data/notes.txt is neither parquet nor the card" in err


def test_broken_yaml_fails(copy, capsys):
    _edit(copy, "license: mit\n", "license: [mit\n")
    rc, err = _check(copy, capsys)
    assert rc == 1 and "YAML header: not valid dataset-card metadata" in err


def test_missing_card(copy, capsys):
    (copy / "README.md").unlink()
    rc, err = _check(copy, capsys)
    assert rc == 1 and "expected the dataset card" in err


def _table_rows(text: str, begin: str) -> list[list[str]]:
    seg = text.split(begin, 1)[1].split("<!-- /", 1)[0]
    return [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in seg.splitlines()
            if ln.startswith("| ") and not ln.startswith("| ---")][1:]


def test_agreement_and_robustness_tables_match_the_columns(dataset_dir):
    """The card's numbers, recounted here from the parquet columns."""
    import numpy as np
    import pyarrow.parquet as pq

    text = (dataset_dir / "README.md").read_text()
    t = pq.read_table(dataset_dir / "data" / "gripper2").to_pydict()
    rows = _table_rows(text, "<!-- cedex:agreement -->")
    assert [r[:2] for r in rows] == [["gripper2", "reference"], ["gripper2", "strict"]]  # leap has no MuJoCo flags
    for r, (pb, mj, agree) in zip(rows, ((t["success"], t["success_mujoco"], t["engines_agree"]),
                                         (t["success_strict"], t["success_strict_mujoco"], t["engines_agree_strict"]))):
        pb, mj, agree = (np.array(x, bool) for x in (pb, mj, agree))
        want = [len(pb), 100 * pb.mean(), 100 * mj.mean(), 100 * agree.mean(), (pb & ~mj).sum(), (mj & ~pb).sum()]
        assert [float(c) for c in r[2:]] == pytest.approx(want, abs=0.05)
    rob = np.array(t["robustness"], np.float64)
    m = rob[np.isfinite(rob)]
    (row,) = _table_rows(text, "<!-- cedex:robustness -->")
    assert row[0] == "gripper2"
    assert [float(c) for c in row[1:]] == pytest.approx([len(rob), len(m), m.mean(), 100 * (m == 1).mean()], abs=5e-4)
    assert "Robustness** (`gripper2`)" in text and "get NaN" in text
    assert "Settings recorded: 4 perturbations, wrist shift 0.5 mm,\n   mass ±20 %, seed 0." in text


def test_dexgraspbench_table_matches_the_columns(dataset_dir):
    """The two test families side by side, recounted from the parquet columns; hands without the column have no row."""
    import numpy as np
    import pyarrow.parquet as pq

    text = (dataset_dir / "README.md").read_text()
    t = pq.read_table(dataset_dir / "data" / "gripper2").to_pydict()
    six, dgb = np.array(t["success"], bool), np.array(t["success_dexgraspbench"], bool)
    (row,) = _table_rows(text, "<!-- cedex:dexgraspbench -->")
    assert row[0] == "gripper2"
    want = [len(six), 100 * six.mean(), 100 * dgb.mean(), 100 * (six & dgb).mean(), (six & ~dgb).sum(), (dgb & ~six).sum()]
    assert [float(c) for c in row[1:]] == pytest.approx(want, abs=0.05)
    assert (six & ~dgb).any()  # the fake data makes the two families disagree, so the columns are not copies


def test_edited_dexgraspbench_table_fails(copy, capsys):
    text = (copy / "README.md").read_text()
    start = text.index("<!-- cedex:dexgraspbench -->")
    row = next(ln for ln in text[start:].splitlines() if ln.startswith("| gripper2 |"))
    cells = row.split("|")
    cells[4] = " 99.9 "  # DexGraspBench success (%)
    _edit(copy, row, "|".join(cells))
    rc, err = _check(copy, capsys)
    assert rc == 1
    assert "DexGraspBench table: config 'gripper2', column 'DexGraspBench success (%)': the card says 99.9" in err


def test_edited_agreement_fails(copy, capsys):
    text = (copy / "README.md").read_text()
    row = next(ln for ln in text.splitlines() if ln.startswith("| gripper2 | strict |"))
    cells = row.split("|")
    cells[6] = " 12.5 "  # agreement (%)
    _edit(copy, row, "|".join(cells))
    _edit(copy, "| gripper2 | 12 | 8 |", "| gripper2 | 12 | 7 |")
    rc, err = _check(copy, capsys)
    assert rc == 1
    assert ("engine agreement table: config 'gripper2', profile 'strict', column 'agreement (%)': "
            "the card says 12.5") in err
    assert "robustness table: config 'gripper2', column 'measured': the card says 7, the data gives 8" in err


def test_missing_agreement_table_fails(copy, capsys):
    _edit(copy, "<!-- cedex:agreement -->", "<!-- agreement -->")
    rc, err = _check(copy, capsys)
    assert rc == 1 and "engine agreement table: missing" in err
