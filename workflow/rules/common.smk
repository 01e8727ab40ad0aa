# Config validation, the object list, shards and input functions shared by every rule.
import os
import shlex
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from cedex.errors import CedexError
from cedex.settings import check_run_config, check_stage_sections, run_stage_settings

# the config files, highest precedence first: --configfile (the last given wins), then config/config.yaml
CONFIG_FILES = [
    *reversed(workflow.overwrite_configfiles),
    *(f for f in workflow.configfiles if f not in workflow.overwrite_configfiles),
]
try:  # first our own check: it names the config file that sets the faulty key
    check_run_config(config, CONFIG_FILES)
except CedexError as e:
    raise WorkflowError(f"Error validating config file: {e}") from None
validate(config, schema="../schemas/config.schema.yaml")  # fills in the schema's defaults

os.environ.setdefault("XDG_CACHE_HOME", str(Path(".cache").resolve()))
os.environ.setdefault("HF_HOME", str(Path(".cache/huggingface").resolve()))

from cedex.objects.object_list import read_object_list

SCRIPTS = Path(workflow.basedir) / "workflow" / "scripts"


def _read_objects(path):
    """The object list, or a WorkflowError that names the bad row (line number and object id)."""
    try:
        return read_object_list(path)
    except CedexError as e:
        msg = str(e)
        row = getattr(e, "field", None) or ""
        if row.startswith("row "):
            lineno = row.split(",")[0].split()[1]
            try:
                line = Path(path).read_text(encoding="utf-8").splitlines()[int(lineno) - 1]
                oid = line.split(chr(9))[0].strip()
                msg = f"{msg} (object list row {lineno}: object '{oid}')"
            except (ValueError, IndexError, OSError):
                pass
        raise WorkflowError(f"Error in the object list: {msg}") from None


OBJECT_LIST = config["objects"]
OBJECTS = {e.object_id: e for e in _read_objects(OBJECT_LIST)}
OBJECT_IDS = sorted(OBJECTS)
TRAIN_OBJECTS = [o for o in OBJECT_IDS if OBJECTS[o].split == "train"]
TRAIN_SET = set(TRAIN_OBJECTS)
HANDS = list(config["hands"])  # a list of names, or a mapping name -> spec or model file (or null)
if len(set(HANDS)) != len(HANDS):
    raise WorkflowError(f"config 'hands': each hand once, got {HANDS}")
RESULTS = config.get("results", "results")
# each job's log and benchmark (wall time, memory) beside the results they belong to, so two
# configs with their own results folders do not mix them
LOGS = f"{RESULTS}/logs"
BENCHMARKS = f"{RESULTS}/benchmarks"
SEED = int(config["seed"])
DEVICE = str(config.get("device", "cpu"))
USES_GPU = DEVICE.startswith("cuda")
THREADS = {"optimize": 1, "filter": 1, "human": 1, "contact_train": 1, "contact_sample": 1, **config.get("threads", {})}

# Shards: the sorted object list cut into runs of `shard_size` objects; one job per stage (and
# hand) x shard, whose declared output is the shard's manifest (cedex.io.manifest), not its
# per-object files: Snakemake's DAG then holds a few files per shard, so 10^5 objects do not
# become 10^6 files to track. The jobs still write one file per object at the layout's paths.
# At most `max_shards` shards: Snakemake spends a few ms per job building the DAG (measured:
# tests/benchmarks/bench_dag.py), so 10^5 objects in shards of 4 would be 250 000 jobs.
MAX_SHARDS = int(config.get("max_shards", 2000))
SHARD_SIZE = max(int(config.get("shard_size", 8)), -(-len(OBJECT_IDS) // MAX_SHARDS))


def _shards(ids, size):
    out = {}
    for n, start in enumerate(range(0, len(ids), size)):
        out[f"s{n:05d}"] = ids[start : min(len(ids), start + size)]
    return out


SHARDS = _shards(OBJECT_IDS, SHARD_SIZE)
SHARD_OF = {o: s for s, objs in SHARDS.items() for o in objs}
TRAIN_SHARDS = {s: [o for o in objs if o in TRAIN_SET] for s, objs in SHARDS.items()}
TRAIN_SHARDS = {s: objs for s, objs in TRAIN_SHARDS.items() if objs}


wildcard_constraints:
    object="[A-Za-z0-9_.-]+",
    hand="|".join(HANDS),
    stage="optimize|sim|human|contact",
    shard=r"s[0-9]+",


# ---------------------------------------------------------------------------- paths
# The one results layout (cedex.layout), shared with the Python code (dataset build, paper tables).
from cedex.io.manifest import remove_stale_manifests
from cedex.layout import ResultsLayout, job_name

LAYOUT = ResultsLayout(RESULTS)
object_file = LAYOUT.object_file
contact_file = LAYOUT.contact_file
grasps_file = LAYOUT.grasps_file  # (hand, object, setting=None)
filtered_file = LAYOUT.filtered_file  # (hand, object, setting=None)
human_contact_file = LAYOUT.human_contact_file
human_report_file = LAYOUT.human_report_file
manifest = LAYOUT.manifest  # (stage, shard, hand=None, setting=None): what a shard job declares
shard_cache = LAYOUT.shard_cache  # (job): a shard job's finished objects, restored by its rerun
stage_config = LAYOUT.stage_config  # (stage, setting=None): the settings file a stage's CLI reads

# A manifest whose per-object files went missing (deleted by hand) or changed size no longer
# holds: removing it here, before the DAG is built, makes Snakemake rerun that shard's job and
# what depends on it, as it would for a deleted output. Only the main Snakemake process does it
# (a cluster job's own Snakemake parses this file too, and must not walk the whole results tree).
if workflow.is_main_process:
    for _m, _why in remove_stale_manifests(LAYOUT.manifest_roots()):
        print(f"{_m}: {_why}; that shard's job runs again", file=sys.stderr)


def _run_shard_manifests(stage, objs=None):
    """The manifests of a per-object stage shared by every hand (objects, contacts) for the run's
    shards holding ``objs`` (all shards by default)."""
    shards = SHARDS if objs is None else sorted({SHARD_OF[o] for o in objs})
    return [manifest(stage, s) for s in shards]


def object_manifests(objs=None):
    return _run_shard_manifests("objects", objs)


def contact_manifests(objs=None):
    return _run_shard_manifests("contacts", objs)


def grasps_manifests(hand=None):
    return [manifest("grasps", s, h) for h in ([hand] if hand else HANDS) for s in SHARDS]


def filtered_manifests(hand=None):
    return [manifest("filtered", s, h) for h in ([hand] if hand else HANDS) for s in SHARDS]


def hand_urdfs():
    return expand(f"{RESULTS}/hands/{{hand}}/{{hand}}.urdf", hand=HANDS)


def hand_stats_files():
    return expand(f"{RESULTS}/stats/{{hand}}.json", hand=HANDS)


STATS_PLOTS = ("success_per_hand.png", "diversity_per_hand.png", "penetration_hist.png")


def stats_summary_files():
    return [f"{RESULTS}/stats/{p}" for p in ("summary.json", *STATS_PLOTS)]


# ---------------------------------------------------------------------------- hands
# A hand is a built-in name, or a name given a file in config 'hand_specs' or in the mapping form
# of 'hands': a spec (.yaml), or a URDF/MJCF model that the rule onboard_hand turns into a spec
# (results/hands/{hand}/{hand}.yaml, with its report) before any job uses it.
from cedex.hands.registry import MODEL_SUFFIXES, check_hand_source

HAND_SOURCES = {
    **config.get("hand_specs", {}),
    **({h: s for h, s in config["hands"].items() if s} if isinstance(config["hands"], dict) else {}),
}
ONBOARDED = {h: s for h, s in HAND_SOURCES.items() if h in HANDS and Path(s).suffix.lower() in MODEL_SUFFIXES}


def onboarded_spec(hand):
    return f"{RESULTS}/hands/{hand}/{hand}.yaml"


def hand_arg(hand):
    """What the CLIs get as --hand: the built-in name, or the spec file the config names (or onboards)."""
    return onboarded_spec(hand) if hand in ONBOARDED else str(HAND_SOURCES.get(hand, hand))


def hand_spec_path(hand):
    from cedex.hands.registry import resolve_spec_path

    # checked here, when the DAG is built: a dry run already names what is wrong with a hand
    try:
        if hand in ONBOARDED:
            check_hand_source(ONBOARDED[hand])
            return onboarded_spec(hand)
        path = str(resolve_spec_path(hand_arg(hand)))
        check_hand_source(path)
        return path
    except CedexError as e:
        raise WorkflowError(f"config 'hands': {hand}: {e}") from None


HAND_SPECS = {h: hand_spec_path(h) for h in HANDS}


def hand_spec_input(wildcards):
    """The spec file of a hand: built in, given in the config, or onboarded from a model."""
    return HAND_SPECS[wildcards.hand]


# ---------------------------------------------------------------------------- ingest
def ingest_args():
    """Command-line flags of `cedex objects prepare-list` from config['ingest']."""
    ing = config.get("ingest", {})
    flags = {
        "n_points": "--n-points",
        "sdf_resolution": "--sdf-resolution",
        "density": "--density",
        "collision": "--collision",
    }
    out = [f"{flag} {ing[key]}" for key, flag in flags.items() if key in ing]
    out.append(f"--seed {SEED}")
    return " ".join(out)


# ---------------------------------------------------------------------------- shard jobs
def shard_meshes(wildcards):
    """The mesh files of a shard's objects that are files (builtin: primitives are not)."""
    return [OBJECTS[o].resolved for o in SHARDS[wildcards.shard] if Path(OBJECTS[o].resolved).is_file()]


def shard_rows(wildcards):
    """A shard's object-list rows (a changed path, unit or scale reruns the shard: params trigger)."""
    return [[o, OBJECTS[o].path, OBJECTS[o].unit, OBJECTS[o].scale] for o in SHARDS[wildcards.shard]]


# ---------------------------------------------------------------------------- stage settings
def stage_settings(stage):
    """The mapping written to results/config/{stage}.yaml (cedex.settings.run_stage_settings)."""
    return run_stage_settings(config, stage)


try:  # the stages' checks across fields (top_k <= n_init, ...), before any job runs
    check_stage_sections(config, CONFIG_FILES)
except CedexError as e:
    raise WorkflowError(f"Error validating config file: {e}") from None


# ---------------------------------------------------------------------------- contact model
CONTACT = config.get("contact", {})
CONTACT_MAPS = int(CONTACT.get("maps", 64))
CHECKPOINT_SETTING = str(CONTACT.get("checkpoint", "shipped"))
TRAINED_CHECKPOINT = f"{RESULTS}/contact_model/cvae.pt"
TRAINED_SIDE_FILES = {k: f"{RESULTS}/contact_model/cvae.{k}" for k in ("losses.png", "eval.json")}
TRAIN_DATA = str(CONTACT.get("train_data", "human"))


def _checkpoint_path():
    if CHECKPOINT_SETTING == "trained":
        return TRAINED_CHECKPOINT
    if CHECKPOINT_SETTING == "shipped":
        from cedex.contact.checkpoint import DEFAULT_CHECKPOINT

        if not Path(DEFAULT_CHECKPOINT).is_file():
            raise WorkflowError(
                f"config 'contact.checkpoint: shipped': the shipped checkpoint {DEFAULT_CHECKPOINT} is absent; "
                "set 'contact.checkpoint: trained' (the workflow trains one) or a checkpoint path"
            )
        return str(DEFAULT_CHECKPOINT)
    return CHECKPOINT_SETTING


def checkpoint_input(wildcards):
    return _checkpoint_path()


def contact_training_inputs(wildcards):
    if TRAIN_DATA == "synthetic":
        return [f"{RESULTS}/contact_model/synthetic"]
    if not TRAIN_OBJECTS:
        raise WorkflowError("contact.checkpoint: trained needs at least one object with split 'train'")
    return [manifest("human_contacts", s) for s in TRAIN_SHARDS]


# ---------------------------------------------------------------------------- audit sample
AUDIT = config.get("audit", {})


def _audit_pairs():
    """(hand, object) pairs that get a .rrd: config audit.pairs ("hand/object"), or else
    audit.per_hand objects per hand drawn from the object list with a seeded generator
    (test objects first)."""
    if "pairs" in AUDIT:
        pairs = []
        for p in AUDIT["pairs"]:
            hand, _, obj = p.partition("/")
            if hand not in HANDS or obj not in OBJECTS:
                raise WorkflowError(
                    f"config 'audit.pairs': {p!r}: expected HAND/OBJECT with a configured hand ({', '.join(HANDS)}) "
                    "and an object of the object list"
                )
            pairs.append((hand, obj))
        return pairs
    import numpy as np

    from cedex.seeding import derive_seed

    n = int(AUDIT.get("per_hand", 1))
    pairs = []
    for hand in HANDS:
        rng = np.random.default_rng(derive_seed(SEED, "audit", hand))
        test = [o for o in OBJECT_IDS if OBJECTS[o].split == "test"]
        rest = [o for o in OBJECT_IDS if OBJECTS[o].split != "test"]
        order = [*(test[i] for i in rng.permutation(len(test))), *(rest[i] for i in rng.permutation(len(rest)))]
        pairs.extend((hand, o) for o in order[:n])
    return pairs


AUDIT_PAIRS = _audit_pairs()
AUDIT_TRAJECTORY = bool(AUDIT.get("trajectory", True))


def audit_files():
    return [LAYOUT.audit_file(h, o) for h, o in AUDIT_PAIRS]


def trajectory_objects(hand, objects):
    """Objects of a filter shard whose physics test also records the object's trajectory (the audited ones)."""
    if not AUDIT_TRAJECTORY:
        return []
    return [o for o in objects if (hand, o) in AUDIT_PAIRS]


def trajectory_flag(hand, objs, setting=None):
    """`--trajectory OUT...` for the audited objects of a default-run filter shard ('' otherwise)."""
    t = trajectory_objects(hand, objs) if setting is None else []
    return " ".join(["--trajectory", *(filtered_file(hand, o) for o in t)]) if t else ""


# ---------------------------------------------------------------------------- resources
GPU_STAGES = ("optimize", "human", "contact_train")


def stage_resources(stage, **defaults):
    """A stage's job resources: the rule's defaults, a GPU for the tensor stages where config
    device is cuda (SLURM: --gpus=1 per job), then config resources.{stage} (e.g. a
    slurm_partition or runtime for every shard job of the stage)."""
    res = dict(defaults)
    if USES_GPU and stage in GPU_STAGES:
        res["gpu"] = 1
    res.update(config.get("resources", {}).get(stage, {}))
    return res


# ---------------------------------------------------------------------------- dataset
DATASET = config.get("dataset", {})


def _card_flags():
    flags = []
    if "license" in DATASET:
        flags.append(f"--license {DATASET['license']}")
    if "pretty_name" in DATASET:
        flags.append(f"--pretty-name {shlex.quote(DATASET['pretty_name'])}")
    return " ".join(flags)


# ---------------------------------------------------------------------------- the paper's tables
# Settings of the tables (cedex.paper.config, config key `paper:`): each setting's optimize and
# filter jobs are the rules of optimize.smk / filter.smk under results/paper/{setting}/, on the
# tables' objects cut into shards as the run's are (workflow/rules/paper.smk).
from cedex.paper.config import paper_plan

try:
    PAPER = paper_plan(config, {o: e.split for o, e in OBJECTS.items()}, CONFIG_FILES)
except CedexError as e:
    raise WorkflowError(f"Error validating config file: {e}") from None
PAPER_SHARDS = _shards(list(PAPER.objects), SHARD_SIZE)
# the wildcard of the optimize and filter rules' setting: None (the default run's rule) or the
# settings of the tables (the `_paper` rule, results/paper/{setting}/...)
SETTING_WILDCARDS = [None, *(["{setting}"] if PAPER.settings else [])]
if PAPER.settings:

    wildcard_constraints:
        setting="|".join(PAPER.settings),



def _setting(wildcards):
    return getattr(wildcards, "setting", None)


def shard_objects(wildcards):
    """The objects of a job's shard: a run shard, or a shard of the tables' objects (a setting's job)."""
    return (SHARDS if _setting(wildcards) is None else PAPER_SHARDS)[wildcards.shard]


def shard_rule_name(stage, setting):
    return stage if setting is None else f"{stage}_paper"


def all_cores(wildcards):
    """Every core of the run (--cores); 1 where none is given (a dry run), where no job runs."""
    try:
        return workflow.cores
    except WorkflowError:
        return 1


def paper_filtered_manifests():
    return [manifest("filtered", sh, h, s) for s in PAPER.settings for h in PAPER.hands_of(s) for sh in PAPER_SHARDS]


def paper_tables_spec():
    """What rule paper_tables aggregates (cedex.paper.tables.TablesSpec; the paths follow from the layout)."""
    return {
        "results": RESULTS,
        "settings": list(PAPER.settings),
        "hands": list(PAPER.hands),
        "ablation_hands": list(PAPER.ablation_hands),
        "objects": list(PAPER.objects),
        "shards": PAPER_SHARDS,
        "timing_hands": list(PAPER.timing_hands),
        "timing_setting": PAPER.timing_setting(),
        "split": PAPER.split,
        "object_list": str(OBJECT_LIST),
        "seed": SEED,
        "config_files": [str(f) for f in CONFIG_FILES],
        "contact": {"checkpoint": str(_checkpoint_path()), "maps": CONTACT_MAPS},
    }
