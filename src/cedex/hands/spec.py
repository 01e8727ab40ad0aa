"""Hand specs: a hand is data (a YAML file), validated against a schema, not a subclass.

``HandSpec.from_yaml(path)`` checks the file against
``workflow/schemas/hand_spec.schema.yaml`` and returns a frozen dataclass;
``HandSpec.build_tree()`` loads the model it names (URDF, MJCF or built-in),
prunes, re-roots and locks it, and checks every name the spec uses against the
model. Errors name the spec file, the field and what was expected.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..errors import InputError, SpecError
from ..resources import schemas_dir
from ..schema_errors import json_path, schema_error
from ..settings import read_yaml
from ..rotations import origin_to_transform_np
from ..human_parts import HUMAN_PARTS
from .tree import Geometry, Joint, KinematicTree, Link, Mimic, check_limits


@functools.lru_cache(maxsize=None)
def _schema() -> dict:
    with open(schemas_dir() / "hand_spec.schema.yaml") as f:
        return yaml.safe_load(f)


def _schema_error(file: Path, err) -> SpecError:
    """A jsonschema error as a SpecError; the spec's own wording for its model and shapes."""
    where = json_path(err.absolute_path)
    if err.validator == "oneOf" and where.endswith("model"):
        return SpecError(file, where, "exactly one of urdf, mjcf, builtin", sorted(err.instance))
    if err.validator == "oneOf":
        return SpecError(file, where, "exactly one shape (box, sphere, capsule or cylinder)", err.instance)
    return schema_error(file, err, SpecError)


@dataclass(frozen=True)
class RobotPart:
    """A robot part: links that act as one contact region, and the human parts merged into it."""

    name: str
    links: tuple[str, ...]
    human: tuple[str, ...] = ()


@dataclass(frozen=True)
class Coupling:
    joint: str
    leader: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class HandSpec:
    """A validated hand spec. Paths are absolute."""

    name: str
    file: Path
    model_kind: str  # "urdf" | "mjcf" | "builtin"
    model_path: Path | None
    builtin: dict | None
    package_dirs: dict[str, Path]
    wrist_link: str
    ignore_links: tuple[str, ...]
    locked_joints: dict[str, float]
    joint_order: tuple[str, ...] | None
    joint_limits: dict[str, tuple[float, float]]
    coupling: tuple[Coupling, ...]
    palm_center: tuple[float, float, float]
    palm_approach: tuple[float, float, float]
    palm_lateral: tuple[float, float, float] | None
    parts: tuple[RobotPart, ...]
    surface_spacing: float = 0.006
    min_points_per_link: int = 8
    mesh_sdf_resolution: int = 32
    ignore_pairs: tuple[tuple[str, str], ...] = ()
    keypoint_spacing: float = 0.012
    controller_open: float = 0.1
    controller_close: float = 0.2
    closing_direction: dict[str, int] = field(default_factory=dict)
    init_joint_fraction: tuple[float, float] = (0.0, 0.3)
    init_joint_range: dict[str, tuple[float, float]] = field(default_factory=dict)
    init_distance: float = 0.02
    description: str = ""
    reference: str = ""
    raw: dict = field(default_factory=dict, repr=False, compare=False)

    # ------------------------------------------------------------------ loading
    @classmethod
    def from_yaml(cls, path: str | Path) -> "HandSpec":
        file = Path(path).expanduser().resolve()
        if not file.exists():
            raise SpecError(file, None, "an existing hand spec file", "no such file")
        try:
            data = read_yaml(file)
        except InputError as e:
            raise SpecError(e.file, e.field, e.expected, e.got) from None
        return cls.from_dict(data, file)

    @classmethod
    def from_dict(cls, data: Any, file: Path) -> "HandSpec":
        import jsonschema

        if not isinstance(data, dict):
            raise SpecError(file, None, "a mapping of spec fields", type(data).__name__)
        validator = jsonschema.Draft202012Validator(_schema())
        errors = sorted(validator.iter_errors(data), key=lambda e: (len(list(e.absolute_path)), str(e.path)))
        if errors:
            # the deepest error is the most specific one
            best = jsonschema.exceptions.best_match(errors)
            raise _schema_error(file, best)

        model = data["model"]
        base = file.parent
        kind = next(k for k in ("urdf", "mjcf", "builtin") if k in model)
        model_path = (base / model[kind]).resolve() if kind != "builtin" else None
        palm = data["palm"]
        approach = np.asarray(palm["approach"], dtype=float)
        if np.linalg.norm(approach) < 1e-9:
            raise SpecError(file, "palm.approach", "a non-zero direction", palm["approach"])
        surface = data.get("surface", {})
        selfc = data.get("self_collision", {})
        ctrl = data.get("controller", {})
        init = data.get("init", {})
        return cls(
            name=data["name"],
            file=file,
            model_kind=kind,
            model_path=model_path,
            builtin=model.get("builtin"),
            package_dirs={k: (base / v).resolve() for k, v in model.get("package_dirs", {}).items()},
            wrist_link=data["wrist_link"],
            ignore_links=tuple(data.get("ignore_links", ())),
            locked_joints={k: float(v) for k, v in data.get("locked_joints", {}).items()},
            joint_order=tuple(data["joint_order"]) if "joint_order" in data else None,
            joint_limits={k: (float(v[0]), float(v[1])) for k, v in data.get("joint_limits", {}).items()},
            coupling=tuple(
                Coupling(c["joint"], c["leader"], float(c.get("multiplier", 1.0)), float(c.get("offset", 0.0)))
                for c in data.get("coupling", ())
            ),
            palm_center=tuple(float(x) for x in palm["center"]),
            palm_approach=tuple(float(x) for x in approach / np.linalg.norm(approach)),
            palm_lateral=tuple(float(x) for x in palm["lateral"]) if "lateral" in palm else None,
            parts=tuple(
                RobotPart(p["name"], tuple(p["links"]), tuple(p.get("human", ()))) for p in data["parts"]
            ),
            surface_spacing=float(surface.get("spacing", 0.006)),
            min_points_per_link=int(surface.get("min_points_per_link", 8)),
            mesh_sdf_resolution=int(surface.get("mesh_sdf_resolution", 32)),
            ignore_pairs=tuple(tuple(p) for p in selfc.get("ignore_pairs", ())),
            keypoint_spacing=float(selfc.get("keypoint_spacing", 0.012)),
            controller_open=float(ctrl.get("open", 0.1)),
            controller_close=float(ctrl.get("close", 0.2)),
            closing_direction={k: int(v) for k, v in ctrl.get("closing_direction", {}).items()},
            init_joint_fraction=tuple(float(x) for x in init.get("joint_fraction", (0.0, 0.3))),
            init_joint_range={k: (float(v[0]), float(v[1])) for k, v in init.get("joint_range", {}).items()},
            init_distance=float(init.get("distance", 0.02)),
            description=data.get("description", ""),
            reference=data.get("reference", ""),
            raw=data,
        )

    # ------------------------------------------------------------------ the model
    def load_source_tree(self) -> KinematicTree:
        """The model as its source describes it, before pruning and locking."""
        if self.model_kind == "urdf":
            from .urdf import parse_urdf

            if not self.model_path.exists():
                raise SpecError(self.file, "model.urdf", "an existing URDF file", str(self.model_path))
            return parse_urdf(self.model_path, self.package_dirs)
        if self.model_kind == "mjcf":
            from .mjcf import parse_mjcf

            if not self.model_path.exists():
                raise SpecError(self.file, "model.mjcf", "an existing MJCF file", str(self.model_path))
            return parse_mjcf(self.model_path)
        return builtin_tree(self.name, self.builtin, self.file)

    def build_tree(self) -> KinematicTree:
        """Load, prune (ignore_links, wrist_link), lock, couple; then check every name used."""
        from .urdf import check_mesh_files

        tree = self.load_source_tree()
        names_links = set(tree.links)
        for i, n in enumerate(self.ignore_links):
            if n not in names_links:
                raise SpecError(self.file, f"ignore_links[{i}]", f"a link of the model ({_few(names_links)})", n)
        if self.wrist_link not in names_links:
            raise SpecError(self.file, "wrist_link", f"a link of the model ({_few(names_links)})", self.wrist_link)
        tree = tree.without(self.ignore_links)
        if self.wrist_link not in tree.links:
            raise SpecError(self.file, "wrist_link", "a link that ignore_links does not remove", self.wrist_link)
        tree = tree.subtree(self.wrist_link)
        joint_names = {j.name for j in tree.joints}
        for n in self.locked_joints:
            if n not in joint_names:
                raise SpecError(self.file, f"locked_joints.{n}", f"a joint of the model ({_few(joint_names)})", n)
        # couplings declared in the spec replace the model's <mimic> for that joint
        by_name = {j.name: j for j in tree.joints}
        for i, c in enumerate(self.coupling):
            for fld, n in (("joint", c.joint), ("leader", c.leader)):
                if n not in by_name:
                    raise SpecError(self.file, f"coupling[{i}].{fld}", f"a joint of the model ({_few(joint_names)})", n)
                if not by_name[n].movable:
                    raise SpecError(self.file, f"coupling[{i}].{fld}", "a movable joint", n)
            by_name[c.joint].mimic = Mimic(c.leader, c.multiplier, c.offset)
        tree = tree.locked(self.locked_joints)
        tree.source = tree.source if self.model_kind != "builtin" else str(self.file)
        check_mesh_files(tree)
        self._check_names(tree)
        return tree

    def _check_names(self, tree: KinematicTree) -> None:
        links = set(tree.links)
        owner: dict[str, str] = {}
        human_owner: dict[str, str] = {}
        seen_parts = set()
        for i, p in enumerate(self.parts):
            if p.name in seen_parts:
                raise SpecError(self.file, f"parts[{i}].name", "a part name used once", p.name)
            seen_parts.add(p.name)
            for k, n in enumerate(p.links):
                if n not in links:
                    raise SpecError(
                        self.file, f"parts[{i}].links[{k}]", f"a link of the model ({_few(links)})", n
                    )
                if n in owner:
                    raise SpecError(self.file, f"parts[{i}].links[{k}]", f"a link in one part only (also in '{owner[n]}')", n)
                owner[n] = p.name
            for k, h in enumerate(p.human):
                if h in human_owner:
                    raise SpecError(
                        self.file, f"parts[{i}].human[{k}]", f"a human part merged into one robot part only (also '{human_owner[h]}')", h
                    )
                human_owner[h] = p.name
        owner = {n: self.parts[i].name for n, i in self.link_parts(tree).items()}
        for n, link in tree.links.items():
            if link.collision and n not in owner:
                raise SpecError(
                    self.file, "parts",
                    f"every link with collision geometry in some part, itself or through a fixed parent (link '{n}' is in none)",
                    None,
                )
        movable = {j.name for j in tree.joints if j.movable}
        for n in list(self.joint_limits) + list(self.closing_direction) + list(self.init_joint_range):
            if n not in movable:
                raise SpecError(self.file, "joint name", f"a movable joint of the model ({_few(movable)})", n)
        if self.joint_order is not None:
            actuated = [j.name for j in tree.joints if j.movable and j.mimic is None]
            if sorted(self.joint_order) != sorted(actuated):
                raise SpecError(self.file, "joint_order", f"a permutation of the actuated joints {actuated}", list(self.joint_order))
        for i, pair in enumerate(self.ignore_pairs):
            for n in pair:
                if n not in links:
                    raise SpecError(self.file, f"self_collision.ignore_pairs[{i}]", "links of the model", n)

    def actuated_limits(self, tree: KinematicTree, joint_names: list[str]) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper limits ``(D,), (D,)`` of the actuated joints (the model's, or the spec's
        ``joint_limits``), each checked: finite, ordered, and a range to move in."""
        by_name = {j.name: j for j in tree.joints}
        lower = np.array([self.joint_limits.get(n, (by_name[n].lower, by_name[n].upper))[0] for n in joint_names], float)
        upper = np.array([self.joint_limits.get(n, (by_name[n].lower, by_name[n].upper))[1] for n in joint_names], float)
        for i, n in enumerate(joint_names):
            source = self.file if n in self.joint_limits else tree.source
            check_limits(source, f"joint '{n}' limit", lower[i], upper[i])
        return lower, upper

    def check_model(self) -> KinematicTree:
        """Every check that needs no meshes loaded (names, mesh files, joint limits): cheap enough
        for the workflow to run on every hand when it builds its DAG."""
        tree = self.build_tree()
        actuated = [j.name for j in tree.joints if j.movable and j.mimic is None]
        self.actuated_limits(tree, list(self.joint_order) if self.joint_order else actuated)
        return tree

    def link_parts(self, tree: KinematicTree) -> dict[str, int]:
        """Each link -> the index of its part: the part that names it, else the part of the
        nearest ancestor it is fixed to (a part takes the fixed children of its links)."""
        out = {n: i for i, p in enumerate(self.parts) for n in p.links}
        by_child = tree.joint_by_child()
        for n in tree.descendants(tree.root()):
            j = by_child.get(n)
            if n not in out and j is not None and not j.movable and j.parent in out:
                out[n] = out[j.parent]
        return out

    def human_to_robot(self) -> dict[str, str | None]:
        """Each of the 16 human parts -> the robot part it merges into (None: dropped)."""
        out: dict[str, str | None] = {h: None for h in HUMAN_PARTS}
        for p in self.parts:
            for h in p.human:
                out[h] = p.name
        return out


def _few(names, n: int = 8) -> str:
    names = sorted(names)
    return ", ".join(names[:n]) + (", ..." if len(names) > n else "")


def _shape_geometry(shape: dict) -> Geometry:
    o = shape.get("origin", {})
    origin = origin_to_transform_np(o.get("xyz", (0, 0, 0)), o.get("rpy", (0, 0, 0)))
    if "box" in shape:
        return Geometry("box", origin, tuple(float(x) for x in shape["box"]["size"]))
    if "sphere" in shape:
        return Geometry("sphere", origin, (float(shape["sphere"]["radius"]),))
    if "capsule" in shape:
        c = shape["capsule"]
        return Geometry("capsule", origin, (float(c["radius"]), float(c["length"])))
    c = shape["cylinder"]
    return Geometry("cylinder", origin, (float(c["radius"]), float(c["length"])))


def builtin_tree(name: str, desc: dict, file: Path) -> KinematicTree:
    """A spec's built-in kinematic description -> tree (schema-checked already)."""
    links: dict[str, Link] = {}
    for i, l in enumerate(desc["links"]):
        if l["name"] in links:
            raise SpecError(file, f"model.builtin.links[{i}].name", "a link name used once", l["name"])
        geoms = [_shape_geometry(s) for s in l.get("collision", ())]
        links[l["name"]] = Link(l["name"], collision=geoms, visual=list(geoms))
    joints = []
    for i, j in enumerate(desc["joints"]):
        for end in ("parent", "child"):
            if j[end] not in links:
                raise SpecError(file, f"model.builtin.joints[{i}].{end}", "a link listed under model.builtin.links", j[end])
        o = j.get("origin", {})
        kind = j["type"]
        if kind in ("revolute", "prismatic") and "limit" not in j:
            raise SpecError(file, f"model.builtin.joints[{i}].limit", "[lower, upper] for a revolute or prismatic joint", None)
        lo, hi = j.get("limit", (-math.pi, math.pi))
        check_limits(file, f"model.builtin.joints[{i}].limit", float(lo), float(hi), moved=False)
        joints.append(
            Joint(
                j["name"], kind, j["parent"], j["child"],
                origin_to_transform_np(o.get("xyz", (0, 0, 0)), o.get("rpy", (0, 0, 0))),
                np.asarray(j.get("axis", (0.0, 0.0, 1.0)), dtype=float),
                float(lo), float(hi), float(j.get("effort", 10.0)), float(j.get("velocity", 5.0)),
            )
        )
    tree = KinematicTree(name, links, joints, str(file))
    tree.validate()
    return tree
