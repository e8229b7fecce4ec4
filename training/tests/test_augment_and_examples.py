import math

import numpy as np
import pytest

from cedirnet.augment import AugmentSettings, colour_jitter, flip_and_rotate, scaled_window
from cedirnet.examples import MAX_POINTS, from_icra, training_example
from cedirnet.icra_dataset import load_icra_sample


def marks(image, value):
    ys, xs = np.nonzero(image[..., 0] == value)
    return np.array([xs.mean(), ys.mean()])


@pytest.mark.parametrize("seed", range(12))
def test_flips_and_rotations_move_points_and_angles_with_the_image(seed):
    h, w = 96, 128
    point, angle = np.array([[50.0, 40.0]]), np.array([0.6])
    image = np.zeros((h, w, 3), np.uint8)
    tip = point[0] + 20 * np.array([math.cos(angle[0]), math.sin(angle[0])])
    image[38:43, 48:53] = 200  # the point
    image[int(tip[1]) - 2 : int(tip[1]) + 3, int(tip[0]) - 2 : int(tip[0]) + 3] = 100  # along its direction
    out, points, angles, _ = flip_and_rotate(image, point, angle, np.random.default_rng(seed), [])
    found = marks(out, 200)
    assert np.hypot(*(found - points[0])) < 1.5, (found, points)
    direction = marks(out, 100) - found
    assert abs(math.remainder(math.atan2(direction[1], direction[0]) - angles[0], 2 * math.pi)) < 0.12


def test_scale_window_zooms_about_the_centre_and_colour_jitter_keeps_the_image_shape():
    assert scaled_window((100, 100, 300, 200), 2.0, 1000, 1000) == (150, 125, 250, 175)
    assert scaled_window((0, 0, 100, 100), 0.5, 120, 120) == (0, 0, 120, 120)
    image = np.random.default_rng(0).integers(0, 255, (20, 30, 3), dtype=np.uint8)
    jittered = colour_jitter(image, np.random.default_rng(1), 0.3)
    assert jittered.shape == image.shape and jittered.dtype == np.uint8 and (jittered != image).any()


def test_an_example_carries_the_grasp_at_model_scale(sample_copy):
    sample = load_icra_sample(sample_copy)
    ex = from_icra(sample, "6dof")
    t = training_example(ex, (128, 160), False, AugmentSettings.none(), np.random.default_rng(0))
    assert t["input"].shape == (3, 128, 160)
    assert t["count"] == 1 and t["points"].shape == (MAX_POINTS, 2)
    x0, y0, x1, y1 = sample.crop
    expected = (sample.grasps[0].pixel - [x0, y0]) * [160 / (x1 - x0), 128 / (y1 - y0)]
    assert np.allclose(t["points"][0].numpy(), expected, atol=1e-4)
    # The field points at the grasp, the orientation target is its angles.
    px, py = int(expected[0]), int(expected[1])
    assert t["c"][0, py, max(px - 8, 0)] > 0.99
    roll = sample.grasps[0].euler_camera[0]
    assert math.isclose(float(t["orientation"][0, py, px]), math.sin(roll), abs_tol=1e-6)
    assert bool(t["box"][0, py, px]) and not bool(t["direction_valid"][0, py, px])
