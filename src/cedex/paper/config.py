"""What `snakemake paper_tables` runs: the settings, their hands and objects (config key ``paper:``).

A setting is the run's ``optimize`` section with the setting's overrides (:data:`SETTINGS`, then
``paper.overrides.{setting}`` of the config); its jobs are the workflow's optimize and filter rules
under ``results/paper/{setting}/`` (:mod:`cedex.layout`). Objects and contact maps are the run's,
shared by every setting: the ablations compare paired runs (same maps, same initial poses).
Imported by the workflow when the DAG is built: no heavy imports here.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

from ..errors import InputError
from ..settings import config_source, run_stage_settings, validate_section

#: setting -> optimize overrides. "default" is this project's method as the run configures it
#: (selection: quality unless the run says otherwise); "paper" is the paper's method (lowest-energy
#: selection, aligned maps, every physics loss); the ablations change one thing of "paper" each.
SETTINGS: dict[str, dict] = {
    "default": {},
    "paper": {"alignment": "aligned", "physics_losses": "all", "selection": "energy"},
    "agnostic": {"alignment": "agnostic", "physics_losses": "all", "selection": "energy"},
    "physics_none": {"alignment": "aligned", "physics_losses": "none", "selection": "energy"},
    "physics_spf": {"alignment": "aligned", "physics_losses": "spf", "selection": "energy"},
    "physics_spf_erf": {"alignment": "aligned", "physics_losses": "spf_erf", "selection": "energy"},
}
TABLE1_SETTINGS = ("paper", "default")
TABLE3_SETTINGS = ("paper", "agnostic")
TABLE4_SETTINGS = ("physics_none", "physics_spf", "physics_spf_erf", "paper")
SETTING_LABELS = {
    "default": "CEDex, this project's default",
    "paper": "CEDex, the paper's method",
    "agnostic": "without kinematic alignment (GenDexGrasp's hand-agnostic loss)",
    "physics_none": "no physics losses",
    "physics_spf": "SPF",
    "physics_spf_erf": "SPF + ERF",
}
TABLE3_LABELS = {"paper": "with alignment", "agnostic": "without alignment"}
TABLE4_LABELS = {"physics_none": "none", "physics_spf": "SPF", "physics_spf_erf": "SPF + ERF",
                 "paper": "SPF + ERF + SRF (all)"}
SELECTION_LABELS = {"energy": "the lowest energies (the paper's rule)",
                    "quality": "the best contact quality (this project's rule)"}
HAND_LABELS = {"barrett": "Barrett", "allegro": "Allegro", "shadow": "Shadow", "robotiq3f": "Robotiq-3F",
               "leap": "LEAP"}


def hand_label(hand: str) -> str:
    return HAND_LABELS.get(hand, hand)


@dataclass(frozen=True)
class PaperPlan:
    """The tables' jobs: settings, the hands of each, the objects, the timed runs."""

    settings: tuple[str, ...]
    hands: tuple[str, ...]  # Table I (settings paper, default)
    ablation_hands: tuple[str, ...]  # Tables III and IV (the other settings)
    objects: tuple[str, ...]  # sorted object ids
    split: str | None  # the split the objects are, None where chosen by id
    overrides: dict[str, dict]  # setting -> optimize overrides (SETTINGS + paper.overrides)
    timing_hands: tuple[str, ...]  # empty: no timed runs
    timing_grasps: int = 64
    timing_threads: int = 1

    def hands_of(self, setting: str) -> tuple[str, ...]:
        return self.hands if setting in TABLE1_SETTINGS else self.ablation_hands

    def optimize_settings(self, config: Mapping, setting: str) -> dict:
        """``{"optimize": mapping}`` of a setting: what results/paper/{setting}/config/optimize.yaml holds."""
        s = run_stage_settings(dict(config), "optimize")
        s["optimize"].update(self.overrides[setting])
        return s

    def timing_setting(self) -> str:
        """The setting whose optimiser the timed runs use: the paper's method where it runs."""
        return "paper" if "paper" in self.settings else self.settings[0]


def _subset(got: Iterable[str] | None, allowed: Iterable[str], field: str, file, what: str) -> tuple[str, ...] | None:
    if got is None:
        return None
    got, allowed = list(got), list(allowed)
    bad = [x for x in got if x not in allowed]
    if bad or len(set(got)) != len(got):
        raise InputError(file, field, f"{what} without repeats ({', '.join(allowed)})", ", ".join(bad) or got)
    return tuple(got)


def _no_tables(hands: tuple[str, ...], split: str | None) -> PaperPlan:
    """The plan of a run without the tables' jobs."""
    return PaperPlan(settings=(), hands=hands, ablation_hands=hands, objects=(), split=split, overrides={},
                     timing_hands=())


def paper_plan(config: Mapping, splits: Mapping[str, str], files: Iterable[str | Path] = ()) -> PaperPlan:
    """The plan of the run config's ``paper:`` section (none: no tables' jobs); ``splits`` maps the object
    list's ids to their split. A bad key is an InputError naming the config file that sets it."""
    files = list(files)
    paper = dict(config.get("paper") or {})
    hands = tuple(config["hands"])

    def src(*keys):
        return config_source(files, ["paper", *keys])

    split = paper.get("split", "test")
    if "paper" not in config:  # no `paper:` section: the run has no tables' jobs (a large object list's DAG
        # would otherwise carry every setting's rules for its test objects); paper_tables says what to add
        return _no_tables(hands, None)
    if paper.get("objects") is not None:
        objects = _subset(paper["objects"], sorted(splits), "paper.objects", src("objects"), "object ids of the list")
        split = None
    else:
        objects = tuple(o for o in sorted(splits) if split == "all" or splits[o] == split)
        if not objects and "split" in paper:
            raise InputError(src("split"), "paper.split", "a split with objects in the object list", split)
        if not objects:  # a run without test objects and no `paper:` split: no tables (paper_tables says so)
            return _no_tables(hands, split)
    settings = _subset(paper.get("settings"), SETTINGS, "paper.settings", src("settings"), "setting names") \
        or tuple(SETTINGS)
    ablation = _subset(paper.get("ablation_hands"), hands, "paper.ablation_hands", src("ablation_hands"),
                       "hands of config 'hands'") or hands
    timing = dict(paper.get("timing") or {})
    t_hands = _subset(timing.get("hands"), hands, "paper.timing.hands", src("timing", "hands"),
                      "hands of config 'hands'") or hands
    extra = dict(paper.get("overrides") or {})
    overrides = {s: {**SETTINGS[s], **dict(extra.get(s) or {})} for s in settings}
    plan = PaperPlan(settings=settings, hands=hands, ablation_hands=ablation, objects=objects, split=split,
                     overrides=overrides, timing_hands=t_hands if timing.get("enabled", True) else (),
                     timing_grasps=int(timing.get("grasps", 64)), timing_threads=int(timing.get("threads", 1)))
    for s in settings:
        check_setting(plan.optimize_settings(config, s)["optimize"], src("overrides", s), s)
    return plan


def check_setting(optimize: dict, file, setting: str) -> None:
    """A setting's optimize mapping against the schema and OptimizeConfig's checks (top_k <= n_init, ...)."""
    from ..optimize.config import OptimizeConfig

    try:
        validate_section("optimize", optimize, file)
        OptimizeConfig.from_dict(optimize, None)
    except InputError as e:
        key = (e.field or "").removeprefix("optimize").lstrip(".")
        raise InputError(file, f"paper.overrides.{setting}" + (f".{key}" if key else ""), e.expected, e.got) from None

