"""A real (short) training run of the dense model, resume, ONNX export with parity,
and evaluation through LocNet."""

import csv
import json

import numpy as np
import onnx
import torch

from cedirnet.export import export_dense
from cedirnet.train_dense import load_model, train


def losses(run):
    with open(run / "log.csv") as f:
        return [float(r["loss"]) for r in csv.DictReader(f)]


def test_training_lowers_the_loss_resumes_and_exports_with_parity(sample_copy, tmp_path):
    run = tmp_path / "run"
    common = ["--data", str(sample_copy.parent), "--out", str(run), "--size", "64", "64", "--batch", "1", "--lr", "1e-3", "--checkpoint-every", "10"]
    train("finetune-6dof", common + ["--iterations", "30"])
    first = losses(run)
    assert len(first) == 30
    assert np.mean(first[-5:]) < 0.7 * np.mean(first[:5]), first
    state = torch.load(run / "checkpoint.pt", weights_only=False)
    assert state["iteration"] == 30
    # The uncertainty weights moved (they are optimised).
    assert any(abs(float(v)) > 1e-3 for v in state["loss"].values())

    # Resume to 40: the log continues at 31.
    train("finetune-6dof", common + ["--iterations", "40", "--resume"])
    with open(run / "log.csv") as f:
        iterations = [int(r["iteration"]) for r in csv.DictReader(f)]
    assert iterations == list(range(1, 41))

    model_path = tmp_path / "dense.onnx"
    card = export_dense(run / "final.pt", model_path, metrics={"f1_20px": 0.5}, command="test")
    assert card["parity_max_abs_diff"] < 1e-4
    onnx.checker.check_model(onnx.load(str(model_path)))
    written = json.loads((tmp_path / "dense.card.json").read_text())
    assert written["outputs"][0]["channels"][:4] == ["C_sin", "C_cos", "R", "S"]
    assert written["inputs"][0]["shape"] == [1, 3, 64, 64]
    assert written["metrics"] == {"f1_20px": 0.5} and written["variant"] == "6dof"
    assert written["training"]["direction_loss"] == "balanced"
    model, config = load_model(run / "final.pt")
    assert config["size"] == [64, 64] and config["examples"] == 1


def test_pretraining_3dof_then_finetuning_carries_the_shared_weights(sample_copy, tmp_path):
    common = ["--data", str(sample_copy.parent), "--format", "icra", "--size", "64", "64", "--batch", "1", "--iterations", "2"]
    pre = train("pretrain-3dof", common + ["--out", str(tmp_path / "pre")])
    fine = train("finetune-6dof", common + ["--out", str(tmp_path / "fine"), "--init", str(pre), "--lr", "0"])
    a, b = torch.load(pre, weights_only=False)["model"], torch.load(fine, weights_only=False)["model"]
    assert torch.equal(a["shared_head.2.weight"], b["shared_head.2.weight"])
    assert torch.equal(a["orientation_heads.z.2.weight"], b["orientation_heads.z.2.weight"])
    assert "orientation_heads.x.2.weight" in b and "orientation_heads.x.2.weight" not in a
