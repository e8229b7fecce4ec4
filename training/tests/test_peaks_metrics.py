"""Peak extraction and the Hungarian-matched F1 (SPEC §2)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from cedirnet.metrics import average_f1, match_f1, match_points
from cedirnet.peaks import find_peaks, gaussian_kernel


def _blob(h, w, x, y, amplitude, sigma=2.0):
    ys, xs = torch.meshgrid(torch.arange(h, dtype=torch.float32), torch.arange(w, dtype=torch.float32), indexing="ij")
    return amplitude * torch.exp(-((xs - x) ** 2 + (ys - y) ** 2) / (2 * sigma**2))


def test_gaussian_kernel_is_normalised_7x7():
    k = gaussian_kernel()
    assert k.shape == (1, 1, 7, 7)
    assert float(k.sum()) == pytest.approx(1.0, abs=1e-6)
    assert float(k[0, 0, 3, 3]) == pytest.approx(float(k.max()))


def test_known_peaks_positions_order_border_threshold():
    h, w = 64, 80
    heat = torch.zeros(h, w)
    heat += _blob(h, w, 20, 30, 0.6)
    heat += _blob(h, w, 50, 12, 0.9)
    heat += _blob(h, w, 70, 50, 0.3)
    heat += _blob(h, w, 3, 40, 1.0)  # within 5 px of the left border: dropped
    heat += _blob(h, w, 40, 60, 0.8)  # within 5 px of the bottom border: dropped
    heat += _blob(h, w, 74, 20, 0.7)  # x = W - 6: the last column kept
    heat += _blob(h, w, 35, 45, 0.009, sigma=1.0)  # below the 0.01 threshold: dropped
    peaks = find_peaks(heat)
    assert [(x, y) for x, y, _ in peaks] == [(50, 12), (74, 20), (20, 30), (70, 50)]
    assert [c for _, _, c in peaks] == pytest.approx([0.9, 0.7, 0.6, 0.3], abs=1e-3)
    # Confidence is the raw heat at the peak pixel.
    assert peaks[0][2] == pytest.approx(float(heat[12, 50]))
    # The weak one comes back with a lower threshold; border peaks without the border rule.
    assert (35, 45) in [(x, y) for x, y, _ in find_peaks(heat, threshold=0.005)]
    assert {(3, 40), (40, 60)} <= {(x, y) for x, y, _ in find_peaks(heat, border_px=0)}
    # A higher threshold keeps only the strong ones.
    assert [(x, y) for x, y, _ in find_peaks(heat, threshold=0.5)] == [(50, 12), (74, 20), (20, 30)]
    # x = W - 5 is within 5 px of the border.
    edge = _blob(h, w, 75, 20, 0.7)
    assert find_peaks(edge) == [] and [(x, y) for x, y, _ in find_peaks(edge, border_px=4)] == [(75, 20)]


def test_threshold_is_on_the_raw_heat_and_strict():
    heat = torch.zeros(32, 32)
    heat[16, 16] = 0.0101
    heat[8, 24] = 0.0099
    assert [(x, y) for x, y, _ in find_peaks(heat)] == [(16, 16)]
    heat[16, 16] = 0.01
    assert find_peaks(heat) == []


def test_nearby_maxima_are_suppressed_by_the_11x11_pool():
    h = w = 48
    heat = _blob(h, w, 20, 20, 0.8, sigma=1.0) + _blob(h, w, 24, 20, 0.5, sigma=1.0)  # 4 px apart
    assert [(x, y) for x, y, _ in find_peaks(heat)] == [(20, 20)]
    heat = _blob(h, w, 20, 20, 0.8, sigma=1.0) + _blob(h, w, 27, 20, 0.5, sigma=1.0)  # 7 px: beyond the 5 px half window
    assert [(x, y) for x, y, _ in find_peaks(heat)] == [(20, 20), (27, 20)]
    # Exactly at the window's edge: 5 px apart is one window, 6 px two.
    heat = _blob(h, w, 20, 20, 0.8, sigma=1.0) + _blob(h, w, 20, 25, 0.7, sigma=1.0)
    assert [(x, y) for x, y, _ in find_peaks(heat)] == [(20, 20)]
    heat = _blob(h, w, 20, 20, 0.8, sigma=1.0) + _blob(h, w, 20, 26, 0.7, sigma=1.0)
    assert [(x, y) for x, y, _ in find_peaks(heat)] == [(20, 20), (20, 26)]


def test_batched_input_and_negative_values():
    a = _blob(32, 32, 10, 12, 0.7)
    b = -_blob(32, 32, 16, 16, 1.0) + _blob(32, 32, 20, 8, 0.4)  # negative heat is clipped by the ReLU
    out = find_peaks(torch.stack([a, b])[:, None])
    assert len(out) == 2
    assert [(x, y) for x, y, _ in out[0]] == [(10, 12)]
    assert [(x, y) for x, y, _ in out[1]] == [(20, 8)]
    with pytest.raises(ValueError):
        find_peaks(torch.zeros(2, 2, 8, 8))


def test_hungarian_beats_greedy():
    # On a line: greedy (nearest pair first, or P1 first) pairs P1-G_a (9 px) and leaves
    # P2 29.5 px from G_b: 1 match. The optimal one-to-one matching has 2.
    gt = [(0.0, 0.0), (19.0, 0.0)]
    pred = [(9.0, 0.0), (-10.5, 0.0)]
    p, r, f1, matches = match_f1(pred, gt)
    assert sorted((i, j) for i, j, _ in matches) == [(0, 1), (1, 0)]
    assert (p, r, f1) == (1.0, 1.0, 1.0)


def test_hungarian_minimises_total_distance_among_maximum_matchings():
    gt = [(0.0, 0.0), (10.0, 0.0)]
    pred = [(6.0, 0.0), (11.0, 0.0)]  # both assignments match 2; 6+1 beats 4+11
    matches = match_points(pred, gt)
    assert sorted((i, j) for i, j, _ in matches) == [(0, 0), (1, 1)]
    assert sum(d for _, _, d in matches) == pytest.approx(7.0)


def test_20px_boundary_is_strict():
    assert match_f1([(19.999, 0.0)], [(0.0, 0.0)])[2] == 1.0
    assert match_f1([(20.0, 0.0)], [(0.0, 0.0)])[2] == 0.0
    assert match_f1([(12.0, 16.0)], [(0.0, 0.0)])[:3] == (0.0, 0.0, 0.0)  # exactly 20 px
    assert match_f1([(12.0, 16.0)], [(0.0, 0.0)], max_dist=20.5)[2] == 1.0


def test_precision_recall_counts():
    gt = [(10, 10), (50, 50), (90, 90)]
    pred = [(12, 11, 0.9), (52, 49, 0.8), (200, 200, 0.7), (300, 10, 0.6)]  # (x, y, conf) rows
    p, r, f1, matches = match_f1(pred, gt)
    assert len(matches) == 2
    assert p == pytest.approx(0.5) and r == pytest.approx(2 / 3)
    assert f1 == pytest.approx(2 * 0.5 * (2 / 3) / (0.5 + 2 / 3))


def test_empty_cases():
    assert match_f1([], [])[:3] == (1.0, 1.0, 1.0)
    assert match_f1(np.zeros((0, 2)), np.zeros((0, 2)))[:3] == (1.0, 1.0, 1.0)
    assert match_f1([(1, 1)], [])[:3] == (0.0, 1.0, 0.0)
    assert match_f1([], [(1, 1)])[:3] == (1.0, 0.0, 0.0)


def test_average_is_per_image():
    # Image 1: perfect; image 2: 1 of 4 found with no false positives.
    pairs = [([(5, 5)], [(5, 5)]), ([(0, 0)], [(0, 0), (100, 0), (200, 0), (300, 0)])]
    avg = average_f1(pairs)
    assert avg.images == 2
    assert avg.precision == pytest.approx(1.0)
    assert avg.recall == pytest.approx((1.0 + 0.25) / 2)
    assert avg.f1 == pytest.approx((1.0 + 0.4) / 2)  # not the pooled F1 (2/3 recall -> 0.8)
    assert (avg.true_positives, avg.predictions, avg.ground_truth) == (2, 2, 5)
    assert average_f1([]).images == 0
