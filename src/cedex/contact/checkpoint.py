"""Contact CVAE checkpoints: what they hold, where the shipped one lives, and loading checks.

A checkpoint (``torch.save`` of plain types and tensors, so ``torch.load(weights_only=True)``
reads it) holds::

    format          "cedex.contact.cvae"     format_version  1
    config          the whole ContactConfig (model, train, eval) as a mapping
    model           the model hyper-parameters (= config["model"])
    model_hash      sha256 of the architecture version + model hyper-parameters
    data_hash       sha256 over the training files' content hashes (cedex.contact.data.data_hash)
    data_files      [{name, object_id, sha256, maps, split, role (train|heldout)}]
    stats           contact_mean (the baseline), steps, maps_per_step, steps_per_epoch, parameters, prior
                    (no timings, threads or host: the bytes depend on the data, settings and seed only)
    evaluation      the held-out acceptance numbers (cedex.contact.evaluate.evaluate)
    history         logged losses and held-out checks
    state_dict      the weights
"""

from __future__ import annotations

import hashlib
import io
import logging
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import torch

from ..errors import InputError
from ..human_parts import HUMAN_PARTS
from ..io.atomic import atomic_path
from .config import ContactConfig, EvalConfig, ModelConfig, TrainConfig, _plain, model_hash
from .model import ContactCVAE

FORMAT = "cedex.contact.cvae"
FORMAT_VERSION = 1
CHECKPOINT_DIR = Path(__file__).resolve().parent / "checkpoints"
DEFAULT_CHECKPOINT = CHECKPOINT_DIR / "default.pt"
log = logging.getLogger(__name__)
TRAIN_COMMAND = ("cedex contact train --data results/human_contacts --out src/cedex/contact/checkpoints/default.pt")


@dataclass(eq=False)
class LoadedCheckpoint:
    path: Path
    model: ContactCVAE
    config: ContactConfig
    model_hash: str
    data_hash: str
    data_files: list
    stats: dict
    evaluation: dict
    history: list
    sha256: str


def default_checkpoint_path() -> Path:
    return DEFAULT_CHECKPOINT


def resolve_checkpoint(path: str | Path | None) -> Path:
    """``path``, or the shipped default; says clearly when neither exists."""
    if path is not None:
        p = Path(path)
        if not p.is_file():
            raise InputError(p, None, "an existing contact CVAE checkpoint (.pt)", "no such file")
        return p
    if not DEFAULT_CHECKPOINT.is_file():
        raise InputError(DEFAULT_CHECKPOINT, None,
                         "the shipped contact CVAE checkpoint, but none ships yet: train one with "
                         f"`{TRAIN_COMMAND}` (after `cedex human synthesize`) or pass --checkpoint",
                         "no such file")
    return DEFAULT_CHECKPOINT


def save_checkpoint(path: str | Path, model: ContactCVAE, config: ContactConfig, *, data_hash: str,
                    data_files: list, stats: dict, evaluation: dict, history: list) -> Path:
    path = Path(path)
    payload = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "config": config.to_dict(),
        "model": _plain(asdict(model.cfg)),
        "model_hash": model_hash(model.cfg),
        "data_hash": data_hash,
        "data_files": data_files,
        "stats": stats,
        "evaluation": _plain(evaluation),
        "history": history,
        "state_dict": {k: v.detach().cpu().clone() for k, v in model.state_dict().items()},
    }
    buffer = io.BytesIO()  # saved from memory: torch names the archive after a file (here a temp name)
    torch.save(payload, buffer)
    with atomic_path(path, suffix=".pt") as tmp:
        tmp.write_bytes(buffer.getvalue())
    return path


def _known_settings(cfg: dict) -> dict:
    """The checkpoint's config with train/eval settings this code no longer has dropped (they do
    not change what the weights mean; the model section is kept whole and checked strictly)."""
    out = {"model": cfg["model"]}
    for section, cls in (("train", TrainConfig), ("eval", EvalConfig)):
        known = {f.name for f in fields(cls)}
        if isinstance(cfg.get(section), dict):
            dropped = sorted(set(cfg[section]) - known)
            if dropped:
                log.info("checkpoint %s settings no longer used: %s", section, ", ".join(dropped))
            out[section] = {k: v for k, v in cfg[section].items() if k in known}
    return out


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def load_checkpoint(path: str | Path | None = None, expect: ContactConfig | ModelConfig | None = None) -> LoadedCheckpoint:
    """Load and check a checkpoint (the shipped one when ``path`` is None).

    ``expect``: the configuration the caller means to use; a checkpoint built for another
    model configuration is an :class:`InputError` naming the first field that differs.
    """
    path = resolve_checkpoint(path)
    try:
        ck = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:  # noqa: BLE001 - any unreadable file is a user error here
        raise InputError(path, None, "a contact CVAE checkpoint written by `cedex contact train`", f"unreadable ({type(e).__name__}: {e})") from None
    if not isinstance(ck, dict) or ck.get("format") != FORMAT:
        got = ck.get("format") if isinstance(ck, dict) else type(ck).__name__
        raise InputError(path, "format", f"'{FORMAT}' (a checkpoint of `cedex contact train`)", got if got is not None else "missing")
    if ck.get("format_version") != FORMAT_VERSION:
        raise InputError(path, "format_version", str(FORMAT_VERSION), ck.get("format_version"))
    if not isinstance(ck.get("config"), dict) or not isinstance(ck["config"].get("model"), dict):
        raise InputError(path, "config", "the training configuration (with its 'model' section)", "missing")
    cfg = ContactConfig.from_dict(_known_settings(ck["config"]), path)
    if tuple(cfg.model.part_names) != HUMAN_PARTS:
        raise InputError(path, "model.part_names", f"the {len(HUMAN_PARTS)} human parts of this CEDex "
                         f"({', '.join(HUMAN_PARTS)}): the checkpoint was built for another part set",
                         f"{len(cfg.model.part_names)} parts: {', '.join(cfg.model.part_names)}")
    want_hash = model_hash(cfg.model)
    if ck.get("model_hash") != want_hash:
        raise InputError(path, "model_hash", f"{want_hash} (this CEDex's architecture for the checkpoint's model "
                         "settings): the checkpoint was built for another model version or configuration; retrain it",
                         ck.get("model_hash"))
    if expect is not None:
        want = expect.model if isinstance(expect, ContactConfig) else expect
        a, b = _plain(asdict(want)), _plain(asdict(cfg.model))
        for k in a:
            if a[k] != b.get(k):
                raise InputError(path, f"model.{k}", f"a checkpoint built for model.{k} = {a[k]} (the configuration given); "
                                 "it was built for another configuration", b.get(k))
    model = ContactCVAE(cfg.model)
    state = dict(ck["state_dict"]) if isinstance(ck.get("state_dict"), dict) else ck.get("state_dict")
    if isinstance(state, dict):
        # checkpoints from before the fitted sampling prior sample from N(0, I)
        for k, v in model.state_dict().items():
            if k.startswith("prior_") and k not in state:
                state[k] = v
    try:
        model.load_state_dict(state, strict=True)
    except (RuntimeError, KeyError) as e:
        raise InputError(path, "state_dict", f"weights of the model {want_hash[:12]}", str(e).splitlines()[0]) from None
    model.eval()
    return LoadedCheckpoint(
        path=path, model=model, config=cfg, model_hash=want_hash, data_hash=ck.get("data_hash", ""),
        data_files=ck.get("data_files", []), stats=ck.get("stats", {}), evaluation=ck.get("evaluation", {}),
        history=ck.get("history", []), sha256=_sha256(path),
    )
