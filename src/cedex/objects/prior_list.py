"""The contact prior's training objects: a seeded object list of hundreds of shapes that need
no download (issue 13: the CVAE learned from many objects, not 21).

Three sources, all shipped by a dependency or generated here:

- the default list's train objects (its test objects are never in it);
- procedural objects of pybullet_data (``random_urdfs/000..999``, at their URDFs' scale 0.015:
  5-18 cm), drawn without replacement by a seeded permutation, the default list's test ones left out;
- trimesh primitives of random proportions (``builtin:KIND(v1,...)``): boxes, cylinders,
  capsules, ellipsoids, tori and cones at 2-25 cm, each with one dimension a hand can close
  around (at most 9 cm across; a cone's base up to 12 cm, narrowing toward its apex).

Every row has split ``train``: the workflow synthesises human grasps only on train objects, and
`cedex contact train` holds a ``train.val_fraction`` of the objects out of training by a hash of
their id (the held-out evaluation).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..seeding import derive_seed
from .defaults import default_objects, default_split

PRIMITIVE_KINDS = ("box", "cylinder", "capsule", "ellipsoid", "torus", "cone")
HEADER = "object_id\tpath\tunit\tsplit\tscale\tnote"


def _mm(x: float) -> float:
    return round(float(x), 3)


def random_primitive(kind: str, rng: np.random.Generator) -> tuple[float, ...]:
    """Parameters (metres, mm-rounded) of one primitive: largest extent <= 25 cm, and one extent
    across which a hand closes (<= 9 cm; cones: base diameter 3-12 cm)."""
    u = rng.uniform
    if kind == "box":
        return _mm(u(0.02, 0.09)), _mm(u(0.02, 0.20)), _mm(u(0.02, 0.25))
    if kind == "cylinder":
        return _mm(u(0.01, 0.045)), _mm(u(0.02, 0.25))
    if kind == "capsule":
        r = u(0.01, 0.045)
        return _mm(r), _mm(u(0.0, 0.25 - 2 * r))
    if kind == "ellipsoid":
        return _mm(u(0.01, 0.045)), _mm(u(0.01, 0.10)), _mm(u(0.01, 0.125))
    if kind == "torus":
        major = u(0.02, 0.10)
        return _mm(major), _mm(u(0.005, min(0.025, 0.125 - major, 0.8 * major)))
    if kind == "cone":
        return _mm(u(0.015, 0.06)), _mm(u(0.03, 0.20))
    raise ValueError(kind)


def _loads_finite(i: int) -> bool:
    """random_urdfs/i's mesh reads as a mesh with finite vertices."""
    import trimesh

    from .mesh_io import resolve_source

    try:
        m = trimesh.load(resolve_source(f"pybullet_data:random_urdfs/{i:03d}/{i:03d}.obj"), force="mesh", process=False)
    except Exception:  # noqa: BLE001 - any reader failure means: not usable
        return False
    return len(m.vertices) > 0 and bool(np.isfinite(m.vertices).all())


def prior_list_rows(n_random_urdfs: int = 180, n_primitives: int = 100, seed: int = 0,
                    include_default_train: bool = True) -> list[str]:
    """The TSV rows (without header) of the prior's object list; the same arguments, the same rows."""
    defaults = default_objects()
    split = default_split([o.object_id for o in defaults])
    test_paths = {o.path for o in defaults if split[o.object_id] == "test"}
    rows, used = [], set()
    if include_default_train:
        for o in defaults:
            if split[o.object_id] == "train":
                rows.append(f"{o.object_id}\t{o.path}\t{o.unit}\ttrain\t{o.scale:g}\tdefault list ({o.note})")
                used.add(o.path)
    rng = np.random.default_rng(derive_seed(seed, "prior-list", "random_urdfs"))
    path_of = lambda i: f"pybullet_data:random_urdfs/{i:03d}/{i:03d}.obj"  # noqa: E731
    picks = [int(i) for i in rng.permutation(1000) if path_of(i) not in used and path_of(i) not in test_paths]
    if len(picks) < n_random_urdfs:
        raise ValueError(f"only {len(picks)} random_urdfs left, {n_random_urdfs} asked")
    picks = picks[:n_random_urdfs]
    taken = set(picks)
    for n, i in enumerate(picks):
        # a mesh that does not load as finite geometry (random_urdfs/168 has NaN vertices) is
        # replaced by the next index that does and is not drawn: the list keeps its size and order
        j = i
        while not _loads_finite(j):
            j = (j + 1) % 1000
            while j in taken or path_of(j) in used or path_of(j) in test_paths:
                j = (j + 1) % 1000
        if j != i:
            taken.add(j)
            picks[n] = j
    for i in picks:
        rows.append(f"pb_random_{i:03d}\t{path_of(i)}\tm\ttrain\t0.015\trandom_urdfs/{i:03d}/{i:03d}.urdf scale")
    rng = np.random.default_rng(derive_seed(seed, "prior-list", "primitives"))
    for n in range(n_primitives):
        kind = PRIMITIVE_KINDS[n % len(PRIMITIVE_KINDS)]
        prm = random_primitive(kind, rng)
        if kind == "capsule" and prm[1] <= 0:
            prm = (prm[0], 0.001)
        args = ",".join(f"{v:g}" for v in prm)
        rows.append(f"prim_{kind}_{n:03d}\tbuiltin:{kind}({args})\tm\ttrain\t1\trandom {kind}, seed {seed}")
    return rows


def write_prior_list(path: str | Path, **kwargs) -> Path:
    """Write the prior's object list TSV atomically."""
    from ..io.atomic import write_text_atomic

    path = Path(path)
    write_text_atomic(path, "\n".join([HEADER, *prior_list_rows(**kwargs)]) + "\n")
    return path
