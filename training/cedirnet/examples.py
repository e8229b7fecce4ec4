"""From a loaded sample to the network's input and training targets: crop window,
augmentation, resize to the model size (aspect ratio not kept, as the authors'), the
ImageNet normalisation, the optional depth channel, and the target fields of SPEC §2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from PIL import Image

from .augment import BACKGROUND_DEPTH_M, AugmentSettings, colour_jitter, flip_and_rotate, replace_background, scaled_window
from .fields import box_mask, centre_fields, centre_ignore_mask, direction_weights
from .geometry import Pose, euler_xyz_from_rotation, rotation_from_euler_xyz
from .icra_dataset import GraspLabel, IcraSample, depth_encoding
from .vicos_dataset import TowelImage

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)
#: Grasp points per example kept for evaluation (the cell publishes at most 64 candidates).
MAX_POINTS = 64


@dataclass
class Example:
    name: str
    image: np.ndarray  # (H, W, 3) uint8, the full image
    depth_channel: np.ndarray | None  # (H, W) float32 in [-1, 1], the RGB-D input channel
    depth_m: np.ndarray | None  # (H, W) metres, NaN unmeasured
    mask: np.ndarray | None  # (H, W) bool cloth mask
    window: tuple[int, int, int, int]  # the crop [x0, y0, x1, y1)
    points: np.ndarray  # (N, 2) full-image pixels
    angles: np.ndarray  # (N, A) radians: roll, pitch, yaw (6dof) or the in-image angle (3dof)


def canonical_euler(label: GraspLabel, world_from_camera: Pose) -> np.ndarray:
    """The grasp's camera-frame Euler angles with its Y axis up in the world: SPEC §3's
    older samples annotate Y = world -Z, the newer ones +Z; the parallel gripper turned
    by pi about its approach axis is the same grasp, so training sees one convention."""
    rotation = rotation_from_euler_xyz(*label.euler_camera)
    if (world_from_camera.rotation @ rotation)[2, 1] < 0:
        rotation = rotation @ np.diag([-1.0, -1.0, 1.0])
    return np.array(euler_xyz_from_rotation(rotation))


def from_icra(sample: IcraSample, variant: str) -> Example:
    depth_channel = None
    if sample.depth is not None:
        depth_channel = depth_encoding(sample.depth, sample.intrinsics, sample.world_from_camera, sample.left_tcp_world)
    points = np.array([g.pixel for g in sample.grasps])
    euler = np.array([canonical_euler(g, sample.world_from_camera) for g in sample.grasps])
    angles = euler if variant == "6dof" else euler[:, 2:3]
    return Example(sample.name, sample.image, depth_channel, sample.depth, sample.mask, sample.crop, points, angles)


def from_towel(towel: TowelImage) -> Example:
    h, w = towel.image.shape[:2]
    depth_channel = None
    if towel.depth is not None:
        # No gripper pose in this format: the raw-distance encoding (comparable in
        # the paper), 0.5..2.5 m mapped to [-1, 1].
        depth_channel = np.nan_to_num(np.clip((towel.depth - 1.5) / 1.0, -1, 1), nan=0.0).astype(np.float32)
    return Example(towel.name, towel.image, depth_channel, towel.depth, None, (0, 0, w, h), towel.points, towel.angles[:, None])


def _resize(array: np.ndarray, size: tuple[int, int], nearest: bool = False) -> np.ndarray:
    h, w = size
    if array.dtype == bool:
        return np.asarray(Image.fromarray(array.astype(np.uint8) * 255).resize((w, h), Image.NEAREST)) > 127
    if array.ndim == 2:
        return np.asarray(Image.fromarray(array.astype(np.float32), "F").resize((w, h), Image.NEAREST if nearest else Image.BILINEAR))
    return np.asarray(Image.fromarray(array).resize((w, h), Image.BILINEAR))


def input_tensor(image: np.ndarray, depth_channel: np.ndarray | None) -> torch.Tensor:
    """(C, H, W) float32: normalised RGB, then the depth channel when given."""
    x = (image.astype(np.float32) / 255.0 - np.array(IMAGENET_MEAN, np.float32)) / np.array(IMAGENET_STD, np.float32)
    channels = [x.transpose(2, 0, 1)]
    if depth_channel is not None:
        channels.append(depth_channel[None].astype(np.float32))
    return torch.from_numpy(np.ascontiguousarray(np.concatenate(channels, axis=0)))


def training_example(
    ex: Example, size: tuple[int, int], depth_input: bool, settings: AugmentSettings, rng: np.random.Generator, backgrounds: list[np.ndarray] | None = None
) -> dict[str, torch.Tensor]:
    """The input and targets of one example at model `size` (H, W)."""
    h_img, w_img = ex.image.shape[:2]
    if depth_input and ex.depth_channel is None:
        raise ValueError(f"{ex.name}: the RGB-D model needs depth")
    window = scaled_window(ex.window, rng.uniform(*settings.scale_range), w_img, h_img)
    x0, y0, x1, y1 = window
    image = ex.image[y0:y1, x0:x1]
    extra = []
    if depth_input:
        extra.append(ex.depth_channel[y0:y1, x0:x1])
    mask = ex.mask[y0:y1, x0:x1] if ex.mask is not None else None
    depth_m = ex.depth_m[y0:y1, x0:x1] if ex.depth_m is not None else None
    points = ex.points - [x0, y0]
    angles = ex.angles.copy()

    if rng.random() < settings.colour_p:
        image = colour_jitter(image, rng, settings.colour_strength)
    if backgrounds and rng.random() < settings.background_p:
        by_mask = mask is not None and (depth_m is None or rng.random() < settings.background_mask_p)
        keep = mask if by_mask else (np.nan_to_num(depth_m, nan=np.inf) <= BACKGROUND_DEPTH_M if depth_m is not None else None)
        if keep is not None:
            image = replace_background(image, keep, backgrounds[rng.integers(len(backgrounds))])
    if settings.flips_and_rotations:
        maps = extra + ([mask.astype(np.uint8)] if mask is not None else [])
        image, points, flipped, maps = flip_and_rotate(image, points, angles[:, 0], rng, maps)
        angles = flipped[:, None]
        if mask is not None:
            mask = maps.pop().astype(bool)
        extra = maps

    ch, cw = image.shape[:2]
    h, w = size
    scale = np.array([w / cw, h / ch])
    points = points * scale
    inside = (points[:, 0] >= 0) & (points[:, 0] < w) & (points[:, 1] >= 0) & (points[:, 1] < h)
    points, angles = points[inside][:MAX_POINTS], angles[inside][:MAX_POINTS]
    image = _resize(image, size)
    depth_channel = _resize(extra[0], size) if depth_input else None

    f = centre_fields(points, h, w)
    boxes = box_mask(points, h, w)
    ignore = centre_ignore_mask(f)
    orientation = np.zeros((2 * angles.shape[1], h, w), np.float32)
    if len(points):
        per_pixel = angles[f.nearest]  # (H, W, A)
        for a in range(angles.shape[1]):
            orientation[2 * a] = np.sin(per_pixel[..., a])
            orientation[2 * a + 1] = np.cos(per_pixel[..., a])
    seg = _resize(mask, size) if mask is not None else np.zeros((h, w), bool)
    return {
        "input": input_tensor(image, depth_channel),
        "c": torch.from_numpy(np.stack([f.c_sin, f.c_cos])),
        "r": torch.from_numpy(f.r[None]),
        "seg": torch.from_numpy(seg[None].astype(np.float32)),
        "has_seg": torch.tensor(mask is not None),
        "orientation": torch.from_numpy(orientation),
        "box": torch.from_numpy(boxes[None]),
        "direction_valid": torch.from_numpy((boxes & ~ignore)[None]),
        "direction_weight": torch.from_numpy(direction_weights(f, boxes, ignore)[None]),
        # Padded to MAX_POINTS so examples batch; `count` says how many are real.
        "points": torch.from_numpy(np.pad(points, ((0, MAX_POINTS - len(points)), (0, 0)), constant_values=-1).astype(np.float32)),
        "angles": torch.from_numpy(np.pad(angles, ((0, MAX_POINTS - len(angles)), (0, 0)), constant_values=np.nan).astype(np.float32)),
        "count": torch.tensor(len(points)),
    }
