"""Training augmentations (SPEC §2). Fine-tuning 6-DoF: colour jitter (p 0.5, ±0.3
brightness / contrast / saturation / hue), scale U[0.8, 1.2] of the crop window, and
background randomisation from an image folder: the cloth kept by its mask (p 0.2) or
by depth <= 1.2 m (p 0.8). Pre-training 3-DoF adds horizontal / vertical flips and
rotations in 10-degree steps (each p 0.5), which move the in-image angle with them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image

BACKGROUND_DEPTH_M = 1.2


@dataclass
class AugmentSettings:
    colour_p: float = 0.5
    colour_strength: float = 0.3
    scale_range: tuple[float, float] = (0.8, 1.2)
    background_p: float = 0.5
    background_mask_p: float = 0.2  # else by depth > 1.2 m
    flips_and_rotations: bool = False  # pre-training only: they change the label angle
    backgrounds: list[Path] = field(default_factory=list)

    @staticmethod
    def none() -> "AugmentSettings":
        return AugmentSettings(colour_p=0.0, scale_range=(1.0, 1.0), background_p=0.0)


def background_images(folder: Path | None) -> list[Path]:
    if folder is None:
        return []
    return sorted(p for p in Path(folder).rglob("*") if p.suffix.lower() in {".png", ".jpg", ".jpeg"})


def scaled_window(crop: tuple[int, int, int, int], scale: float, width: int, height: int) -> tuple[int, int, int, int]:
    """The crop window zoomed by `scale` about its centre (scale > 1: the cloth looks
    larger), clamped to the image."""
    x0, y0, x1, y1 = crop
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    hw, hh = (x1 - x0) / (2 * scale), (y1 - y0) / (2 * scale)
    return (max(0, int(round(cx - hw))), max(0, int(round(cy - hh))), min(width, int(round(cx + hw))), min(height, int(round(cy + hh))))


def colour_jitter(image: np.ndarray, rng: np.random.Generator, strength: float) -> np.ndarray:
    """Brightness, contrast, saturation and hue, each by a factor in [1 - s, 1 + s]
    (hue: a shift of up to s / 2 of the colour circle)."""
    x = image.astype(np.float32) / 255.0
    x = x * rng.uniform(1 - strength, 1 + strength)
    mean = x.mean()
    x = (x - mean) * rng.uniform(1 - strength, 1 + strength) + mean
    grey = x @ np.array([0.299, 0.587, 0.114], np.float32)
    x = (x - grey[..., None]) * rng.uniform(1 - strength, 1 + strength) + grey[..., None]
    hsv = np.asarray(Image.fromarray((np.clip(x, 0, 1) * 255).astype(np.uint8)).convert("HSV")).copy()
    hsv[..., 0] = (hsv[..., 0].astype(np.int32) + int(rng.uniform(-strength / 2, strength / 2) * 255)) % 256
    return np.asarray(Image.fromarray(hsv, "HSV").convert("RGB"))


def replace_background(image: np.ndarray, keep: np.ndarray, background: np.ndarray) -> np.ndarray:
    """`image` where `keep`, `background` (resized to the image) elsewhere."""
    h, w = image.shape[:2]
    bg = np.asarray(Image.fromarray(background).convert("RGB").resize((w, h), Image.BILINEAR))
    return np.where(keep[..., None], image, bg)


def flip_and_rotate(image: np.ndarray, points: np.ndarray, angles: np.ndarray, rng: np.random.Generator, extra: list[np.ndarray]):
    """Random horizontal / vertical flip and rotation by a multiple of 10 degrees
    (each p 0.5) of the image, the points, their in-image angles and `extra`
    per-pixel maps. Returns (image, points, angles, extra)."""
    h, w = image.shape[:2]
    points, angles = points.copy(), angles.copy()
    if rng.random() < 0.5:
        image, extra = image[:, ::-1], [e[:, ::-1] for e in extra]
        points[:, 0] = w - 1 - points[:, 0]
        angles = math.pi - angles
    if rng.random() < 0.5:
        image, extra = image[::-1], [e[::-1] for e in extra]
        points[:, 1] = h - 1 - points[:, 1]
        angles = -angles
    if rng.random() < 0.5:
        degrees = 10.0 * rng.integers(1, 36)
        # PIL rotates counter-clockwise on screen: with y down that is -degrees in (x, y).
        image = np.asarray(Image.fromarray(np.ascontiguousarray(image)).rotate(degrees, resample=Image.BILINEAR))
        extra = [np.asarray(Image.fromarray(np.ascontiguousarray(e)).rotate(degrees, resample=Image.NEAREST)) for e in extra]
        a = -math.radians(degrees)
        c, s = math.cos(a), math.sin(a)
        centre = np.array([(w - 1) / 2, (h - 1) / 2])
        d = points - centre
        points = np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]], axis=1) + centre
        angles = angles + a
    angles = np.arctan2(np.sin(angles), np.cos(angles))
    return np.ascontiguousarray(image), points, angles, [np.ascontiguousarray(e) for e in extra]
