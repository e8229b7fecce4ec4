"""Point-detection metrics (SPEC §2): one-to-one Hungarian matching of predicted to
ground-truth points, a pair matching when its distance is < max_dist (20 px), and
per-image precision / recall / F1 averaged over the images.

The matching maximises the number of matched pairs and, among the maximum matchings,
minimises their summed distance (scipy ``linear_sum_assignment`` on the distance
matrix with pairs at >= max_dist given a cost larger than any sum of allowed ones).

Empty cases: precision = TP / #pred, or 1.0 without predictions; recall = TP / #GT, or
1.0 without ground truth; F1 = 2PR / (P + R), or 0 when P + R = 0. So no GT and no
predictions gives P = R = F1 = 1; predictions without GT give P = 0, R = 1, F1 = 0;
GT without predictions gives P = 1, R = 0, F1 = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

MAX_DIST_PX = 20.0


def _points(xy) -> np.ndarray:
    a = np.asarray(xy, dtype=np.float64)
    if a.size == 0:
        return np.zeros((0, 2))
    a = a.reshape(len(a), -1)
    return a[:, :2]  # (x, y[, confidence]) rows keep x, y


def match_points(pred_xy, gt_xy, max_dist: float = MAX_DIST_PX) -> list[tuple[int, int, float]]:
    """Matched pairs (pred index, gt index, distance), distance < max_dist."""
    p, g = _points(pred_xy), _points(gt_xy)
    if len(p) == 0 or len(g) == 0:
        return []
    dist = np.linalg.norm(p[:, None, :] - g[None, :, :], axis=-1)
    allowed = dist < max_dist
    if not allowed.any():
        return []
    big = float(dist[allowed].sum()) + 1.0 + max_dist
    cost = np.where(allowed, dist, big)
    rows, cols = linear_sum_assignment(cost)
    return [(int(r), int(c), float(dist[r, c])) for r, c in zip(rows, cols) if allowed[r, c]]


def prf(tp: int, n_pred: int, n_gt: int) -> tuple[float, float, float]:
    precision = tp / n_pred if n_pred else 1.0
    recall = tp / n_gt if n_gt else 1.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall > 0 else 0.0
    return precision, recall, f1


def match_f1(pred_xy, gt_xy, max_dist: float = MAX_DIST_PX) -> tuple[float, float, float, list[tuple[int, int, float]]]:
    """(precision, recall, f1, matches) of one image; pred_xy rows may carry a third
    column (confidence), which is ignored."""
    matches = match_points(pred_xy, gt_xy, max_dist)
    precision, recall, f1 = prf(len(matches), len(_points(pred_xy)), len(_points(gt_xy)))
    return precision, recall, f1, matches


@dataclass
class AverageF1:
    precision: float
    recall: float
    f1: float
    images: int
    true_positives: int
    predictions: int
    ground_truth: int

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def average_f1(pairs: Iterable[tuple[Sequence, Sequence]], max_dist: float = MAX_DIST_PX) -> AverageF1:
    """Per-image P/R/F1 averaged over `pairs` of (pred_xy, gt_xy); all 0 without images."""
    ps, rs, fs = [], [], []
    tp = n_pred = n_gt = 0
    for pred, gt in pairs:
        p, r, f, m = match_f1(pred, gt, max_dist)
        ps.append(p)
        rs.append(r)
        fs.append(f)
        tp += len(m)
        n_pred += len(_points(pred))
        n_gt += len(_points(gt))
    if not fs:
        return AverageF1(0.0, 0.0, 0.0, 0, 0, 0, 0)
    return AverageF1(float(np.mean(ps)), float(np.mean(rs)), float(np.mean(fs)), len(fs), tp, n_pred, n_gt)
