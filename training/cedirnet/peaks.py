"""Grasp-point peaks of the LocNet heat map (SPEC §2).

heat = relu(LocNet output); smoothed = heat convolved with a normalised 7x7 Gaussian
(sigma 1, zero padding: 'same' size); a peak is a pixel where smoothed equals its
11x11 max-pool (stride 1, padding 5, the padding never wins) and the **raw** heat is
> threshold (0.01 at inference); peaks within 5 px of the border (x < 5, y < 5,
x > W - 1 - 5 or y > H - 1 - 5) are dropped; confidence = raw heat at the peak; the
list is sorted by confidence, descending (ties: by y, then x). Coordinates are pixel
indices, x column and y row.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

THRESHOLD = 0.01
BORDER_PX = 5
SMOOTH_SIZE = 7
SMOOTH_SIGMA = 1.0
POOL_SIZE = 11

#: For model cards.
PEAKS_CARD = {
    "heat": "relu(output)",
    "threshold": THRESHOLD,
    "smoothing": {"kernel": SMOOTH_SIZE, "sigma": SMOOTH_SIGMA, "padding": "zeros"},
    "max_pool": POOL_SIZE,
    "border_px": BORDER_PX,
    "confidence": "raw heat at the peak",
    "order": "confidence descending",
}


def gaussian_kernel(size: int = SMOOTH_SIZE, sigma: float = SMOOTH_SIGMA, dtype=torch.float32) -> torch.Tensor:
    """(1, 1, size, size) normalised Gaussian."""
    r = torch.arange(size, dtype=torch.float64) - (size - 1) / 2.0
    g = torch.exp(-(r**2) / (2 * sigma**2))
    k = g[:, None] * g[None, :]
    return (k / k.sum()).to(dtype).reshape(1, 1, size, size)


def peak_mask(heat: torch.Tensor, threshold: float = THRESHOLD, border_px: int = BORDER_PX) -> torch.Tensor:
    """Boolean (B, 1, H, W) mask of the peaks of a (B, 1, H, W) heat map."""
    heat = F.relu(heat.float())
    smoothed = F.conv2d(heat, gaussian_kernel(dtype=heat.dtype).to(heat.device), padding=SMOOTH_SIZE // 2)
    pooled = F.max_pool2d(smoothed, POOL_SIZE, stride=1, padding=POOL_SIZE // 2)
    mask = (smoothed == pooled) & (heat > threshold)
    if border_px > 0:
        h, w = heat.shape[-2:]
        mask[..., :border_px, :] = False
        mask[..., max(h - border_px, 0) :, :] = False
        mask[..., :, :border_px] = False
        mask[..., :, max(w - border_px, 0) :] = False
    return mask


def find_peaks(heat: torch.Tensor, threshold: float = THRESHOLD, border_px: int = BORDER_PX):
    """Peaks of a heat map.

    heat (H, W) -> list of (x, y, confidence) sorted by confidence (descending);
    heat (B, 1, H, W) -> a list of such lists, one per image.
    """
    heat = torch.as_tensor(heat)
    if heat.dim() == 2:
        return find_peaks(heat[None, None], threshold, border_px)[0]
    if heat.dim() != 4 or heat.shape[1] != 1:
        raise ValueError(f"heat must be (H, W) or (B, 1, H, W), got {tuple(heat.shape)}")
    with torch.no_grad():
        raw = F.relu(heat.float())
        mask = peak_mask(raw, threshold, border_px)
        out = []
        for b in range(raw.shape[0]):
            ys, xs = torch.nonzero(mask[b, 0], as_tuple=True)
            conf = raw[b, 0, ys, xs]
            peaks = [(int(x), int(y), float(c)) for x, y, c in zip(xs.tolist(), ys.tolist(), conf.tolist())]
            peaks.sort(key=lambda p: (-p[2], p[1], p[0]))
            out.append(peaks)
    return out
