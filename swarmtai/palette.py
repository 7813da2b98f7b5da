"""Colours shared by the rerun recordings (one per robot, and the dead-robot grey)."""

import numpy as np

ROBOT_COLOURS = np.array(
    [
        [228, 26, 28],
        [55, 126, 184],
        [77, 175, 74],
        [152, 78, 163],
        [255, 127, 0],
        [166, 86, 40],
        [247, 129, 191],
        [153, 153, 153],
    ],
    np.uint8,
)
DEAD = np.array([110, 110, 110], np.uint8)
