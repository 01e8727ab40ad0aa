"""The physics test (docs/design.md "The physics test"): grasps validated in pybullet (and MuJoCo beside it).

- :mod:`.protocol` -- every parameter (``SimConfig``, the reference and strict profiles), the controller targets;
- :mod:`.hand_urdf` -- the hand as the simulator loads it (one body per finger chain);
- :mod:`.world` -- the pybullet world of one hand x object (``HandAsset``, ``SimWorld``);
- :mod:`.mujoco_world` -- the same test's world in MuJoCo (``MujocoWorld``; ``sim.engines``);
- :mod:`.six_direction` -- the test of one grasp under one profile (``run_six_direction``, failure reasons);
- :mod:`.penetration` -- initial penetration depth and touched object points;
- :mod:`.parallel` -- many grasps across worker processes (``simulate_grasps``);
- :mod:`.run` -- one filter job (``run_filter``), :mod:`.cli` -- ``cedex filter``.
"""
