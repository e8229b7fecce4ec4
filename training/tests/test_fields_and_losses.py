import math

import numpy as np
import torch

from cedirnet.fields import box_mask, centre_fields, centre_ignore_mask, direction_weights
from cedirnet.losses import CeDiRNetLoss


def test_fields_point_at_the_nearest_point():
    f = centre_fields(np.array([[10.0, 5.0], [40.0, 30.0]]), 40, 50)
    # Left of the first point: direction +x; above the second: direction +y.
    assert (f.c_sin[5, 2], f.c_cos[5, 2]) == (1.0, 0.0)
    assert (f.c_sin[20, 40], f.c_cos[20, 40]) == (0.0, 1.0)
    assert f.nearest[5, 2] == 0 and f.nearest[35, 45] == 1
    assert math.isclose(f.r[5, 2], math.log10(1 + 8), rel_tol=1e-6)
    assert f.r[5, 10] == 0 and (f.c_sin[5, 10], f.c_cos[5, 10]) == (0.0, 1.0)
    norm = np.hypot(f.c_sin, f.c_cos)
    assert np.allclose(norm, 1.0)


def test_centre_ignore_and_boxes():
    points = np.array([[20.0, 20.0]])
    f = centre_fields(points, 64, 64)
    ignore = centre_ignore_mask(f)
    assert ignore[20, 20] and ignore[22, 18] and not ignore[23, 20]
    boxes = box_mask(points, 64, 64)
    assert boxes.sum() == 30 * 30 and boxes[5, 5] and not boxes[4, 20] and boxes[34, 34] and not boxes[35, 35]


def test_direction_weights_split_evenly_between_points_and_background():
    points = np.array([[20.0, 20.0], [70.0, 40.0]])
    f = centre_fields(points, 64, 96)
    boxes = box_mask(points, 64, 96)
    ignore = centre_ignore_mask(f)
    w = direction_weights(f, boxes, ignore)
    assert math.isclose(float(w.sum()), 1.0, rel_tol=1e-5)
    assert (w[ignore] == 0).all()
    assert math.isclose(float(w[~boxes].sum()), 0.5, rel_tol=1e-5)
    for k in (0, 1):
        assert math.isclose(float(w[boxes & (f.nearest == k)].sum()), 0.25, rel_tol=1e-5)
    # No grasp point: all weight on the (background) pixels.
    empty = centre_fields(np.zeros((0, 2)), 16, 16)
    w = direction_weights(empty, box_mask(np.zeros((0, 2)), 16, 16), centre_ignore_mask(empty))
    assert math.isclose(float(w.sum()), 1.0, rel_tol=1e-5) and (w > 0).all()


def test_balanced_direction_loss_sees_a_wrong_field_away_from_the_boxes():
    b = batch(h=64, w=64)
    output = torch.zeros(2, 10, 64, 64)
    output[:, 0:2] = b["c"]
    outside = ~b["box"]
    wrong = output.clone()
    wrong[:, 0:2] = torch.where(outside, -b["c"], b["c"])
    for direction, sees_it in (("balanced", True), ("boxes", False)):
        loss_fn = CeDiRNetLoss("6dof", direction)
        _, right_parts = loss_fn(output, b)
        _, wrong_parts = loss_fn(wrong, b)
        assert right_parts["direction"] < 1e-6
        assert (wrong_parts["direction"] > 0.5) == sees_it, (direction, wrong_parts["direction"])


def test_an_unknown_direction_weighting_is_an_error():
    try:
        CeDiRNetLoss("6dof", "everywhere")
    except ValueError as e:
        assert "'everywhere'" in str(e) and "balanced" in str(e)
    else:
        raise AssertionError("accepted an unknown weighting")


def batch(n=2, h=32, w=32, with_seg=True):
    f = centre_fields(np.array([[16.0, 16.0]]), h, w)
    box = torch.from_numpy(box_mask(np.array([[16.0, 16.0]]), h, w))[None, None].repeat(n, 1, 1, 1)
    ignore = centre_ignore_mask(f)
    weight = torch.from_numpy(direction_weights(f, box[0, 0].numpy(), ignore))[None, None].repeat(n, 1, 1, 1)
    return {
        "c": torch.from_numpy(np.stack([f.c_sin, f.c_cos]))[None].repeat(n, 1, 1, 1),
        "r": torch.from_numpy(f.r)[None, None].repeat(n, 1, 1, 1),
        "seg": torch.zeros(n, 1, h, w),
        "has_seg": torch.tensor([with_seg] * n),
        "orientation": torch.ones(n, 6, h, w) * 0.5,
        "box": box,
        "direction_valid": box & ~torch.from_numpy(ignore)[None, None],
        "direction_weight": weight,
    }


def test_uncertainty_weights_are_optimised_and_the_loss_falls():
    torch.manual_seed(0)
    loss_fn = CeDiRNetLoss("6dof")
    output = torch.zeros(2, 10, 32, 32, requires_grad=True)
    optimiser = torch.optim.Adam([output] + list(loss_fn.parameters()), lr=0.05)
    assert len(list(loss_fn.parameters())) == 6
    b = batch()
    first, _ = loss_fn(output, b)
    for _ in range(50):
        loss, parts = loss_fn(output, b)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
    assert float(loss.detach()) < float(first.detach()) - 0.5
    # Small remaining errors: their sigma shrinks (log sigma below 0).
    assert all(float(v) < -0.1 for v in loss_fn.log_sigma.values()), {k: float(v) for k, v in loss_fn.log_sigma.items()}


def test_segmentation_counts_only_examples_with_a_mask():
    loss_fn = CeDiRNetLoss("3dof")
    _, parts = loss_fn(torch.zeros(2, 6, 32, 32), batch(with_seg=False))
    assert "segmentation" not in parts
    _, parts = loss_fn(torch.zeros(2, 6, 32, 32), batch(with_seg=True))
    assert math.isclose(parts["segmentation"], math.log(2), rel_tol=1e-5)
