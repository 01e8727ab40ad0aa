"""Every bad input of the corpus (tests/bad_inputs/cases.py) is refused with a message that names
the file and the field, and without a traceback; the valid files and empty results are accepted."""

from __future__ import annotations

import pytest

from .cases import Bad, all_cases, filter_argv, run, stats_argv, verdict
from .valid import build

CASES = all_cases()


@pytest.fixture(scope="session")
def valid(tmp_path_factory):
    return build(tmp_path_factory.mktemp("valid"))


def test_corpus_size_per_category():
    counts: dict[str, int] = {}
    for c in CASES:
        counts[c.category] = counts.get(c.category, 0) + 1
    assert sum(counts.values()) >= 60
    assert set(counts) >= {"object", "contacts", "human", "grasps", "filtered", "hand-spec", "urdf", "mjcf", "mesh",
                           "object-list", "config", "override"}


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_is_refused_by_name(case, valid, tmp_path):
    bad = case.build(tmp_path, valid)
    out = run(bad, tmp_path)
    assert verdict(bad, out) == "good", f"{case.id}: exit {out.code}; wanted {bad.file!r} and {bad.field!r} in:\n{out.output[-3000:]}"
    assert out.code != 0


def test_valid_files_are_accepted(valid, tmp_path):
    """The corpus's starting point is valid: a bad case fails for its one change, not for the rest."""
    for argv in (filter_argv(valid, tmp=tmp_path), stats_argv(valid.filtered, tmp_path)):
        out = run(Bad(argv, "", ""), tmp_path)
        assert out.code == 0, out.output[-3000:]


def test_empty_results_are_valid_files(valid, tmp_path):
    """No attempt held (M = 0 human maps) and no grasp kept (G = 0) are results, not bad files."""
    import numpy as np

    from cedex.io.grasps import GraspKeys, read_grasps
    from cedex.io.human_contacts import read_human_contacts

    from .cases import copy_h5, replace

    def no_maps(f):
        replace(f, "contact", np.zeros((0, f["contact"].shape[1]), np.float32))
        replace(f, "part", np.zeros((0, f["part"].shape[1]), np.int8))

    human = read_human_contacts(copy_h5(valid.human, tmp_path / "human.h5", no_maps))
    assert human.contact.shape == (0, 256)

    def no_grasps(f):
        for name in ("wrist_pos", "wrist_quat_wxyz", "q", "energy", "contact_index", "init_index", "energy_terms/contact"):
            replace(f, name, np.zeros((0, *f[name].shape[1:]), f[name].dtype))

    g = read_grasps(copy_h5(valid.grasps, tmp_path / "grasps.h5", no_grasps), GraspKeys(hand="gripper2", object_id="cube_s"))
    assert g.count == 0
