"""Poses, camera projection and the ICRA 2024 pose JSON (SPEC §3).

Pose JSON: {"position_in_meters": {x, y, z}, "rotation_euler_xyz_in_radians": {roll,
pitch, yaw}}, extrinsic XYZ: R = Rz(yaw) Ry(pitch) Rx(roll). Camera frame: Z forward,
X right, Y down.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np


def rotation_from_euler_xyz(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def euler_xyz_from_rotation(r: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`rotation_from_euler_xyz` (pitch in [-pi/2, pi/2])."""
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    if abs(r[2, 0]) < 1.0 - 1e-12:
        roll = math.atan2(r[2, 1], r[2, 2])
        yaw = math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: roll and yaw share one axis; put it all in yaw
        roll = 0.0
        yaw = math.atan2(-r[0, 1], r[1, 1])
    return roll, pitch, yaw


@dataclass(frozen=True)
class Pose:
    """A rigid transform: `rotation` (3x3) and `position` (3,), metres."""

    rotation: np.ndarray
    position: np.ndarray

    @staticmethod
    def identity() -> "Pose":
        return Pose(np.eye(3), np.zeros(3))

    @staticmethod
    def from_euler(position, roll: float, pitch: float, yaw: float) -> "Pose":
        return Pose(rotation_from_euler_xyz(roll, pitch, yaw), np.asarray(position, dtype=float))

    def matrix(self) -> np.ndarray:
        m = np.eye(4)
        m[:3, :3] = self.rotation
        m[:3, 3] = self.position
        return m

    def inverse(self) -> "Pose":
        rt = self.rotation.T
        return Pose(rt, -rt @ self.position)

    def __matmul__(self, other: "Pose") -> "Pose":
        return Pose(self.rotation @ other.rotation, self.rotation @ other.position + self.position)

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Transforms points (..., 3)."""
        return points @ self.rotation.T + self.position

    def euler_xyz(self) -> tuple[float, float, float]:
        return euler_xyz_from_rotation(self.rotation)

    def to_json(self) -> dict:
        roll, pitch, yaw = self.euler_xyz()
        x, y, z = (float(v) for v in self.position)
        return {
            "position_in_meters": {"x": x, "y": y, "z": z},
            "rotation_euler_xyz_in_radians": {"roll": roll, "pitch": pitch, "yaw": yaw},
        }


class DatasetFileError(ValueError):
    """A sample file that is missing or malformed; the message names file and field."""


def _number(d: dict, key: str, path: Path, field: str) -> float:
    if not isinstance(d, dict) or key not in d:
        raise DatasetFileError(f"{path}: missing field `{field}.{key}`")
    v = d[key]
    if not isinstance(v, (int, float)) or not math.isfinite(v):
        raise DatasetFileError(f"{path}: field `{field}.{key}` = {v!r}: expected a finite number")
    return float(v)


def read_json(path: Path) -> dict:
    try:
        return json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise DatasetFileError(f"{path}: file missing") from None
    except json.JSONDecodeError as e:
        raise DatasetFileError(f"{path}: not valid JSON ({e})") from None


def read_pose(path: Path) -> Pose:
    d = read_json(path)
    t = d.get("position_in_meters")
    r = d.get("rotation_euler_xyz_in_radians")
    position = [_number(t, k, path, "position_in_meters") for k in ("x", "y", "z")]
    angles = [_number(r, k, path, "rotation_euler_xyz_in_radians") for k in ("roll", "pitch", "yaw")]
    return Pose.from_euler(position, *angles)


def write_pose(path: Path, pose: Pose) -> None:
    Path(path).write_text(json.dumps(pose.to_json(), indent=4))


@dataclass(frozen=True)
class Intrinsics:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @staticmethod
    def read(path: Path) -> "Intrinsics":
        d = read_json(path)
        res, f, c = d.get("image_resolution"), d.get("focal_lengths_in_pixels"), d.get("principal_point_in_pixels")
        width, height = _number(res, "width", path, "image_resolution"), _number(res, "height", path, "image_resolution")
        if width < 1 or height < 1 or width != int(width) or height != int(height):
            raise DatasetFileError(f"{path}: image_resolution {width} x {height}: expected positive integers")
        return Intrinsics(
            int(width),
            int(height),
            _number(f, "fx", path, "focal_lengths_in_pixels"),
            _number(f, "fy", path, "focal_lengths_in_pixels"),
            _number(c, "cx", path, "principal_point_in_pixels"),
            _number(c, "cy", path, "principal_point_in_pixels"),
        )

    def to_json(self) -> dict:
        return {
            "image_resolution": {"width": self.width, "height": self.height},
            "focal_lengths_in_pixels": {"fx": self.fx, "fy": self.fy},
            "principal_point_in_pixels": {"cx": self.cx, "cy": self.cy},
        }

    def project(self, points_camera: np.ndarray) -> np.ndarray:
        """Pixels (..., 2) [u (column), v (row)] of camera-frame points (..., 3)."""
        p = np.asarray(points_camera, dtype=float)
        z = p[..., 2]
        return np.stack([self.fx * p[..., 0] / z + self.cx, self.fy * p[..., 1] / z + self.cy], axis=-1)

    def scaled(self, sx: float, sy: float) -> "Intrinsics":
        """The intrinsics of the image resized by (sx, sy)."""
        return Intrinsics(round(self.width * sx), round(self.height * sy), self.fx * sx, self.fy * sy, self.cx * sx, self.cy * sy)
