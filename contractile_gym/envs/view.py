"""What an environment shows of body ``i``: its scene, with the task's target and adhesion
level, turned so that the support appears at its incline (the physics runs in the
support's frame, docs/envs.md "Incline")."""

from __future__ import annotations

import math

import numpy as np

from contractile_gym.envs.core import EnvCore
from contractile_gym.rendering.scene import Scene, scene_from_state


def body_scene(core: EnvCore, i: int, trace: np.ndarray | None, caption: str) -> Scene:
    b = core.batch
    scene = scene_from_state(core.models[i], b.state[i], core.rows[i], trace=trace,
                             time=float(b.t[i]), caption=caption,
                             packed=(b.prm[i], b.iprm[i], b.verts[i]))
    if "target" in core.task.state_names:
        scene.target = np.array([core.task_state[i, core.task.state_names.index("target")],
                                 0.0])
    if core.adhesion_channel:
        scene.adhesion = float(core.adhesion[i])
    return scene.rotated(math.radians(core.config.incline))
