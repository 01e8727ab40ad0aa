"""The paper's numbers (docs/design.md "Reference numbers": Isaac Gym, 10 unseen ContactDB/YCB
objects), shown beside ours in the stats and plots."""

from __future__ import annotations

SOURCE = "CEDex (Wu et al.), Isaac Gym, 10 unseen ContactDB/YCB objects"

#: CEDex's success rate per hand (fraction)
SUCCESS = {"barrett": 0.931, "allegro": 0.881, "shadow": 0.850, "robotiq3f": 0.919}
#: average diversity (rad) over hands
DIVERSITY_AVERAGE = {"CEDex": 0.512, "DFC": 0.474, "DRO-Grasp": 0.450}


def reference_success(hand: str) -> float | None:
    """The paper's success rate of ``hand`` (also for test names such as ``allegro_urdf``)."""
    name = hand.lower()
    if name in SUCCESS:
        return SUCCESS[name]
    base = name.split("_")[0]
    return SUCCESS.get(base)
