"""Read a URDF file into a :class:`KinematicTree`, resolving mesh paths and mimic tags."""

from __future__ import annotations

import logging
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..errors import SpecError
from ..rotations import origin_to_transform_np
from .tree import Geometry, Joint, KinematicTree, Link, Mimic, check_limits

log = logging.getLogger(__name__)


def _floats(text: str | None, n: int, default: tuple[float, ...], where: str, file: Path) -> tuple[float, ...]:
    if text is None:
        return default
    try:
        vals = tuple(float(x) for x in text.split())
    except ValueError:
        raise SpecError(file, where, f"{n} numbers", text) from None
    if len(vals) != n:
        raise SpecError(file, where, f"{n} numbers", text)
    return vals


def _origin(el: ET.Element | None, where: str, file: Path) -> np.ndarray:
    if el is None:
        return np.eye(4)
    xyz = _floats(el.get("xyz"), 3, (0.0, 0.0, 0.0), f"{where} origin xyz", file)
    rpy = _floats(el.get("rpy"), 3, (0.0, 0.0, 0.0), f"{where} origin rpy", file)
    return origin_to_transform_np(xyz, rpy)


def resolve_mesh_uri(uri: str, urdf_path: Path, package_dirs: dict[str, Path] | None = None) -> Path:
    """``package://PKG/rest``, ``file://...``, absolute or relative (to the URDF's folder) -> a path.

    A package is found in ``package_dirs`` or else as a folder named PKG among the
    URDF's ancestors (the layout of a ROS description package).
    """
    package_dirs = package_dirs or {}
    if uri.startswith("package://"):
        rest = uri[len("package://"):]
        pkg, _, rel = rest.partition("/")
        if pkg in package_dirs:
            return (Path(package_dirs[pkg]) / rel).resolve()
        for anc in [urdf_path.parent, *urdf_path.parents]:
            if anc.name == pkg:
                return (anc / rel).resolve()
            if (anc / pkg).is_dir():
                return (anc / pkg / rel).resolve()
        return (urdf_path.parent / rel).resolve()
    if uri.startswith("file://"):
        uri = uri[len("file://"):]
    p = Path(uri)
    return p if p.is_absolute() else (urdf_path.parent / p).resolve()


def _geometry(el: ET.Element, where: str, file: Path, package_dirs) -> Geometry | None:
    origin = _origin(el.find("origin"), where, file)
    geo = el.find("geometry")
    if geo is None or len(geo) == 0:
        return None
    shape = geo[0]
    tag = shape.tag
    try:
        if tag == "box":
            return Geometry("box", origin, _floats(shape.get("size"), 3, None, f"{where} box size", file))
        if tag == "sphere":
            return Geometry("sphere", origin, (float(shape.get("radius")),))
        if tag == "cylinder":
            return Geometry("cylinder", origin, (float(shape.get("radius")), float(shape.get("length"))))
        if tag == "capsule":
            return Geometry("capsule", origin, (float(shape.get("radius")), float(shape.get("length"))))
    except (TypeError, ValueError):
        raise SpecError(file, f"{where} {tag}", "numeric size attributes", ET.tostring(shape, "unicode").strip()) from None
    if tag == "mesh":
        fn = shape.get("filename")
        if not fn:
            raise SpecError(file, f"{where} mesh", "a filename attribute", None)
        scale = _floats(shape.get("scale"), 3, (1.0, 1.0, 1.0), f"{where} mesh scale", file)
        path = resolve_mesh_uri(fn, file, package_dirs)
        return Geometry("mesh", origin, (), mesh_file=str(path), mesh_scale=scale)
    raise SpecError(file, f"{where} geometry", "box, sphere, cylinder, capsule or mesh", tag)


def parse_urdf(path: str | Path, package_dirs: dict[str, Path] | None = None) -> KinematicTree:
    """Parse a URDF file. Mesh paths are resolved but not yet checked for existence."""
    file = Path(path).resolve()
    if not file.exists():
        raise SpecError(file, None, "an existing URDF file", "no such file")
    try:
        root = ET.parse(file).getroot()
    except ET.ParseError as e:
        raise SpecError(file, None, "well-formed URDF XML", str(e)) from None
    if root.tag != "robot":
        raise SpecError(file, "root element", "<robot>", f"<{root.tag}>")
    links: dict[str, Link] = {}
    for el in root.findall("link"):
        name = el.get("name")
        link = Link(name)
        for kind, tag in (("collision", "collision"), ("visual", "visual")):
            for i, g_el in enumerate(el.findall(tag)):
                g = _geometry(g_el, f"link '{name}' {tag}[{i}]", file, package_dirs)
                if g is not None:
                    getattr(link, kind).append(g)
        links[name] = link
    joints: list[Joint] = []
    for el in root.findall("joint"):
        name = el.get("name")
        kind = el.get("type")
        if kind in ("floating", "planar"):
            raise SpecError(
                file, f"joint '{name}' type", "revolute, continuous, prismatic or fixed (a hand model)", kind
            )
        parent = el.find("parent")
        child = el.find("child")
        if parent is None or child is None:
            raise SpecError(file, f"joint '{name}'", "<parent link> and <child link>", None)
        axis_el = el.find("axis")
        axis = np.array(_floats(None if axis_el is None else axis_el.get("xyz"), 3, (1.0, 0.0, 0.0),
                                f"joint '{name}' axis", file))
        lim = el.find("limit")
        lower, upper = 0.0, 0.0
        effort, velocity = 10.0, 5.0
        if lim is not None:
            try:
                lower = float(lim.get("lower", 0.0))
                upper = float(lim.get("upper", 0.0))
                effort = float(lim.get("effort", 10.0)) or 10.0
                velocity = float(lim.get("velocity", 5.0)) or 5.0
            except ValueError:
                raise SpecError(file, f"joint '{name}' limit", "numeric lower, upper, effort and velocity",
                                ET.tostring(lim, "unicode").strip()) from None
        if kind == "continuous":
            lower, upper = -math.pi, math.pi
        elif kind in ("revolute", "prismatic") and lim is None:
            raise SpecError(file, f"joint '{name}' limit", "a <limit lower upper> element", None)
        if kind != "fixed":
            check_limits(file, f"joint '{name}' limit", lower, upper, moved=False)
        mim = el.find("mimic")
        mimic = None
        if mim is not None:
            mimic = Mimic(mim.get("joint"), float(mim.get("multiplier", 1.0)), float(mim.get("offset", 0.0)))
        joints.append(
            Joint(name, kind, parent.get("link"), child.get("link"), _origin(el.find("origin"), f"joint '{name}'", file),
                  axis, lower, upper, effort, velocity, mimic)
        )
    tree = KinematicTree(root.get("name", file.stem), links, joints, str(file))
    tree.validate()
    return tree


def check_mesh_files(tree: KinematicTree) -> None:
    """Every collision mesh of the (pruned) tree exists; visual meshes that are missing are dropped."""
    for link in tree.links.values():
        for i, g in enumerate(link.collision):
            if g.kind == "mesh" and g.mesh_file is not None and not Path(g.mesh_file).exists():
                raise SpecError(
                    tree.source, f"link '{link.name}' collision[{i}] mesh", "an existing mesh file", g.mesh_file
                )
        kept = []
        for i, g in enumerate(link.visual):
            if g.kind == "mesh" and g.mesh_file is not None and not Path(g.mesh_file).exists():
                log.warning("%s: link '%s' visual[%d] mesh %s is missing: the link is drawn from its collision "
                            "shapes", tree.source, link.name, i, g.mesh_file)
                continue
            kept.append(g)
        link.visual = kept
