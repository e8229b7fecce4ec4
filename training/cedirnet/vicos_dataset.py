"""The ViCoS Towel dataset format used for CeDiRNet-3DoF pre-training (SPEC §2): a
folder with `annotations.json` that maps each image path (relative to the folder) to
its grasp points, each `[x1, y1, x2, y2]`: the grasp point (x1, y1) and a second
point (x2, y2) that gives the in-image grasp direction; accepted as a list or as
`{"points": [...]}`. Depth, where present, is `<image stem>.npy` (metres) beside the
image. The 3-DoF label is the angle atan2(y2 - y1, x2 - x1) (x right, y down).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from .geometry import DatasetFileError, read_json

log = logging.getLogger(__name__)


@dataclass
class TowelImage:
    name: str
    image: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray | None
    points: np.ndarray  # (N, 2) [x, y]
    angles: np.ndarray  # (N,) in-image direction, radians


def _points(entry, path: Path, key: str) -> list:
    points = entry.get("points") if isinstance(entry, dict) else entry
    if not isinstance(points, list):
        raise DatasetFileError(f"{path}: `{key}`: expected a list of [x1, y1, x2, y2] or {{\"points\": [...]}}")
    for i, p in enumerate(points):
        if not (isinstance(p, list) and len(p) == 4 and all(isinstance(v, (int, float)) and math.isfinite(v) for v in p)):
            raise DatasetFileError(f"{path}: `{key}` point {i} = {p!r}: expected [x1, y1, x2, y2], finite numbers")
    return points


def load_towel_image(root: Path, key: str, entry) -> TowelImage:
    annotations = root / "annotations.json"
    points = _points(entry, annotations, key)
    image_path = root / key
    if not image_path.is_file():
        raise DatasetFileError(f"{image_path}: file missing (listed in {annotations})")
    image = np.asarray(Image.open(image_path).convert("RGB"))
    h, w = image.shape[:2]
    for i, (x1, y1, _, _) in enumerate(points):
        if not (0 <= x1 < w and 0 <= y1 < h):
            raise DatasetFileError(f"{annotations}: `{key}` point {i} ({x1}, {y1}) is outside the {w} x {h} image")
    depth = None
    depth_path = image_path.with_suffix(".npy")
    if depth_path.is_file():
        depth = np.load(depth_path).astype(np.float32)
        if depth.shape != (h, w):
            raise DatasetFileError(f"{depth_path}: depth is {depth.shape}, expected ({h}, {w})")
        if not np.isfinite(depth).any():
            raise DatasetFileError(f"{depth_path}: no valid depth (every value NaN)")
    p = np.array(points, dtype=np.float64).reshape(-1, 4)
    angles = np.arctan2(p[:, 3] - p[:, 1], p[:, 2] - p[:, 0])
    return TowelImage(key, image, depth, p[:, :2], angles)


def load_towel_images(root: Path) -> tuple[list[TowelImage], list[tuple[str, str]]]:
    """Every usable image of the folder, and (image, reason) for each one skipped."""
    root = Path(root)
    annotations = read_json(root / "annotations.json")
    if not isinstance(annotations, dict):
        raise DatasetFileError(f"{root / 'annotations.json'}: expected an object mapping image paths to points")
    images, skipped = [], []
    for key in sorted(annotations):
        try:
            images.append(load_towel_image(root, key, annotations[key]))
        except (DatasetFileError, OSError, ValueError) as e:
            log.warning("skipping %s: %s", key, e)
            skipped.append((key, str(e)))
    return images, skipped
