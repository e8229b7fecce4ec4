"""Centre-direction fields and their training masks (SPEC §2).

For every pixel (x column, y row) and its nearest grasp point (cx, cy):
dx = cx - x, dy = cy - y, r = |(dx, dy)|; C_sin = dx / r, C_cos = dy / r ((0, 1) at
r = 0); R = log10(1 + r). Centre-ignore: |dx| < 3 and |dy| < 3 px get no direction
loss. Regression losses count only inside 30 x 30 px boxes around the points; the
centre direction, which LocNet reads everywhere, is also held to the nearest-point
field outside them, with the boxes and the background weighted equally as in the
authors' CeDiRNet loss (`direction_weights`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

CENTRE_IGNORE_PX = 3
BOX_PX = 30


@dataclass
class CentreFields:
    c_sin: np.ndarray  # (H, W) float32
    c_cos: np.ndarray
    r: np.ndarray  # log10(1 + r)
    nearest: np.ndarray  # (H, W) int32 index of the nearest point, -1 without points
    dx: np.ndarray
    dy: np.ndarray


def centre_fields(points: np.ndarray, height: int, width: int) -> CentreFields:
    """Fields of the nearest of `points` (N, 2) [x, y] pixels; without points the
    direction is (0, 1) and R is that of a far point (log10(1 + diagonal))."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    ys, xs = np.mgrid[0:height, 0:width]
    if len(points) == 0:
        far = np.float32(np.log10(1.0 + np.hypot(height, width)))
        zeros = np.zeros((height, width), np.float32)
        return CentreFields(zeros, np.ones_like(zeros), np.full_like(zeros, far), np.full((height, width), -1, np.int32), zeros, zeros)
    pixels = np.stack([xs.ravel(), ys.ravel()], axis=1).astype(np.float64)
    _, index = cKDTree(points).query(pixels)
    index = index.reshape(height, width).astype(np.int32)
    dx = points[index, 0] - xs
    dy = points[index, 1] - ys
    r = np.hypot(dx, dy)
    safe = np.where(r > 0, r, 1.0)
    c_sin = np.where(r > 0, dx / safe, 0.0)
    c_cos = np.where(r > 0, dy / safe, 1.0)
    return CentreFields(
        c_sin.astype(np.float32), c_cos.astype(np.float32), np.log10(1.0 + r).astype(np.float32), index, dx.astype(np.float32), dy.astype(np.float32)
    )


def centre_ignore_mask(fields: CentreFields, radius_px: float = CENTRE_IGNORE_PX) -> np.ndarray:
    """True where a pixel is too close to its point for a meaningful direction."""
    mask = (np.abs(fields.dx) < radius_px) & (np.abs(fields.dy) < radius_px)
    if (fields.nearest < 0).all():
        mask[:] = False
    return mask


def box_mask(points: np.ndarray, height: int, width: int, size_px: int = BOX_PX) -> np.ndarray:
    """True inside the size x size px boxes centred on `points`."""
    mask = np.zeros((height, width), bool)
    half = size_px / 2.0
    for x, y in np.asarray(points, dtype=np.float64).reshape(-1, 2):
        x0, x1 = int(np.floor(x - half)), int(np.ceil(x + half))
        y0, y1 = int(np.floor(y - half)), int(np.ceil(y + half))
        mask[max(y0, 0) : max(min(y1, height), 0), max(x0, 0) : max(min(x1, width), 0)] = True
    return mask


def direction_weights(fields: CentreFields, boxes: np.ndarray, ignore: np.ndarray) -> np.ndarray:
    """Per-pixel weights of the centre-direction loss, summing to 1: half on the box
    pixels (without the centre-ignore ones), shared equally by the grasp points, half
    on the background outside the boxes. Without this the field away from the boxes
    is unconstrained and LocNet finds peaks there (the authors' CeDiRNet weights
    foreground instances and background the same way)."""
    weights = np.zeros(boxes.shape, np.float32)
    foreground = boxes & ~ignore
    background = ~boxes
    instances = np.unique(fields.nearest[foreground]) if foreground.any() else np.array([], np.int32)
    fg_share = 0.5 if background.any() and len(instances) else (1.0 if len(instances) else 0.0)
    for k in instances:
        pixels = foreground & (fields.nearest == k)
        weights[pixels] = fg_share / (len(instances) * pixels.sum())
    if background.any():
        weights[background] = (1.0 - fg_share) / background.sum()
    return weights
