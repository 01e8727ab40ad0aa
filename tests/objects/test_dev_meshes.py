"""Every real dev mesh (mostly not watertight) ingests.

Runs with the reduced ``fast_config`` (SDF R=40, 512 points, watertight grid 48,
voxel collision) so 58 meshes take about a minute; the accuracy tests use the defaults.
"""

from pathlib import Path

import numpy as np
import pytest

from cedex.io.schema import validate_object_file
from cedex.objects.prepare import prepare_object

DEV = Path(__file__).resolve().parents[2].parent / "shared" / "assets" / "objects" / "dev"
NAMES = sorted(p.name for p in DEV.glob("*.obj")) if DEV.is_dir() else ["(absent)"]


@pytest.mark.parametrize("name", NAMES)
def test_dev_mesh_ingests(dev_objects_dir, tmp_path, fast_config, name):
    out = tmp_path / "o.h5"
    rec = prepare_object(dev_objects_dir / name, out, config=fast_config)
    validate_object_file(out)
    wt = rec.watertight_mesh()
    assert wt.is_watertight and wt.volume > 0 and rec.volume > 0
    assert np.isfinite(rec.points).all() and np.isfinite(rec.sdf_values).all()
    # the substitute encloses no more than the hull of the wall it was grown from, thickened by
    # the shell: every vertex within shell + half a watertight-grid cell of each hull face plane
    # (the grid spacing of watertight.grid_shell; a plane's distance never exceeds the distance
    # to the hull). A volume ratio is no bound: a thin wall's shell can outgrow its hull.
    hull = rec.surface_mesh().convex_hull
    h = float(rec.surface_mesh().extents.max()) / max(fast_config.watertight_resolution - 8, 8)
    plane_out = (wt.vertices @ hull.face_normals.T - (hull.face_normals * hull.triangles[:, 0]).sum(1)).max()
    assert plane_out <= rec.shell_thickness + 0.5 * h, (plane_out, rec.shell_thickness, h)
    # the grid covers the object with margin: SDF positive on the grid border
    v = rec.sdf_values
    assert min(v[0].min(), v[-1].min(), v[:, 0].min(), v[:, -1].min(), v[:, :, 0].min(), v[:, :, -1].min()) > 0
