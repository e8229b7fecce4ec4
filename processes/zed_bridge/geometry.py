"""Poses as the cell writes them: `position` + `euler_xyz` (extrinsic XYZ,
R = Rz(yaw) Ry(pitch) Rx(roll), the data set's and cell.toml's convention) and the
contract's column-major 4x4 transforms."""

from __future__ import annotations

import math

import numpy as np


def rotation_from_euler_xyz(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


def euler_xyz_from_rotation(r: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`rotation_from_euler_xyz`, as `icra_dataset::Pose::from_isometry`
    computes it: pitch from atan2 of the column norm keeps digits near +-pi/2."""
    cos_pitch = math.hypot(r[0, 0], r[1, 0])
    pitch = math.atan2(-r[2, 0], cos_pitch)
    if cos_pitch > 1e-10:
        return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])
    # Gimbal lock: only roll -+ yaw is defined; all of it goes into yaw.
    return 0.0, pitch, math.atan2(-r[0, 1], r[1, 1])


def matrix_from_pose(position, euler_xyz) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rotation_from_euler_xyz(*[float(a) for a in euler_xyz])
    m[:3, 3] = [float(p) for p in position]
    return m


def pose_from_matrix(m: np.ndarray) -> tuple[list[float], list[float]]:
    return [float(v) for v in m[:3, 3]], list(euler_xyz_from_rotation(m[:3, :3]))


def column_major(m: np.ndarray) -> list[float]:
    return [float(v) for v in np.asarray(m, dtype=float).T.reshape(16)]


def from_column_major(values) -> np.ndarray:
    return np.array(list(values), dtype=float).reshape(4, 4).T
