"""Scenes and the fitted capsule that several test modules share."""

import math

from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.parameters import FpmParams
from fpm_drake.fpm.planar_scene import PlanarScene

FITTED = Capsule(0.2077, 0.444, 0.444)  # the shipped robot's capsule
D_S = FpmParams().translational.safety_distance  # d_s


def doorway_scene(width: float) -> PlanarScene:
    """A long wall on x = 0 (0.1 m thick) with a door of clear width ``width``."""
    half = 0.5 * width
    return PlanarScene(boxes=[[0.0, half + 3.0, math.pi / 2, 3.0, 0.05],
                              [0.0, -half - 3.0, math.pi / 2, 3.0, 0.05]])
