"""The robot-aware crop (SPEC §2), identical to the Rust one
(`icra_dataset::crop`, `cell dataset inspect` prints it as "crop"): left, right and
lower borders from the two arm bases projected into the image, upper border 5 cm
above the left (holding) gripper's TCP; pixel bounds [x0, y0, x1, y1) clamped to
the image. A crop that comes out empty (a camera that sees the arms from an
unexpected side) falls back to the whole image.
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import Intrinsics, Pose

#: Height of the upper border above the holding gripper's TCP, metres.
ABOVE_GRIPPER_M = 0.05


def robot_aware_crop(
    intrinsics: Intrinsics, world_from_camera: Pose, left_base: np.ndarray, right_base: np.ndarray, left_tcp: np.ndarray
) -> tuple[int, int, int, int]:
    camera_from_world = world_from_camera.inverse()
    points = np.array([left_base, right_base, np.asarray(left_tcp, float) + [0.0, 0.0, ABOVE_GRIPPER_M]], dtype=float)
    in_camera = camera_from_world.apply(points)
    if (in_camera[:, 2] <= 0).any():
        return (0, 0, intrinsics.width, intrinsics.height)
    pixels = intrinsics.project(in_camera)
    (ul, vl), (ur, vr), (_, v_top) = pixels
    x0 = min(max(math.floor(min(ul, ur)), 0), intrinsics.width)
    x1 = min(max(math.ceil(max(ul, ur)), 0), intrinsics.width)
    y0 = min(max(math.floor(v_top), 0), intrinsics.height)
    y1 = min(max(math.ceil(max(vl, vr)), 0), intrinsics.height)
    if x1 <= x0 or y1 <= y0:
        return (0, 0, intrinsics.width, intrinsics.height)
    return (x0, y0, x1, y1)
