"""Pictures and videos of a body on its support (pygame, off-screen or in a window).

>>> scene = scene_from_state(model, state_row, observation_row, trace=centres, time=t)
>>> frame = Renderer().render(scene)        # (320, 480, 3) uint8
>>> write_video(frames, "run.mp4")          # or a GIF when no encoder is present
>>> write_video(side_by_side(frames, other_frames), "both.mp4")
"""

from contractile_gym.rendering.renderer import Renderer
from contractile_gym.rendering.scene import Scene, scene_from_state
from contractile_gym.rendering.video import side_by_side, write_video

__all__ = ["Renderer", "Scene", "scene_from_state", "side_by_side", "write_video"]
