"""Synthetic training data for LocNet (SPEC §2): perfect centre-direction fields of
random polygons, augmented, with the centre heat-map target.

Choices (SPEC §2 says "perfect direction fields of random polygons (512x512, 5–50
instances)"; the rest follows the authors' synthetic set-up where the SPEC is silent):

- Instances: non-overlapping random polygons lying fully inside the image: rotated
  rectangles (half of the primaries) or random convex polygons with 3–8 vertices on
  a jittered ellipse, diagonal 2.5–10 % of the 512x512 image diagonal (18–72 px,
  absolute pixels at every image size), aspect ratio 0.5–2, any rotation. With
  probability 0.25 a new rectangle brings 2–5 "siblings": same-rotation rectangles
  (size x U[0.5, 2] with probability 0.25) laid edge to edge next to it, which gives
  close-by centres.
- Count: 5–50 instances at 512x512; at other sizes the range scales with the image
  area (256x256: 1–12), so that a smaller training image looks like a crop of a
  512x512 one. When no free place is found the image keeps fewer instances.
- Grasp point of an instance: the area centroid of its polygon (pixel coordinates,
  x column, y row).
- Field: **the whole image, background included**, points to the nearest grasp point
  (:func:`cedirnet.fields.centre_fields`), as in the authors' synthetic data. The
  polygon pixels matter only for the occlusion below.
- Input: (2, H, W) float32 [C_cos, C_sin].
- Augmentation (each drawn from the sample's own generator):
  circle occlusion, per instance with p = 0.75: the input (both channels) is set to
  0 inside a circle ∩ the instance's pixels; the circle is centred on the grasp point,
  jittered with p = 0.5 by up to ±0.4 of the instance's bounding-box diagonal; radius
  from 5 px to a quarter of the instance's larger bounding-box side (1/3 of the
  draws) or from 1/5 to 1/3 of it (2/3 of the draws);
  Gaussian noise, per image with p = 0.25: N(0, std) per pixel and channel with std
  ~ U[0.1, 2.0], blurred with a Gaussian of sigma 3 px, added to the input.
- Target: (1, H, W) the pixels with |dx| < 3 and |dy| < 3 to their nearest point,
  blurred with a Gaussian of sigma 2 px and divided by its maximum (peak 1); values
  below 0.01 (the blur's tail) are cut to 0, which keeps the positives to about
  ±8 px around each point; all zeros without points. Positives (x50 in the loss, see
  :func:`cedirnet.train_locnet.locnet_loss`) are the pixels with target > 0.

Every sample is a pure function of (seed, index): the generator is
``numpy.random.default_rng([seed, index])``.

Known gap: the dense network's field is trained only in 30x30 px boxes around the
grasp points, so far from them it is less regular than these perfect fields.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import torch
from PIL import Image, ImageDraw
from scipy.ndimage import gaussian_filter
from torch.utils.data import Dataset

from .fields import centre_fields

REFERENCE_SIZE = 512
TARGET_EXTEND_PX = 3
TARGET_BLUR_SIGMA = 2.0
#: Target values below this fraction of the peak are cut to 0 (the blur's long tail).
TARGET_FLOOR = 0.01


@dataclass(frozen=True)
class SyntheticConfig:
    """The generator's settings; the defaults are the training distribution."""

    num_instances: tuple[int, int] = (5, 50)  # at REFERENCE_SIZE x REFERENCE_SIZE
    instance_size_relative: tuple[float, float] = (0.025, 0.10)  # of the 512x512 diagonal
    aspect_ratio: tuple[float, float] = (0.5, 2.0)
    polygon_probability: float = 0.5  # primary is a convex polygon rather than a rectangle
    polygon_vertices: tuple[int, int] = (3, 8)
    siblings_probability: float = 0.25
    siblings_count: tuple[int, int] = (2, 5)
    siblings_resize_probability: float = 0.25
    siblings_resize_range: tuple[float, float] = (0.5, 2.0)
    occlusion_probability: float = 0.75
    occlusion_jitter_probability: float = 0.5
    occlusion_jitter_relative: float = 0.4
    noise_probability: float = 0.25
    noise_std: tuple[float, float] = (0.1, 2.0)
    noise_blur_sigma: float = 3.0

    def augmentation(self) -> dict:
        return {
            "circle_occlusion_p": self.occlusion_probability,
            "centre_jitter_p": self.occlusion_jitter_probability,
            "gaussian_noise_p": self.noise_probability,
            "noise_std": list(self.noise_std),
            "noise_blur_sigma": self.noise_blur_sigma,
        }


TRAIN_CONFIG = SyntheticConfig()
#: Same scenes, no augmentation.
CLEAN_CONFIG = replace(TRAIN_CONFIG, occlusion_probability=0.0, noise_probability=0.0)
#: Every instance occluded and every image noisy (a harder held-out variant).
STRESS_CONFIG = replace(TRAIN_CONFIG, occlusion_probability=1.0, noise_probability=1.0)


@dataclass
class Sample:
    input: np.ndarray  # (2, H, W) float32 [C_cos, C_sin]
    target: np.ndarray  # (1, H, W) float32
    points: np.ndarray  # (N, 2) float64 [x, y]
    instances: np.ndarray  # (H, W) int16, 0 background, i + 1 for points[i]
    clean: np.ndarray = field(repr=False, default=None)  # (2, H, W) before augmentation


def instance_range(height: int, width: int, config: SyntheticConfig = TRAIN_CONFIG) -> tuple[int, int]:
    area = height * width / float(REFERENCE_SIZE * REFERENCE_SIZE)
    lo = max(1, int(round(config.num_instances[0] * area)))
    hi = max(lo, int(round(config.num_instances[1] * area)))
    return lo, hi


def _rectangle(cx: float, cy: float, w: float, h: float, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    corners = np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])
    rot = np.array([[c, -s], [s, c]])
    return corners @ rot.T + np.array([cx, cy])


def _convex_polygon(rng: np.random.Generator, cx: float, cy: float, w: float, h: float, angle: float, vertices: tuple[int, int]) -> np.ndarray:
    n = int(rng.integers(vertices[0], vertices[1] + 1))
    # Angles spread round the circle (each gap at least a third of the mean) keep the
    # polygon from collapsing into a sliver; radii jitter a little.
    gaps = rng.uniform(1.0 / 3.0, 1.0, size=n)
    theta = np.cumsum(gaps / gaps.sum() * 2 * math.pi) + rng.uniform(0, 2 * math.pi)
    radius = rng.uniform(0.8, 1.0, size=n)
    local = np.stack([radius * w / 2 * np.cos(theta), radius * h / 2 * np.sin(theta)], axis=1)
    c, s = math.cos(angle), math.sin(angle)
    return local @ np.array([[c, -s], [s, c]]).T + np.array([cx, cy])


def polygon_centroid(polygon: np.ndarray) -> np.ndarray:
    """Area centroid [x, y] of a simple polygon (vertex mean when degenerate)."""
    x, y = polygon[:, 0], polygon[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    area = cross.sum() / 2.0
    if abs(area) < 1e-9:
        return polygon.mean(axis=0)
    return np.array([((x + x1) * cross).sum() / (6 * area), ((y + y1) * cross).sum() / (6 * area)])


def _rasterise(polygon: np.ndarray, height: int, width: int) -> np.ndarray:
    img = Image.new("L", (width, height), 0)
    ImageDraw.Draw(img).polygon([tuple(p) for p in polygon.tolist()], fill=1, outline=1)
    return np.asarray(img, dtype=bool)


def generate_scene(rng: np.random.Generator, height: int, width: int, config: SyntheticConfig = TRAIN_CONFIG) -> tuple[np.ndarray, np.ndarray]:
    """Random non-overlapping polygons: (points (N, 2) [x, y], instance map (H, W) int16)."""
    diag = math.hypot(REFERENCE_SIZE, REFERENCE_SIZE)
    lo, hi = instance_range(height, width, config)
    wanted = int(rng.integers(lo, hi + 1))
    instances = np.zeros((height, width), np.int16)
    points: list[np.ndarray] = []
    rects: list[tuple[float, float, float, float, float]] = []  # rectangles that may get siblings

    def try_add(polygon: np.ndarray) -> bool:
        if (polygon[:, 0] < 0).any() or (polygon[:, 1] < 0).any() or (polygon[:, 0] > width - 1).any() or (polygon[:, 1] > height - 1).any():
            return False
        mask = _rasterise(polygon, height, width)
        if mask.sum() < 9 or (instances[mask] != 0).any():
            return False
        points.append(polygon_centroid(polygon))
        instances[mask] = len(points)
        return True

    attempts = 0
    while len(points) < wanted and attempts < 40 * wanted + 100:
        attempts += 1
        if rects and rng.uniform() < config.siblings_probability:
            cx, cy, w, h, angle = rects[int(rng.integers(len(rects)))]
            count = int(rng.integers(config.siblings_count[0], config.siblings_count[1] + 1))
            axis = int(rng.integers(4))  # +x, +y, -x, -y in the rectangle's frame
            direction = np.array([(1, 0), (0, 1), (-1, 0), (0, -1)][axis], dtype=float)
            c, s = math.cos(angle), math.sin(angle)
            world = np.array([[c, -s], [s, c]]) @ direction
            reach = (w if axis % 2 == 0 else h) / 2.0
            for _ in range(count):
                if len(points) >= wanted:
                    break
                sw, sh = w, h
                if rng.uniform() < config.siblings_resize_probability:
                    f = rng.uniform(*config.siblings_resize_range)
                    sw, sh = w * f, h * f
                if math.hypot(sw, sh) < config.instance_size_relative[0] * diag:
                    continue
                extent = (sw if axis % 2 == 0 else sh) + 1.0
                centre = np.array([cx, cy]) + world * (reach + extent / 2.0)
                if not try_add(_rectangle(centre[0], centre[1], sw, sh, angle)):
                    break
                reach += extent
            continue
        size = rng.uniform(*config.instance_size_relative) * diag
        aspect = rng.uniform(*config.aspect_ratio)
        w = size * aspect / math.sqrt(aspect**2 + 1)
        h = size / math.sqrt(aspect**2 + 1)
        angle = rng.uniform(-math.pi, math.pi)
        cx, cy = rng.uniform(0, width - 1), rng.uniform(0, height - 1)
        if rng.uniform() < config.polygon_probability:
            try_add(_convex_polygon(rng, cx, cy, w, h, angle, config.polygon_vertices))
        elif try_add(_rectangle(cx, cy, w, h, angle)):
            rects.append((cx, cy, w, h, angle))
    return np.array(points, dtype=np.float64).reshape(-1, 2), instances


def centre_target(dx: np.ndarray, dy: np.ndarray, has_points: bool) -> np.ndarray:
    """|dx| < 3 and |dy| < 3 box, blurred with sigma 2, divided by its maximum."""
    if not has_points:
        return np.zeros(dx.shape, np.float32)
    box = ((np.abs(dx) < TARGET_EXTEND_PX) & (np.abs(dy) < TARGET_EXTEND_PX)).astype(np.float32)
    blurred = gaussian_filter(box, TARGET_BLUR_SIGMA, mode="constant")
    target = blurred / blurred.max()
    target[target < TARGET_FLOOR] = 0.0
    return target.astype(np.float32)


def _occlude(rng: np.random.Generator, fields: np.ndarray, points: np.ndarray, instances: np.ndarray, config: SyntheticConfig) -> None:
    height, width = instances.shape
    for i, (px, py) in enumerate(points):
        if rng.uniform() >= config.occlusion_probability:
            continue
        ys, xs = np.nonzero(instances == i + 1)
        if len(xs) == 0:
            continue
        bw, bh = xs.max() - xs.min() + 1, ys.max() - ys.min() + 1
        cx, cy = float(px), float(py)
        if rng.uniform() < config.occlusion_jitter_probability:
            jitter = max(1.0, config.occlusion_jitter_relative * math.hypot(bw, bh))
            cx += rng.uniform(-jitter, jitter)
            cy += rng.uniform(-jitter, jitter)
        larger = max(bw, bh)
        if rng.uniform() < 1.0 / 3.0:
            radius = rng.uniform(5.0, max(6.0, larger / 4.0))
        else:
            radius = rng.uniform(larger / 5.0, max(larger / 5.0 + 1.0, larger / 3.0))
        inside = (xs - cx) ** 2 + (ys - cy) ** 2 < radius**2
        fields[:, ys[inside], xs[inside]] = 0.0


def _add_noise(rng: np.random.Generator, fields: np.ndarray, config: SyntheticConfig) -> None:
    if rng.uniform() >= config.noise_probability:
        return
    std = rng.uniform(*config.noise_std)
    for c in range(fields.shape[0]):
        noise = rng.normal(0.0, std, size=fields.shape[1:]).astype(np.float32)
        fields[c] += gaussian_filter(noise, config.noise_blur_sigma, mode="reflect")


def make_sample(seed: int, index: int, height: int, width: int | None = None, config: SyntheticConfig = TRAIN_CONFIG, keep_clean: bool = False) -> Sample:
    """The (seed, index) sample at H x W (deterministic)."""
    width = height if width is None else width
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, int(index)])
    points, instances = generate_scene(rng, height, width, config)
    f = centre_fields(points, height, width)
    fields = np.stack([f.c_cos, f.c_sin]).astype(np.float32)
    clean = fields.copy() if keep_clean else None
    _occlude(rng, fields, points, instances, config)
    _add_noise(rng, fields, config)
    target = centre_target(f.dx, f.dy, len(points) > 0)[None]
    return Sample(fields, target, points, instances, clean)


class LocNetDataset(Dataset):
    """`length` samples of (seed, index) at size x size; item: dict with "input"
    (2, H, W), "target" (1, H, W), "points" (N, 2) [x, y] float32 tensors and "index"."""

    def __init__(self, length: int, seed: int, size: int | tuple[int, int] = REFERENCE_SIZE, config: SyntheticConfig = TRAIN_CONFIG, offset: int = 0):
        self.length = int(length)
        self.seed = int(seed)
        self.height, self.width = (size, size) if isinstance(size, int) else size
        self.config = config
        self.offset = int(offset)

    def __len__(self) -> int:
        return self.length

    def __getitem__(self, index: int) -> dict:
        if not 0 <= index < self.length:
            raise IndexError(index)
        s = make_sample(self.seed, self.offset + index, self.height, self.width, self.config)
        return {
            "input": torch.from_numpy(s.input),
            "target": torch.from_numpy(s.target),
            "points": torch.from_numpy(s.points.astype(np.float32)),
            "index": self.offset + index,
        }


def collate(batch: list[dict]) -> dict:
    """Stack inputs and targets; keep the per-image points as a list."""
    return {
        "input": torch.stack([b["input"] for b in batch]),
        "target": torch.stack([b["target"] for b in batch]),
        "points": [b["points"] for b in batch],
        "index": [b["index"] for b in batch],
    }


def describe(config: SyntheticConfig = TRAIN_CONFIG) -> dict:
    """For the model card."""
    return {
        "kind": "synthetic perfect centre-direction fields of random polygons (cedirnet.locnet_data)",
        "field": "whole image points to the nearest polygon area centroid",
        "instances_at_512": list(config.num_instances),
        "instance_size_px": [round(v * math.hypot(REFERENCE_SIZE, REFERENCE_SIZE), 1) for v in config.instance_size_relative],
        "augmentation": config.augmentation(),
        "target": "|dx|,|dy| < 3 px box, Gaussian sigma 2, divided by its max, values < 0.01 cut to 0",
    }
