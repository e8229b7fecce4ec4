import math

import numpy as np
import pytest

from cedirnet.augment import AugmentSettings, colour_jitter, flip_and_rotate, scaled_window
from cedirnet.examples import MAX_POINTS, canonical_euler, from_icra, training_example
from cedirnet.geometry import euler_xyz_from_rotation, rotation_from_euler_xyz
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
    roll = canonical_euler(sample.grasps[0], sample.world_from_camera)[0]
    assert math.isclose(float(t["orientation"][0, py, px]), math.sin(roll), abs_tol=1e-6)
    assert bool(t["box"][0, py, px]) and not bool(t["direction_valid"][0, py, px])


def test_background_randomisation_keeps_the_cloth_by_mask_or_by_depth(sample_copy):
    sample = load_icra_sample(sample_copy)
    ex = from_icra(sample, "6dof")
    h, w = ex.image.shape[:2]
    ex.mask = np.zeros((h, w), bool)
    ex.mask[:, : w // 2] = True  # "cloth" on the left half
    ex.depth_m = np.full((h, w), 2.0, np.float32)
    ex.depth_m[: h // 2] = 1.0  # near on the upper half
    green = np.zeros((10, 10, 3), np.uint8)
    green[..., 1] = 255
    always = AugmentSettings(colour_p=0.0, scale_range=(1.0, 1.0), background_p=1.0)
    by = {}
    for seed in range(20):
        t = training_example(ex, (64, 64), False, always, np.random.default_rng(seed), [green])
        image = t["input"].numpy()
        replaced = image[1] > 2.0  # normalised green channel of pure green
        # The crop window splits at column 31 (mask) and row 43 (depth) of 64.
        left, top = replaced[:, :28].mean(), replaced[:40].mean()
        by["mask" if left < 0.05 and replaced[:, 36:].mean() > 0.95 else "depth" if top < 0.05 and replaced[48:].mean() > 0.95 else "other"] = True
    assert by.get("mask") and by.get("depth") and not by.get("other"), by


def test_both_annotation_conventions_give_the_same_training_angles(sample_copy):
    sample = load_icra_sample(sample_copy)
    label = sample.grasps[0]
    world = sample.world_from_camera.rotation
    raw = rotation_from_euler_xyz(*label.euler_camera)
    canonical = rotation_from_euler_xyz(*canonical_euler(label, sample.world_from_camera))
    # This sample annotates Y = world -Z (SPEC §3); training sees Y = world +Z, same approach axis.
    assert (world @ raw)[2, 1] < 0 < (world @ canonical)[2, 1]
    assert np.allclose(raw[:, 2], canonical[:, 2]) and np.allclose(raw[:, 0], -canonical[:, 0])
    flipped = type(label)(label.pixel, np.array(euler_xyz_from_rotation(canonical)), label.position_camera, label.grasp_depth)
    assert np.allclose(canonical_euler(flipped, sample.world_from_camera), canonical_euler(label, sample.world_from_camera))
