"""LocNet (SPEC §2): architecture and shapes, the synthetic data, a real short training
run and resuming from a checkpoint."""

from __future__ import annotations

import csv
import json
from dataclasses import replace

import numpy as np
import pytest
import torch
from torch import nn

from cedirnet import locnet_data, train_locnet
from cedirnet.fields import centre_fields
from cedirnet.locnet import LocNet
from cedirnet.locnet_data import CLEAN_CONFIG, STRESS_CONFIG, LocNetDataset, collate, make_sample



def test_output_shape_and_non_negative():
    torch.manual_seed(0)
    model = LocNet().eval()
    for h, w in [(64, 64), (48, 80)]:
        with torch.no_grad():
            out = model(torch.randn(2, 2, h, w))
        assert out.shape == (2, 1, h, w)
        assert (out >= 0).all()
    with torch.no_grad():
        raw = model.forward_raw(torch.randn(1, 2, 32, 32))
    assert (raw < 0).any(), "forward_raw must be the pre-ReLU response"


def test_rejects_sizes_not_multiple_of_16():
    with pytest.raises(ValueError):
        LocNet()(torch.zeros(1, 2, 40, 64))


def test_architecture_matches_spec():
    model = LocNet()
    convs = [m for m in model.encoder.modules() if isinstance(m, nn.Conv2d)]
    assert [(c.in_channels, c.out_channels, c.kernel_size, c.stride) for c in convs] == [
        (2, 16, (3, 3), (2, 2)),
        (16, 16, (3, 3), (2, 2)),
        (16, 32, (3, 3), (2, 2)),
        (32, 32, (3, 3), (2, 2)),
    ]
    dil = [m for m in model.dilated.modules() if isinstance(m, nn.Conv2d)]
    assert [c.dilation[0] for c in dil] == [1, 4, 8, 12]
    assert all((c.in_channels, c.out_channels, c.kernel_size) == (32, 32, (3, 3)) for c in dil)
    deconvs = [m for m in model.decoder.modules() if isinstance(m, nn.ConvTranspose2d)]
    assert [(d.in_channels, d.out_channels) for d in deconvs] == [(128, 32), (32, 32), (32, 16), (16, 16)]
    assert all(d.kernel_size == (5, 5) and d.stride == (2, 2) and d.padding == (2, 2) and d.output_padding == (1, 1) for d in deconvs)
    assert sum(isinstance(m, nn.BatchNorm2d) for m in model.modules()) == 12
    assert (model.head.in_channels, model.head.out_channels, model.head.kernel_size) == (16, 1, (3, 3))


def test_samples_are_deterministic_and_distinct():
    a = make_sample(7, 3, 128)
    b = make_sample(7, 3, 128)
    c = make_sample(7, 4, 128)
    np.testing.assert_array_equal(a.input, b.input)
    np.testing.assert_array_equal(a.points, b.points)
    assert not np.array_equal(a.input, c.input)
    item = LocNetDataset(5, 7, 128)[3]
    np.testing.assert_array_equal(item["input"].numpy(), a.input)
    assert item["input"].shape == (2, 128, 128) and item["target"].shape == (1, 128, 128)


def test_clean_field_points_to_the_polygon_centroids():
    s = make_sample(1, 0, 256, config=CLEAN_CONFIG, keep_clean=True)
    lo, hi = locnet_data.instance_range(256, 256)
    assert lo <= len(s.points) <= hi
    np.testing.assert_array_equal(s.input, s.clean)  # no augmentation
    f = centre_fields(s.points, 256, 256)
    np.testing.assert_allclose(s.input[0], f.c_cos, atol=1e-6)  # channel 0 is C_cos
    np.testing.assert_allclose(s.input[1], f.c_sin, atol=1e-6)
    # Centroids lie on their own polygon; instances do not overlap (one id a pixel).
    for i, (x, y) in enumerate(s.points):
        assert s.instances[int(round(y)), int(round(x))] == i + 1
    # Target: 1 at the peak, near 1 at every point, 0 far from all points.
    assert s.target.max() == pytest.approx(1.0)
    for x, y in s.points:
        assert s.target[0, int(round(y)), int(round(x))] > 0.5
    far = np.hypot(f.dx, f.dy) > 15
    assert (s.target[0][far] == 0).all()


def test_augmentation_occludes_and_adds_noise():
    occluded = make_sample(2, 0, 256, config=replace(STRESS_CONFIG, noise_probability=0.0), keep_clean=True)
    zeroed = (occluded.input == 0).all(axis=0)
    assert zeroed.any(), "occlusion sets both channels to 0"
    assert (occluded.instances[zeroed] > 0).all(), "occlusion stays inside instances"
    np.testing.assert_array_equal(occluded.input[:, ~zeroed], occluded.clean[:, ~zeroed])
    noisy = make_sample(2, 0, 256, config=replace(STRESS_CONFIG, occlusion_probability=0.0), keep_clean=True)
    diff = noisy.input - noisy.clean
    assert np.abs(diff).mean() > 1e-3, "noise added"
    # Blurred noise: neighbouring pixels are strongly correlated.
    assert np.corrcoef(diff[0, :, :-1].ravel(), diff[0, :, 1:].ravel())[0, 1] > 0.9
    both = make_sample(2, 0, 256, config=STRESS_CONFIG)
    np.testing.assert_array_equal(both.points, occluded.points)  # same scene


def test_loss_weights_positives_and_hinges_the_background():
    target = torch.zeros(1, 1, 4, 4)
    target[0, 0, 1, 1] = 1.0
    raw = torch.full((1, 1, 4, 4), -0.5)
    raw[0, 0, 1, 1] = 0.5
    # heat: background at -0.5 costs nothing, the positive 50 * 0.5.
    assert float(train_locnet.locnet_loss(raw, target)) == pytest.approx(50 * 0.5 / 16)
    assert float(train_locnet.locnet_loss(raw, target, kind="raw")) == pytest.approx((50 * 0.5 + 15 * 0.5) / 16)


def _log(path):
    with open(path) as f:
        return [(int(r["iteration"]), float(r["loss"]), float(r["lr"])) for r in csv.DictReader(f)]


def _fixed_batch_loss(model, batch):
    model.train()
    with torch.no_grad():
        return float(train_locnet.locnet_loss(model.forward_raw(batch["input"]), batch["target"]))


def test_short_training_run_reduces_the_loss(tmp_path):
    out = tmp_path / "run"
    argv = ["train-locnet", "--out", str(out), "--iterations", "30", "--batch", "4", "--size", "128", "--lr", "1e-3", "--seed", "3"]
    argv += ["--workers", "0", "--threads", "1", "--eval-images", "2", "--eval-size", "128", "--checkpoint-every", "10"]
    assert train_locnet.main(argv) == 0
    rows = _log(out / "log.csv")
    assert [r[0] for r in rows] == list(range(1, 31))
    losses = np.array([r[1] for r in rows])
    assert losses[-8:].mean() < 0.8 * losses[:5].mean(), losses
    lrs = [r[2] for r in rows]
    assert lrs[0] == pytest.approx(1e-3) and all(a > b for a, b in zip(lrs, lrs[1:])), "poly decay"
    # The same fixed batch before (the seed's initial weights) and after training.
    batch = collate([LocNetDataset(4, 99, 128)[i] for i in range(4)])
    torch.manual_seed(3)
    before = _fixed_batch_loss(LocNet(), batch)
    trained, ckpt = train_locnet._load(out / "checkpoint.pt")
    assert ckpt["iteration"] == 30
    assert _fixed_batch_loss(trained, batch) < 0.8 * before
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["heldout"]["images"] == 2 and 0.0 <= metrics["heldout"]["f1"] <= 1.0
    assert "train-locnet" in metrics["command"]
    assert (out / "tb").is_dir() and any((out / "tb").iterdir())


def test_resume_continues_at_the_saved_iteration(tmp_path, capsys):
    common = ["--iterations", "8", "--batch", "2", "--size", "64", "--lr", "1e-3", "--workers", "0", "--threads", "1", "--eval-images", "0", "--checkpoint-every", "3"]
    full, split = tmp_path / "full", tmp_path / "split"
    train_locnet.main(["train-locnet", "--out", str(full), *common])
    train_locnet.main(["train-locnet", "--out", str(split), "--stop-at", "5", *common])
    assert torch.load(split / "checkpoint.pt", weights_only=False)["iteration"] == 5
    assert [r[0] for r in _log(split / "log.csv")] == [1, 2, 3, 4, 5]
    capsys.readouterr()
    train_locnet.main(["train-locnet", "--out", str(split), "--resume", *common])
    err = capsys.readouterr().err
    assert "resumed from" in err and "at iteration 5" in err
    ckpt = torch.load(split / "checkpoint.pt", weights_only=False)
    assert ckpt["iteration"] == 8
    a, b = _log(full / "log.csv"), _log(split / "log.csv")
    assert [r[0] for r in b] == list(range(1, 9))
    # Same data, weights, optimizer and schedule: the resumed run repeats the full one.
    np.testing.assert_allclose([r[1] for r in b], [r[1] for r in a], rtol=1e-3)
    np.testing.assert_allclose([r[2] for r in b], [r[2] for r in a], rtol=1e-6)
    full_sd = torch.load(full / "checkpoint.pt", weights_only=False)["model"]
    for k, v in ckpt["model"].items():
        if v.is_floating_point():
            torch.testing.assert_close(v, full_sd[k], rtol=1e-3, atol=1e-5)


def test_log_wall_time_sums_resumed_segments(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text("iteration,loss,lr,elapsed_s\n1,1,1,2.0\n2,1,1,4.0\n3,1,1,1.5\n4,1,1,3.0\n")
    assert train_locnet.log_wall_s(log) == pytest.approx(7.0)
    assert train_locnet.log_wall_s(tmp_path / "missing.csv") == 0.0
