"""``results/objects/{object}.h5``: writing it (deterministic bytes) and reading it back."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io import schema as S
from ..io.h5 import create_group, open_for_write, read_attr, write_attrs, write_dataset
from ..io.h5read import open_h5
from ..tensor_args import CPU, TensorArgs
from .collision import ConvexParts


@dataclass(frozen=True, eq=False)
class ObjectRecord:
    """Everything later stages know about one object (object frame = centred, metres)."""

    object_id: str
    source_path: str
    unit: str
    scale: float
    unit_scale: float
    center: np.ndarray  # (3,) subtracted from the scaled source mesh
    watertight_source: bool
    watertight_method: str
    shell_thickness: float
    volume: float
    mass: float
    density: float
    com: np.ndarray  # (3,)
    inertia: np.ndarray  # (3,3) about the COM
    bbox_extent: np.ndarray  # (3,)
    points: np.ndarray  # (N,3)
    normals: np.ndarray  # (N,3)
    sdf_values: np.ndarray  # (R,R,R)
    sdf_origin: np.ndarray  # (3,)
    sdf_spacing: float
    mesh_vertices: np.ndarray  # (V,3)
    mesh_faces: np.ndarray  # (F,3)
    watertight_vertices: np.ndarray  # (Vw,3)
    watertight_faces: np.ndarray  # (Fw,3)
    collision: ConvexParts
    seed: int = 0
    path: str | None = None

    def sdf(self, tensor_args: TensorArgs = CPU):
        """The SDF as a differentiable :class:`~cedex.objects.sdf.SDFGrid`."""
        from .sdf import SDFGrid

        return SDFGrid.from_arrays(self.sdf_values, self.sdf_origin, self.sdf_spacing, tensor_args)

    def surface_mesh(self):
        import trimesh

        return trimesh.Trimesh(self.mesh_vertices, self.mesh_faces, process=False)

    def watertight_mesh(self):
        import trimesh

        return trimesh.Trimesh(self.watertight_vertices, self.watertight_faces, process=False)

    # ------------------------------------------------------------------ io

    def write(self, path: str | Path) -> Path:
        """Write atomically; identical records give identical bytes."""
        path = Path(path)
        f32 = np.float32
        with open_for_write(path) as f:
            write_attrs(f, {
                S.SCHEMA_VERSION: np.int64(S.OBJECTS_SCHEMA_VERSION),
                S.OBJECT_ID: self.object_id,
                S.SOURCE_PATH: self.source_path,
                S.UNIT: self.unit,
                S.SCALE: float(self.scale),
                S.UNIT_SCALE: float(self.unit_scale),
                S.CENTER: np.asarray(self.center, np.float64),
                S.WATERTIGHT_SOURCE: bool(self.watertight_source),
                S.WATERTIGHT_METHOD: self.watertight_method,
                S.SHELL_THICKNESS: float(self.shell_thickness),
                S.VOLUME: float(self.volume),
                S.MASS: float(self.mass),
                S.DENSITY: float(self.density),
                S.COM: np.asarray(self.com, np.float64),
                S.INERTIA: np.asarray(self.inertia, np.float64),
                S.BBOX_EXTENT: np.asarray(self.bbox_extent, np.float64),
                S.SEED: np.int64(self.seed),
            })
            write_dataset(f, S.POINTS, np.asarray(self.points, f32))
            write_dataset(f, S.NORMALS, np.asarray(self.normals, f32))
            sdf = create_group(f, "sdf")
            write_dataset(sdf, "values", np.asarray(self.sdf_values, f32), attrs={
                S.SDF_ORIGIN: np.asarray(self.sdf_origin, np.float64),
                S.SDF_SPACING: float(self.sdf_spacing),
            })
            g = create_group(f, "mesh")
            write_dataset(g, "vertices", np.asarray(self.mesh_vertices, f32))
            write_dataset(g, "faces", np.asarray(self.mesh_faces, np.int32))
            g = create_group(f, "watertight")
            write_dataset(g, "vertices", np.asarray(self.watertight_vertices, f32))
            write_dataset(g, "faces", np.asarray(self.watertight_faces, np.int32))
            c = create_group(f, "collision")
            write_attrs(c, {S.COLLISION_METHOD: self.collision.method, "n_parts": np.int64(self.collision.n_parts)})
            write_dataset(c, "vertices", np.asarray(self.collision.vertices, f32))
            write_dataset(c, "faces", np.asarray(self.collision.faces, np.int32))
            write_dataset(c, "part_vertex_offsets", np.asarray(self.collision.part_vertex_offsets, np.int64))
            write_dataset(c, "part_face_offsets", np.asarray(self.collision.part_face_offsets, np.int64))
        return path

    @classmethod
    def load(cls, path: str | Path, validate: bool = True) -> "ObjectRecord":
        """Read an object file back (validated against the schema first)."""
        path = Path(path)
        if validate:
            S.validate_object_file(path)
        with open_h5(path, "object") as f:
            a = lambda k: read_attr(f, k)  # noqa: E731
            sdf = f[S.SDF_VALUES]
            col = f["collision"]
            parts = ConvexParts(
                vertices=np.asarray(col["vertices"], np.float64),
                faces=np.asarray(col["faces"], np.int64),
                part_vertex_offsets=np.asarray(col["part_vertex_offsets"], np.int64),
                part_face_offsets=np.asarray(col["part_face_offsets"], np.int64),
                method=read_attr(col, S.COLLISION_METHOD),
            )
            return cls(
                object_id=a(S.OBJECT_ID),
                source_path=a(S.SOURCE_PATH),
                unit=a(S.UNIT),
                scale=float(a(S.SCALE)),
                unit_scale=float(a(S.UNIT_SCALE)),
                center=np.asarray(f.attrs[S.CENTER], np.float64),
                watertight_source=bool(a(S.WATERTIGHT_SOURCE)),
                watertight_method=a(S.WATERTIGHT_METHOD),
                shell_thickness=float(a(S.SHELL_THICKNESS)),
                volume=float(a(S.VOLUME)),
                mass=float(a(S.MASS)),
                density=float(a(S.DENSITY)),
                com=np.asarray(f.attrs[S.COM], np.float64),
                inertia=np.asarray(f.attrs[S.INERTIA], np.float64),
                bbox_extent=np.asarray(f.attrs[S.BBOX_EXTENT], np.float64),
                points=np.asarray(f[S.POINTS]),
                normals=np.asarray(f[S.NORMALS]),
                sdf_values=np.asarray(sdf),
                sdf_origin=np.asarray(sdf.attrs[S.SDF_ORIGIN], np.float64),
                sdf_spacing=float(np.asarray(sdf.attrs[S.SDF_SPACING])),
                mesh_vertices=np.asarray(f[S.MESH_VERTICES], np.float64),
                mesh_faces=np.asarray(f[S.MESH_FACES], np.int64),
                watertight_vertices=np.asarray(f[S.WATERTIGHT_VERTICES], np.float64),
                watertight_faces=np.asarray(f[S.WATERTIGHT_FACES], np.int64),
                collision=parts,
                seed=int(a(S.SEED)) if S.SEED in f.attrs else 0,
                path=str(path),
            )
