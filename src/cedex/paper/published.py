"""Published numbers the tables show beside ours (docs/design.md "Reference numbers").

They come from the CEDex paper (Wu et al.): Isaac Gym, 10 unseen ContactDB/YCB
objects: another simulator, another object set, another machine. They are never
compared by a test; the tables label every one of them.
"""

from __future__ import annotations

LABEL = "published, other simulator (Isaac Gym)"
SOURCE = "CEDex (Wu et al.), Table I/III/IV and speed: Isaac Gym, 10 unseen ContactDB/YCB objects"

#: Table I: success rate (%) per hand; "average" is over the hands the paper averages (Barrett, Allegro, Shadow)
SUCCESS = {
    "CEDex": {"barrett": 93.1, "allegro": 88.1, "shadow": 85.0, "robotiq3f": 91.9, "average": 88.7},
    "DRO-Grasp": {"barrett": 87.3, "allegro": 92.3, "shadow": 83.0, "average": 87.5},
    "DFC": {"barrett": 86.3, "allegro": 76.2, "shadow": 58.8, "average": 73.8},
    "GenDexGrasp": {"barrett": 67.0, "allegro": 51.0, "shadow": 54.2, "average": 57.4},
}
#: Table I: average diversity (rad); per-hand values are not in docs/design.md
DIVERSITY_AVERAGE = {"CEDex": 0.512, "DFC": 0.474, "DRO-Grasp": 0.450}
#: the hands the published average is taken over
AVERAGE_HANDS = ("barrett", "allegro", "shadow")

#: Table III: success (%) with / without kinematic alignment (only "without" is given)
TABLE3 = {"agnostic": 27.7}
#: Table IV: success (%) by physics losses
TABLE4 = {"physics_none": 30.9, "physics_spf": 86.7, "physics_spf_erf": 87.2, "paper": 89.3}

#: speed, as published (each on its own GPU)
TIMING = [
    {"method": "CEDex", "value": "7.8 s and 684 MiB GPU memory per 64 grasps", "device": "NVIDIA A100"},
    {"method": "DRO-Grasp", "value": "0.65 s per grasp", "device": "GPU"},
    {"method": "GenDexGrasp", "value": "19.7 s per 64 grasps", "device": "GPU"},
    {"method": "BODex", "value": "over 49 grasps/s", "device": "one NVIDIA RTX 3090"},
]
CEDEX_S_PER_64 = 7.8
CEDEX_MIB_PER_64 = 684.0

#: targets the issue reports against (not asserted by tests)
TARGETS = {
    "success_average_reference_pct": 88.7,
    "diversity_average": 0.512,
    "alignment": "success with alignment far above success without",
    "physics": "SPF the largest single gain of Table IV",
}


def published() -> dict:
    """Everything above as one JSON-ready mapping."""
    return {
        "label": LABEL,
        "source": SOURCE,
        "success_pct": SUCCESS,
        "success_average_hands": list(AVERAGE_HANDS),
        "diversity_average": DIVERSITY_AVERAGE,
        "table3_success_pct": TABLE3,
        "table4_success_pct": TABLE4,
        "timing": TIMING,
        "targets": TARGETS,
    }
