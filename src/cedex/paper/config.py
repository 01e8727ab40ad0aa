"""``config/paper.yaml``: what ``cedex bench`` runs.

The file holds a ``paper:`` mapping (or the mapping itself). Every key is
checked: an unknown or ill-typed one is an :class:`~cedex.errors.InputError`
naming the file and the field (``paper.ablations.hand``, ``paper.optimize.n_iters``).
Relative paths (``objects``, ``contact.checkpoint``) are taken from the current
folder, as the workflow's paths are (run from the repository root).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from ..errors import InputError
from ..overrides import apply_overrides

#: the evaluation settings: name -> (alignment, physics_losses). "main" is the full method
#: (Table I, and the "with alignment" / "all" rows of Tables III and IV).
SETTINGS: dict[str, tuple[str, str]] = {
    "main": ("aligned", "all"),
    "agnostic": ("agnostic", "all"),
    "physics_none": ("aligned", "none"),
    "physics_spf": ("aligned", "spf"),
    "physics_spf_erf": ("aligned", "spf_erf"),
}
TABLE3_SETTINGS = ("main", "agnostic")
TABLE4_SETTINGS = ("physics_none", "physics_spf", "physics_spf_erf", "main")
DEFAULT_HANDS = ("barrett", "allegro", "shadow", "robotiq3f", "leap")
#: optimize keys the harness sets itself (per setting, or from paper.seed / paper.device)
RESERVED_OPTIMIZE = ("alignment", "physics_losses", "seed", "device")


@dataclass(frozen=True)
class Ablations:
    hands: tuple[str, ...] | None = None  # None: every hand of ``hands``
    alignment: bool = True  # Table III
    physics: bool = True  # Table IV


@dataclass(frozen=True)
class ContactSettings:
    checkpoint: str | None = None  # None: the checkpoint shipped in the package
    k: int = 16  # human contact maps sampled per object
    files: str | None = None  # a folder of {object}.h5 contact (or human contact) files to use instead of sampling


@dataclass(frozen=True)
class TimingSettings:
    enabled: bool = True
    grasps: int = 64  # initial poses of the timed optimisation (one contact map)
    hands: tuple[str, ...] | None = None  # None: every hand of ``hands``


@dataclass(frozen=True)
class PaperConfig:
    """The resolved configuration of one ``cedex bench`` run."""

    seed: int = 0
    device: str = "cpu"  # torch device of the optimisation: cpu | cuda | cuda:N | auto
    objects: str = "config/objects.tsv"  # object list TSV
    split: str = "test"  # test | train | all
    object_ids: tuple[str, ...] | None = None  # explicit ids (override split)
    hands: tuple[str, ...] = DEFAULT_HANDS
    ablations: Ablations = field(default_factory=Ablations)
    ingest: dict = field(default_factory=dict)  # cedex.objects.prepare.IngestConfig fields (n_points, ...)
    contact: ContactSettings = field(default_factory=ContactSettings)
    optimize: dict = field(default_factory=dict)  # OptimizeConfig overrides (not alignment/physics_losses/seed/device)
    sim: dict = field(default_factory=dict)  # SimConfig overrides
    timing: TimingSettings = field(default_factory=TimingSettings)
    file: str | None = None  # where it was read from (not part of the hash)

    # ------------------------------------------------------------------ derived
    @property
    def ablation_hands(self) -> tuple[str, ...]:
        if self.ablations.hands is None:
            return self.hands
        return tuple(h for h in self.ablations.hands)

    @property
    def timing_hands(self) -> tuple[str, ...]:
        return self.hands if self.timing.hands is None else tuple(self.timing.hands)

    def settings(self) -> list[str]:
        """The settings this run evaluates, main first."""
        out = ["main"]
        if self.ablations.alignment:
            out.append("agnostic")
        if self.ablations.physics:
            out += ["physics_none", "physics_spf", "physics_spf_erf"]
        return out

    def hands_of(self, setting: str) -> tuple[str, ...]:
        return self.hands if setting == "main" else self.ablation_hands

    def optimize_config(self, setting: str):
        """The :class:`~cedex.optimize.config.OptimizeConfig` of one setting."""
        from ..optimize.config import OptimizeConfig

        alignment, physics = SETTINGS[setting]
        data = dict(self.optimize)
        data.update(alignment=alignment, physics_losses=physics, seed=self.seed, device=self.device)
        return _wrap(lambda: OptimizeConfig.from_dict(data, self.file))

    def sim_config(self):
        """The physics test's settings (a ``robustness`` mapping is read and not used: the tables do not need it)."""
        from ..sim.robustness import sim_settings

        return _wrap(lambda: sim_settings(dict(self.sim), self.file)[0])

    def ingest_config(self):

        return _ingest_config(self.ingest, self.file)

    def to_dict(self) -> dict:
        d = asdict(self)
        d.pop("file")
        return _plain(d)

    def hash(self) -> str:
        """sha256 of the canonical JSON of everything that changes results (not the file's name)."""
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()

    def with_(self, **kw) -> "PaperConfig":
        return replace(self, **kw)

    def validate(self) -> "PaperConfig":
        """Build every derived configuration once, so a bad value fails before any work."""
        for s in self.settings():
            self.optimize_config(s)
        self.sim_config()
        self.ingest_config()
        return self


# ----------------------------------------------------------------------------- reading
_TOP = {
    "seed": int, "device": str, "objects": str, "split": str, "object_ids": list, "hands": list,
    "ablations": dict, "ingest": dict, "contact": dict, "optimize": dict, "sim": dict, "timing": dict,
}
_SPLITS = ("test", "train", "all")


def _plain(x):
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    return x


def _wrap(fn):
    """Re-raise a sub-config's InputError with its field under ``paper.``."""
    try:
        return fn()
    except InputError as e:
        fld = e.field if e.field is None or e.field.startswith("paper.") else f"paper.{e.field}"
        raise InputError(e.file, fld, e.expected, e.got) from None


def _ingest_config(data: dict, file):
    from ..objects.prepare import IngestConfig

    known = ("n_points", "sdf_resolution", "density", "seed", "oversample", "sdf_padding", "sdf_exact_band",
             "shell_thickness", "watertight_resolution", "collision")
    cfg = IngestConfig()
    kw = {}
    for k, v in data.items():
        if k not in known:
            raise InputError(file, f"paper.ingest.{k}", f"one of {', '.join(known)}", "an unknown key")
        if k == "collision":
            if v not in ("auto", "coacd", "voxel", "hull"):
                raise InputError(file, "paper.ingest.collision", "one of auto, coacd, voxel, hull", v)
            kw[k] = replace(cfg.collision, method=v)
        elif k in ("n_points", "sdf_resolution", "seed", "oversample", "watertight_resolution"):
            if not isinstance(v, int) or isinstance(v, bool) or v < (0 if k == "seed" else 1):
                raise InputError(file, f"paper.ingest.{k}", "a positive integer", v)
            kw[k] = v
        else:
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not v > 0:
                raise InputError(file, f"paper.ingest.{k}", "a positive number", v)
            kw[k] = float(v)
    return replace(cfg, **kw)


def _check_keys(data: dict, allowed: dict, prefix: str, file) -> None:
    for k, v in data.items():
        if k not in allowed:
            raise InputError(file, f"{prefix}.{k}", f"one of {', '.join(sorted(allowed))}", "an unknown key")
        want = allowed[k]
        if v is None:
            continue
        ok = isinstance(v, want) and not (want is int and isinstance(v, bool))
        if want is float:
            ok = isinstance(v, (int, float)) and not isinstance(v, bool)
        if not ok:
            raise InputError(file, f"{prefix}.{k}", f"a {want.__name__}", v)


def _str_list(v, name: str, file, allow_none: bool = True) -> tuple[str, ...] | None:
    if v is None and allow_none:
        return None
    if isinstance(v, str):
        v = [x for x in v.replace(",", " ").split() if x]
    if not isinstance(v, (list, tuple)) or not v or not all(isinstance(x, str) and x for x in v):
        raise InputError(file, name, "a non-empty list of names", v)
    if len(set(v)) != len(v):
        raise InputError(file, name, "names without repeats", list(v))
    return tuple(v)


def config_from_dict(data: Any, file: str | Path | None = None) -> PaperConfig:
    """A :class:`PaperConfig` from a mapping (the ``paper:`` mapping, or a mapping holding one)."""
    file = None if file is None else str(file)
    if data is None:
        data = {}
    if isinstance(data, dict) and "paper" in data:
        extra = [k for k in data if k != "paper"]
        if extra:
            raise InputError(file, extra[0], "only the 'paper:' mapping at the top level", "an unknown key")
        data = data["paper"] or {}
    if not isinstance(data, dict):
        raise InputError(file, "paper", "a mapping of settings", type(data).__name__)
    _check_keys(data, _TOP, "paper", file)
    kw: dict[str, Any] = {"file": file}
    for k in ("seed", "device", "objects"):
        if k in data and data[k] is not None:
            kw[k] = data[k]
    if kw.get("seed", 0) < 0:
        raise InputError(file, "paper.seed", "a non-negative integer", kw["seed"])
    if "split" in data:
        if data["split"] not in _SPLITS:
            raise InputError(file, "paper.split", f"one of {', '.join(_SPLITS)}", data["split"])
        kw["split"] = data["split"]
    if "object_ids" in data:
        kw["object_ids"] = _str_list(data["object_ids"], "paper.object_ids", file)
    if "hands" in data:
        kw["hands"] = _str_list(data["hands"], "paper.hands", file, allow_none=False)
    hands = kw.get("hands", DEFAULT_HANDS)

    abl = dict(data.get("ablations") or {})
    _check_keys(abl, {"hands": list, "alignment": bool, "physics": bool}, "paper.ablations", file)
    ab_hands = _str_list(abl.get("hands"), "paper.ablations.hands", file)
    if ab_hands is not None:
        bad = [h for h in ab_hands if h not in hands]
        if bad:
            raise InputError(file, "paper.ablations.hands", f"a subset of paper.hands {list(hands)}", bad)
    kw["ablations"] = Ablations(hands=ab_hands, alignment=abl.get("alignment", True), physics=abl.get("physics", True))

    con = dict(data.get("contact") or {})
    _check_keys(con, {"checkpoint": str, "k": int, "files": str}, "paper.contact", file)
    if con.get("k", 1) < 1:
        raise InputError(file, "paper.contact.k", "at least one map", con["k"])
    kw["contact"] = ContactSettings(**con)

    tim = dict(data.get("timing") or {})
    _check_keys(tim, {"enabled": bool, "grasps": int, "hands": list}, "paper.timing", file)
    if tim.get("grasps", 1) < 1:
        raise InputError(file, "paper.timing.grasps", "a positive integer", tim["grasps"])
    t_hands = _str_list(tim.get("hands"), "paper.timing.hands", file)
    if t_hands is not None:
        bad = [h for h in t_hands if h not in hands]
        if bad:
            raise InputError(file, "paper.timing.hands", f"a subset of paper.hands {list(hands)}", bad)
    kw["timing"] = TimingSettings(enabled=tim.get("enabled", True), grasps=tim.get("grasps", 64), hands=t_hands)

    opt = dict(data.get("optimize") or {})
    for k in RESERVED_OPTIMIZE:
        if k in opt:
            where = "paper.seed / paper.device" if k in ("seed", "device") else "the harness, per setting"
            raise InputError(file, f"paper.optimize.{k}", f"no '{k}' here (set by {where})", opt[k])
    kw["optimize"] = opt
    kw["sim"] = dict(data.get("sim") or {})
    kw["ingest"] = dict(data.get("ingest") or {})
    return PaperConfig(**kw).validate()


def load_config(path: str | Path | None, overrides: list[str] | tuple[str, ...] = ()) -> PaperConfig:
    """Read ``path`` (None: the defaults) and apply ``KEY=VALUE`` overrides (YAML values, dotted keys)."""
    data: dict = {}
    if path is not None:
        p = Path(path)
        if not p.is_file():
            raise InputError(p, None, "an existing paper config file (config/paper.yaml)", "no such file")
        try:
            data = yaml.safe_load(p.read_text()) or {}
        except yaml.YAMLError as e:
            raise InputError(p, None, "valid YAML", str(e).splitlines()[0]) from None
        if isinstance(data, dict) and "paper" in data:
            extra = [k for k in data if k != "paper"]
            if extra:
                raise InputError(p, extra[0], "only the 'paper:' mapping at the top level", "an unknown key")
            data = data["paper"] or {}
        if not isinstance(data, dict):
            raise InputError(p, "paper", "a mapping of settings", type(data).__name__)
    data = json.loads(json.dumps(data))  # a deep copy
    apply_overrides(data, [item.removeprefix("paper.") for item in overrides])
    return config_from_dict(data, path)
