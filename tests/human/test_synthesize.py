"""Human grasp synthesis: thumb opposition, the 'realises its type' rule, the CLI, acceptance."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from cedex.cli import main
from cedex.human_parts import HUMAN_PARTS
from cedex.human.evaluate import thumb_opposition
from cedex.human.synthesize import SynthesisConfig, _realises
from cedex.human.taxonomy import BY_NAME
from cedex.errors import InputError


def _two_patch_maps():
    """Points on a unit circle in z=0; the thumb at +x, the index finger at -x (opposed) or +y."""
    a = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    pts = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], 1)
    thumb = HUMAN_PARTS.index("thumb_distal")
    index = HUMAN_PARTS.index("index_distal")
    contact = np.zeros((2, len(a)), np.float32)
    part = np.zeros((2, len(a)), np.int64)
    near = lambda deg: np.abs(((np.degrees(a) - deg + 180) % 360) - 180) < 5  # noqa: E731
    for m, other in enumerate((180.0, 90.0)):
        contact[m, near(0.0)] = 1
        part[m, near(0.0)] = thumb
        contact[m, near(other)] = 1
        part[m, near(other)] = index
    return pts, contact, part


def test_thumb_opposition_angles():
    pts, contact, part = _two_patch_maps()
    ang = thumb_opposition(pts, contact, part, centroid=np.zeros(3))
    np.testing.assert_allclose(ang, [180.0, 90.0], atol=1e-6)
    # no thumb contact: undefined
    contact[part == HUMAN_PARTS.index("thumb_distal")] = 0
    assert np.isnan(thumb_opposition(pts, contact, part, centroid=np.zeros(3))).all()


def test_realises_needs_thumb_and_another_active_part():
    pts, contact, part = _two_patch_maps()
    pinch = BY_NAME["precision_pinch"]
    assert "thumb_distal" in pinch.active and "index_distal" in pinch.active
    assert _realises(pinch, contact[0], part[0], 1)
    assert not _realises(pinch, contact[0], part[0], 100)  # each patch has 10 points
    only_thumb = np.where(part[0] == HUMAN_PARTS.index("thumb_distal"), contact[0], 0)
    assert not _realises(pinch, only_thumb, part[0], 1)


def test_config_errors():
    with pytest.raises(InputError, match=r"human\.n_inits"):
        SynthesisConfig.from_dict({"n_inits": 3}, "cfg.yaml")
    with pytest.raises(InputError, match="human.grasp_types"):
        SynthesisConfig(grasp_types=("karate_chop",))
    with pytest.raises(InputError, match="attempts_per_type"):
        SynthesisConfig(n_init=2, attempts_per_type=3)


@pytest.fixture(scope="module")
def sphere_file(tmp_path_factory):
    from cedex.objects.prepare import IngestConfig, prepare_object

    p = tmp_path_factory.mktemp("human_obj") / "sphere_m.h5"
    prepare_object("builtin:sphere_m", p, object_id="sphere_m", config=IngestConfig(sdf_resolution=32))
    return p


SMALL = ["--set", "grasp_types=[power_sphere]", "--set", "n_init=4", "--set", "attempts_per_type=2",
         "--set", "iterations=60", "--set", "penetration_iterations=10"]


def test_cli_writes_a_readable_file_deterministically(sphere_file, tmp_path, capsys):
    from cedex.io.human_contacts import read_human_contacts

    outs = []
    for name in ("a.h5", "b.h5"):
        out = tmp_path / name
        rc = main(["human", "synthesize", "--object", str(sphere_file), "--out", str(out), "--split", "train",
                   "--report", str(tmp_path / (name + ".json")), "--no-progress", *SMALL])
        assert rc == 0
        outs.append(out)
    digest = lambda p: hashlib.sha256(p.read_bytes()).hexdigest()  # noqa: E731
    assert digest(outs[0]) == digest(outs[1])
    hc = read_human_contacts(outs[0])
    rep = json.loads((tmp_path / "a.h5.json").read_text())
    assert rep["attempts"] == {"power_sphere": 2}
    assert hc.n_maps == rep["kept"]["power_sphere"] <= rep["passed"]["power_sphere"] <= 2
    assert hc.split == "train" and hc.points.shape == (2048, 3) and hc.contact.shape == (hc.n_maps, 2048)
    assert hc.grasp_type == ("power_sphere",) * hc.n_maps
    if hc.n_maps:
        assert hc.contact.max() <= 1 and hc.contact.min() >= 0 and (hc.contact >= 0.5).any()
    capsys.readouterr()
    assert main(["human", "evaluate", str(outs[0]), "--json", str(tmp_path / "ev.json")]) == 0
    ev = json.loads((tmp_path / "ev.json").read_text())
    assert ev["total"]["attempts"] == 2 and ev["total"]["kept"] == hc.n_maps
    assert "were simulated" in capsys.readouterr().out


def test_cli_bad_setting_names_the_field(sphere_file, tmp_path, capsys):
    rc = main(["human", "synthesize", "--object", str(sphere_file), "--out", str(tmp_path / "x.h5"),
               "--set", "weights.tuch=1"])
    assert rc == 1 or rc is None
    err = capsys.readouterr().err
    assert "tuch" in err
    assert not (tmp_path / "x.h5").exists()


@pytest.mark.slow
@pytest.mark.parametrize("object_id", ["cylinder_m"])
def test_acceptance_on_default_training_objects(object_id, tmp_path):
    """Issue 5: >= 60 % of the simulated attempts (those realising their type) pass the physics
    test; >= 80 % of kept grasps thumb-opposed."""
    from cedex.human.evaluate import evaluate_files
    from cedex.human.synthesize import synthesize_to_file
    from cedex.objects.prepare import IngestConfig, prepare_object

    obj = tmp_path / f"{object_id}.h5"
    prepare_object(f"builtin:{object_id}", obj, object_id=object_id, config=IngestConfig())
    synthesize_to_file(obj, tmp_path / "h.h5", SynthesisConfig(), progress=False)
    total = evaluate_files([tmp_path / "h.h5"])["total"]
    assert total["pass_rate"] >= 0.6
    assert total["kept"] >= 4 and total["thumb_opposed_fraction"] >= 0.8


def test_no_attempt_kept_writes_a_valid_empty_file(sphere_file, tmp_path):
    """An object where no attempt is kept is a result: exit 0, a file of 0 maps, every attempt's reason."""
    from cedex.io.human_contacts import read_human_contacts

    out, report = tmp_path / "empty.h5", tmp_path / "empty.json"
    # no grasp can have 10^6 contacted points on a 2048-point object: none realises its type
    rc = main(["human", "synthesize", "--object", str(sphere_file), "--out", str(out), "--report", str(report),
               "--no-progress", *SMALL, "--set", "min_contact_points=1000000"])
    assert rc == 0
    hc = read_human_contacts(out)
    assert hc.n_maps == 0 and hc.contact.shape == (0, 2048) and hc.part.shape == (0, 2048)
    rep = json.loads(report.read_text())
    assert rep["kept"] == {"power_sphere": 0}
    failures = json.loads(hc.attrs["failure_reasons"])
    assert failures == rep["failures"]
    # every attempt has one reason: none realises its type, so none was simulated
    assert rep["attempts"]["power_sphere"] == 2
    assert failures == {"type_not_realised": 2}
    assert rep["simulated"] == {"power_sphere": 0} and rep["passed"] == {"power_sphere": 0}
    assert json.loads(hc.attrs["simulated"]) == {"power_sphere": 0}
    assert main(["human", "evaluate", str(out), "--json", str(tmp_path / "ev.json")]) == 0
    assert json.loads((tmp_path / "ev.json").read_text())["total"]["kept"] == 0
