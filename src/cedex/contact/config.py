"""The contact CVAE's configuration: frozen dataclasses built from a mapping or YAML file.

YAML layout (``--config``): a top-level ``contact:`` mapping or the mapping itself, with the
sections ``model`` (architecture; fixed once a checkpoint is trained), ``train`` and ``eval``::

    contact:
      model: {n_points: 2048, latent_contact: 8}
      train: {epochs: 12, lr: 1.0e-3}
      eval: {samples: 16}

Every key is a field below; an unknown key is an error naming it.
"""

from __future__ import annotations

import hashlib
import json
import types
import typing
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path


from ..closed_config import field_names, reject_unknown_keys
from ..errors import InputError
from ..human_parts import HUMAN_PARTS

ARCH_VERSION = 1  # bump when the network's code changes what a state dict means


@dataclass(frozen=True)
class ModelConfig:
    """Architecture hyper-parameters (a checkpoint is tied to these; see :func:`model_hash`).

    PointNet++ (Qi et al. 2017): set-abstraction levels ``sa_npoints`` centres (farthest point
    sampling), each grouping its ``sa_nsample`` nearest points within ``sa_radii`` (metres)
    through the shared MLP ``sa_mlps``; a global level ``global_mlp``; feature propagation
    back to all N points through ``fp_mlps`` (global -> last level, ..., first level -> N),
    the last width being the per-point feature size C of F^o. Coordinates enter the network
    multiplied by ``coord_scale`` (metres -> about unit range for 2-20 cm objects; no
    per-object normalisation, contact patches have an absolute size).
    """

    n_points: int = 2048
    part_names: tuple[str, ...] = HUMAN_PARTS
    coord_scale: float = 10.0
    sa_npoints: tuple[int, ...] = (512, 128)
    sa_radii: tuple[float, ...] = (0.015, 0.04)
    sa_nsample: tuple[int, ...] = (24, 24)
    sa_mlps: tuple[tuple[int, ...], ...] = ((32, 32, 64), (64, 64, 128))
    global_mlp: tuple[int, ...] = (128, 256)
    fp_mlps: tuple[tuple[int, ...], ...] = ((128, 128), (128, 128), (96, 64))
    fourier_bands: int = 4
    decoder_tokens: int = 8
    part_tokens: int = 8
    latent_contact: int = 16
    latent_part: int = 8
    encoder_hidden: int = 64
    decoder_hidden: int = 64
    part_pool_hidden: int = 32

    def __post_init__(self):
        L = len(self.sa_npoints)
        if not (len(self.sa_radii) == len(self.sa_nsample) == len(self.sa_mlps) == L and L >= 1):
            raise InputError(None, "contact.model.sa_npoints", "sa_npoints, sa_radii, sa_nsample and sa_mlps of one length (>= 1)",
                             f"{len(self.sa_npoints)}, {len(self.sa_radii)}, {len(self.sa_nsample)}, {len(self.sa_mlps)}")
        if len(self.fp_mlps) != L + 1:
            raise InputError(None, "contact.model.fp_mlps", f"{L + 1} MLPs (one per set-abstraction level, plus the global one)", len(self.fp_mlps))
        prev = self.n_points
        for i, m in enumerate(self.sa_npoints):
            if not 1 <= m < prev:
                raise InputError(None, f"contact.model.sa_npoints[{i}]", f"between 1 and {prev - 1} (fewer than the level below)", m)
            prev = m
        for i, k in enumerate(self.sa_nsample):
            if k < 1 or k > (self.n_points if i == 0 else self.sa_npoints[i - 1]):
                raise InputError(None, f"contact.model.sa_nsample[{i}]", "at least 1 and at most the points of the level below", k)
        if any(not m for m in self.sa_mlps) or any(not m for m in self.fp_mlps) or not self.global_mlp:
            raise InputError(None, "contact.model", "non-empty MLP widths", "an empty MLP")
        unknown = [n for n in self.part_names if n not in HUMAN_PARTS]
        if unknown or len(set(self.part_names)) != len(self.part_names):
            raise InputError(None, "contact.model.part_names", "distinct human part names", ", ".join(unknown) or "duplicates")

    @property
    def n_parts(self) -> int:
        return len(self.part_names)

    @property
    def feature_dim(self) -> int:
        return self.fp_mlps[-1][-1]


@dataclass(frozen=True)
class TrainConfig:
    """Optimisation. A step draws ``objects_per_batch`` training objects (each under its own
    uniformly random rotation when ``augment_rotation``) and ``maps_per_object`` of each one's
    maps. An epoch is (training maps) / (objects_per_batch * maps_per_object) steps; ``steps``,
    when set, replaces ``epochs``. Loss: with ``contact_loss: l1``, L1(C) with point weights
    1 + ``contact_weight`` * C^h (normalised to the plain L1's scale; plain L1 is what is logged and
    evaluated); with ``bce``, the per-point Bernoulli cross-entropy of C^h with the contact term
    weighted ``contact_pos_weight`` (ContactGen's contact loss; L1 is still logged) +
    ``lambda_part`` * CE(P) (weighted by the true contact, so uncontacted points count little)
    + beta * ``lambda_kl`` * (KL_c + KL_p), beta rising linearly from 0 to 1 over the first
    ``kl_anneal_fraction`` of the steps. Learning rate: cosine from ``lr`` to
    ``lr * lr_final_fraction``.
    Held-out objects: those of files with ``split: test`` plus ``holdout_objects``; when that
    leaves none, a ``val_fraction`` of the objects (chosen by a hash of their id).
    """

    epochs: int = 12
    steps: int | None = None
    objects_per_batch: int = 4
    maps_per_object: int = 8
    lr: float = 2e-3
    lr_final_fraction: float = 0.1
    weight_decay: float = 0.0
    grad_clip: float = 1.0
    contact_loss: str = "l1"  # l1 (the design's) | bce (per-point Bernoulli, as ContactGen)
    contact_weight: float = 0.0  # l1: contacted points weigh 1 + w c; 0: the design's plain L1
    contact_pos_weight: float = 1.0  # bce: the weight of the contact term w c log s
    lambda_part: float = 0.1
    lambda_kl: float = 1e-4
    kl_anneal_fraction: float = 0.3
    augment_rotation: bool = True
    fit_prior: bool = True  # sample from a Gaussian fitted to the training posteriors (cedex.contact.prior)
    # the sampler's contact logits shifted by one constant so that maps sampled on the training
    # objects are as dense (share of points >= eval.contact_threshold) as their data (cedex.contact.prior)
    calibrate_density: bool = False
    # training maps whose thumb and other-finger contact centroids are no more than this far apart
    # seen from the object's centre are dropped (held-out maps are kept); null keeps every map
    min_thumb_opposition_deg: float | None = None
    holdout_objects: tuple[str, ...] = ()
    val_fraction: float = 0.15
    eval_every: int = 200
    eval_maps_per_object: int = 32
    log_every: int = 10
    seed: int = 0
    device: str = "cpu"  # cpu | cuda[:i] | auto (float32 throughout)

    def __post_init__(self):
        for name in ("epochs", "objects_per_batch", "maps_per_object", "eval_every", "log_every", "eval_maps_per_object"):
            if getattr(self, name) < 1:
                raise InputError(None, f"contact.train.{name}", "a positive integer", getattr(self, name))
        if self.steps is not None and self.steps < 1:
            raise InputError(None, "contact.train.steps", "a positive integer or null", self.steps)
        if not 0.0 <= self.val_fraction < 1.0:
            raise InputError(None, "contact.train.val_fraction", "a fraction in [0, 1)", self.val_fraction)
        if self.min_thumb_opposition_deg is not None and not 0 <= self.min_thumb_opposition_deg < 180:
            raise InputError(None, "contact.train.min_thumb_opposition_deg", "null or an angle in [0, 180) degrees",
                             self.min_thumb_opposition_deg)
        if self.contact_loss not in ("l1", "bce"):
            raise InputError(None, "contact.train.contact_loss", "l1 or bce", self.contact_loss)
        if not self.contact_pos_weight > 0:
            raise InputError(None, "contact.train.contact_pos_weight", "a positive number", self.contact_pos_weight)
        if not 0.0 <= self.kl_anneal_fraction <= 1.0:
            raise InputError(None, "contact.train.kl_anneal_fraction", "a fraction in [0, 1]", self.kl_anneal_fraction)


@dataclass(frozen=True)
class EvalConfig:
    """Held-out evaluation (the issue's acceptance numbers; :mod:`cedex.contact.evaluate`)."""

    samples: int = 16  # maps sampled per held-out object for diversity and coherence
    contact_threshold: float = 0.5  # a point is contacted at or above this value
    coherence_radius: float = 0.03  # m
    coherence_min_points: int = 3  # parts with fewer contacted points in a map are skipped
    seed: int = 0


@dataclass(frozen=True)
class SampleConfig:
    """How `cedex contact sample` (and the held-out evaluation) draws maps from the prior. With
    ``opposed``, each round draws k codes and keeps the maps whose thumb opposes another finger
    (cedex.contact.evaluate.opposed_maps: contact centroids more than ``min_opposition_deg``
    apart seen from the object's centre), in draw order, until k are kept or ``max_rounds``
    rounds are drawn; the rest are filled with the first unopposed ones. A map touching one side
    only cannot be a grasp; the rule asks the prior for the maps it can give that are."""

    opposed: bool = False
    max_rounds: int = 8
    min_opposition_deg: float = 90.0
    contact_threshold: float = 0.5
    min_points: int = 3

    def __post_init__(self):
        if self.max_rounds < 1:
            raise InputError(None, "contact.sample.max_rounds", "a positive integer", self.max_rounds)
        if not 0 <= self.min_opposition_deg < 180:
            raise InputError(None, "contact.sample.min_opposition_deg", "an angle in [0, 180) degrees", self.min_opposition_deg)


@dataclass(frozen=True)
class ContactConfig:
    model: ModelConfig = field(default_factory=ModelConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    sample: SampleConfig = field(default_factory=SampleConfig)

    @classmethod
    def from_dict(cls, data: dict | None, file: str | Path | None = None) -> "ContactConfig":
        data = dict(data or {})
        sections = {"model": ModelConfig, "train": TrainConfig, "eval": EvalConfig, "sample": SampleConfig}
        out = {}
        reject_unknown_keys(data, sections, "contact", file)
        for k, v in data.items():
            if v is None:
                continue
            if not isinstance(v, dict):
                raise InputError(file, f"contact.{k}", "a mapping", type(v).__name__)
            out[k] = _section(sections[k], v, f"contact.{k}", file)
        return cls(**out)

    @classmethod
    def from_yaml(cls, path: str | Path) -> "ContactConfig":
        from ..settings import section_of

        return cls.from_dict(section_of(path, "contact"), path)

    def to_dict(self) -> dict:
        return _plain(asdict(self))

    def with_(self, **kw) -> "ContactConfig":
        return replace(self, **kw)


def _section(cls, data: dict, prefix: str, file):
    reject_unknown_keys(data, field_names(cls), prefix, file)
    hints = typing.get_type_hints(cls)
    kw = {}
    for k, v in data.items():
        kw[k] = _coerce(_tuplify(v), hints.get(k), f"{prefix}.{k}", file)
    try:
        return cls(**kw)
    except InputError as e:
        raise InputError(file, e.field, e.expected, e.got) from None
    except TypeError as e:
        raise InputError(file, prefix, "valid settings", str(e)) from None


def _coerce(v, hint, name, file):
    """Numbers written as YAML strings ("2e-3" is a string to YAML 1.1) -> the field's type."""
    want = [t for t in typing.get_args(hint) if t is not type(None)] if typing.get_origin(hint) in (typing.Union, types.UnionType) else [hint]
    if len(want) == 1 and want[0] in (int, float) and not isinstance(v, bool):
        if isinstance(v, str) or (want[0] is float and isinstance(v, int)):
            try:
                return want[0](float(v)) if want[0] is float else int(v)
            except ValueError:
                raise InputError(file, name, f"a number ({want[0].__name__})", v) from None
        if v is not None and not isinstance(v, (int, float)):
            raise InputError(file, name, f"a number ({want[0].__name__})", v)
    return v


def _tuplify(v):
    if isinstance(v, list):
        return tuple(_tuplify(x) for x in v)
    return v


def _plain(v):
    """Tuples -> lists recursively (JSON/YAML/torch.load(weights_only) friendly)."""
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if hasattr(v, "item") and not isinstance(v, (str, bytes)) and getattr(v, "ndim", 1) == 0:
        return v.item()  # numpy / torch scalars
    return v


def model_from_dict(d: dict) -> ModelConfig:
    return _section(ModelConfig, d, "contact.model", None)


def model_hash(model: ModelConfig) -> str:
    """sha256 over the architecture version and the model hyper-parameters (canonical JSON)."""
    payload = json.dumps({"arch_version": ARCH_VERSION, "model": _plain(asdict(model))}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()
