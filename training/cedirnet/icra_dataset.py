"""ICRA 2024 competition samples (SPEC §3) as training examples: the left image, the
depth map and cloth mask where present, the robot-aware crop, and the label: the
annotated grasp's surface point projected into the image (as `cell dataset inspect`
computes it) and the grasp's Euler angles relative to the left camera frame.

A sample that cannot be used raises :class:`DatasetFileError` naming the file and
the reason; :func:`load_samples` logs and skips such samples, so one bad sample never
ends a run.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from .crop import robot_aware_crop
from .geometry import DatasetFileError, Intrinsics, Pose, read_json, read_pose

log = logging.getLogger(__name__)


@dataclass
class GraspLabel:
    pixel: np.ndarray  # (2,) [u, v], full-image pixels
    euler_camera: np.ndarray  # (3,) roll, pitch, yaw of the grasp in the camera frame
    position_camera: np.ndarray  # (3,) grasp position (surface point + depth along z), camera frame
    grasp_depth: float


@dataclass
class IcraSample:
    name: str
    dir: Path
    image: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray | None  # (H, W) float32 metres, NaN where unmeasured
    mask: np.ndarray | None  # (H, W) bool cloth mask (synthetic samples)
    intrinsics: Intrinsics
    world_from_camera: Pose
    left_tcp_world: np.ndarray  # (3,)
    crop: tuple[int, int, int, int]  # [x0, y0, x1, y1)
    grasps: list[GraspLabel]


def _read_image(path: Path, intrinsics: Intrinsics) -> np.ndarray:
    if not path.is_file():
        raise DatasetFileError(f"{path}: file missing")
    try:
        image = np.asarray(Image.open(path).convert("RGB"))
    except Exception as e:  # PIL raises several types for broken files
        raise DatasetFileError(f"{path}: not a readable image ({e})") from None
    if image.shape[:2] != (intrinsics.height, intrinsics.width):
        raise DatasetFileError(f"{path}: image is {image.shape[1]} x {image.shape[0]}, camera_intrinsics.json says {intrinsics.width} x {intrinsics.height}")
    return image


def _read_depth(path: Path, intrinsics: Intrinsics) -> np.ndarray | None:
    if not path.is_file():
        return None
    import tifffile

    try:
        depth = np.asarray(tifffile.imread(path), dtype=np.float32)
    except Exception as e:
        raise DatasetFileError(f"{path}: not a readable TIFF ({e})") from None
    if depth.shape != (intrinsics.height, intrinsics.width):
        raise DatasetFileError(f"{path}: depth is {depth.shape[1]} x {depth.shape[0]}, expected {intrinsics.width} x {intrinsics.height}")
    depth = np.where(np.isfinite(depth) & (depth > 0), depth, np.nan).astype(np.float32)
    if not np.isfinite(depth).any():
        raise DatasetFileError(f"{path}: no valid depth (every value NaN, zero or negative)")
    return depth


def _read_mask(path: Path, intrinsics: Intrinsics) -> np.ndarray | None:
    if not path.is_file():
        return None
    mask = np.asarray(Image.open(path).convert("L")) > 127
    if mask.shape != (intrinsics.height, intrinsics.width):
        raise DatasetFileError(f"{path}: mask is {mask.shape[1]} x {mask.shape[0]}, expected {intrinsics.width} x {intrinsics.height}")
    return mask


def read_grasp_label(sample_dir: Path, world_from_camera: Pose, intrinsics: Intrinsics) -> GraspLabel:
    grasp_dir = sample_dir / "grasp"
    world_from_grasp = read_pose(grasp_dir / "grasp_pose.json")
    annotation_path = grasp_dir / "grasp_annotation.json"
    annotation = read_json(annotation_path)
    depth = annotation.get("grasp_depth")
    if not isinstance(depth, (int, float)) or not np.isfinite(depth) or depth < 0:
        raise DatasetFileError(f"{annotation_path}: field `grasp_depth` = {depth!r}: expected a finite number >= 0")
    camera_from_grasp = world_from_camera.inverse() @ world_from_grasp
    surface = camera_from_grasp.position - depth * camera_from_grasp.rotation[:, 2]
    if surface[2] <= 0:
        raise DatasetFileError(f"{grasp_dir / 'grasp_pose.json'}: the grasp is behind the camera (z = {surface[2]:.3f} m)")
    pixel = intrinsics.project(surface)
    if not (0 <= pixel[0] < intrinsics.width and 0 <= pixel[1] < intrinsics.height):
        raise DatasetFileError(
            f"{grasp_dir / 'grasp_pose.json'}: the grasp projects to pixel ({pixel[0]:.1f}, {pixel[1]:.1f}), outside the {intrinsics.width} x {intrinsics.height} image"
        )
    return GraspLabel(pixel, np.array(camera_from_grasp.euler_xyz()), camera_from_grasp.position, float(depth))


def load_icra_sample(sample_dir: Path) -> IcraSample:
    sample_dir = Path(sample_dir)
    obs = sample_dir / "observation_start"
    intrinsics = Intrinsics.read(obs / "camera_intrinsics.json")
    world_from_camera = read_pose(obs / "camera_pose_in_world.json")
    left_base = read_pose(obs / "arm_left_pose_in_world.json").position
    right_base = read_pose(obs / "arm_right_pose_in_world.json").position
    left_tcp = read_pose(obs / "arm_left_tcp_pose_in_world.json").position
    grasp = read_grasp_label(sample_dir, world_from_camera, intrinsics)
    image = _read_image(obs / "image_left.png", intrinsics)
    depth = _read_depth(obs / "depth_map.tiff", intrinsics)
    mask = _read_mask(obs / "cloth_mask.png", intrinsics)
    crop = robot_aware_crop(intrinsics, world_from_camera, left_base, right_base, left_tcp)
    return IcraSample(sample_dir.name, sample_dir, image, depth, mask, intrinsics, world_from_camera, left_tcp, crop, [grasp])


def sample_dirs(root: Path) -> list[Path]:
    """`root` itself when it is a sample, else its `sample_*` folders, sorted."""
    root = Path(root)
    if (root / "observation_start").is_dir():
        return [root]
    return sorted(p for p in root.glob("sample_*") if p.is_dir())


def load_samples(root: Path, need_depth: bool = False) -> tuple[list[IcraSample], list[tuple[str, str]]]:
    """Every usable sample under `root`, and (sample, reason) for each one skipped."""
    samples, skipped = [], []
    for d in sample_dirs(root):
        try:
            s = load_icra_sample(d)
            if need_depth and s.depth is None:
                raise DatasetFileError(f"{d / 'observation_start' / 'depth_map.tiff'}: file missing (the RGB-D model needs depth)")
            samples.append(s)
        except DatasetFileError as e:
            log.warning("skipping sample %s: %s", d.name, e)
            skipped.append((d.name, str(e)))
    return samples, skipped


def depth_encoding(depth: np.ndarray, intrinsics: Intrinsics, world_from_camera: Pose, left_tcp_world: np.ndarray) -> np.ndarray:
    """SPEC §2's RGB-D channel: signed distance of each pixel's point to the world
    XZ-plane through the holding gripper, [-0.5, 0.5] m mapped to [-1, 1]; 0 where
    there is no depth."""
    h, w = depth.shape
    v, u = np.mgrid[0:h, 0:w].astype(np.float32)
    z = depth
    points = np.stack([(u - intrinsics.cx) / intrinsics.fx * z, (v - intrinsics.cy) / intrinsics.fy * z, z], axis=-1)
    world_y = points @ world_from_camera.rotation[1].astype(np.float32) + np.float32(world_from_camera.position[1])
    encoded = np.clip((world_y - np.float32(left_tcp_world[1])) / 0.5, -1.0, 1.0)
    return np.where(np.isfinite(encoded), encoded, 0.0).astype(np.float32)
