"""Generic ONNX export, onnxruntime parity and the LocNet model card."""

from __future__ import annotations

import json

import onnx
import torch

from cedirnet import train_locnet
from cedirnet.locnet import LocNet
from cedirnet.onnx_export import card_path, export_onnx, parity, run_onnx, write_card

torch.set_num_threads(2)


def _small_locnet(seed=0) -> LocNet:
    torch.manual_seed(seed)
    model = LocNet(inner_channels=4)
    # Non-trivial BatchNorm statistics, so that eval-mode folding is exercised.
    for m in model.modules():
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
            m.weight.data.uniform_(0.5, 1.5)
            m.bias.data.uniform_(-0.2, 0.2)
    torch.nn.init.normal_(model.head.weight, std=0.3)
    return model.eval()


def test_export_parity_fixed_shape(tmp_path):
    model = _small_locnet()
    x = torch.randn(1, 2, 64, 64)
    path = export_onnx(model, (x,), tmp_path / "small.onnx", ["fields"], ["heat"], opset=17)
    m = onnx.load(str(path))
    assert m.opset_import[0].version == 17
    assert [i.name for i in m.graph.input] == ["fields"] and [o.name for o in m.graph.output] == ["heat"]
    diff = parity(model, path, (x,))
    assert diff < 1e-4
    with torch.no_grad():
        assert float(model(x).abs().max()) > 1e-3, "the check must compare non-zero outputs"


def test_export_parity_dynamic_sizes(tmp_path):
    model = _small_locnet(1)
    path = export_onnx(
        model, (torch.randn(1, 2, 64, 64),), tmp_path / "dyn.onnx", ["fields"], ["heat"], dynamic_axes={"fields": {2: "h", 3: "w"}, "heat": {2: "h", 3: "w"}}
    )
    for shape in [(1, 2, 64, 64), (1, 2, 32, 96)]:
        x = torch.randn(*shape)
        assert parity(model, path, (x,)) < 1e-4
        assert run_onnx(path, (x,))[0].shape == (1, 1) + shape[2:]


def test_parity_detects_a_different_module(tmp_path):
    model = _small_locnet()
    x = torch.randn(1, 2, 32, 32)
    path = export_onnx(model, (x,), tmp_path / "m.onnx", ["fields"], ["heat"])
    with torch.no_grad():
        model.head.bias += 0.5
    assert parity(model, path, (x,)) > 0.1


def test_card_path_and_write(tmp_path):
    assert card_path(tmp_path / "locnet.onnx") == tmp_path / "locnet.card.json"
    assert card_path(tmp_path / "locnet.card.json") == tmp_path / "locnet.card.json"
    out = write_card(tmp_path / "sub" / "x.onnx", {"model": "x", "n": 1})
    assert out == tmp_path / "sub" / "x.card.json"
    assert json.loads(out.read_text()) == {"model": "x", "n": 1}


def test_locnet_export_writes_model_and_card(tmp_path):
    torch.manual_seed(0)
    model = LocNet().eval()
    metrics = {
        "iteration": 12,
        "train_wall_s": 1.0,
        "heldout": {"f1": 0.5, "precision": 0.4, "recall": 0.6, "images": 3, "size": 512, "seed": 5, "augmentation": {"circle_occlusion_p": 0.75}},
        "heldout_all_occluded_and_noisy": {"f1": 0.4, "precision": 0.3, "recall": 0.5, "images": 3, "augmentation": {}},
    }
    run_args = {"iterations": 12, "batch": 2, "size": 64, "seed": 1, "lr": 1e-3, "loss": "heat"}
    onnx_path = tmp_path / "models" / "locnet.onnx"
    train_locnet.export(model, onnx_path, run_args, metrics, "python -m cedirnet.train_locnet train-locnet --out x")
    card = json.loads((tmp_path / "models" / "locnet.card.json").read_text())
    assert card["model"] == "locnet" and card["format"] == "onnx" and card["opset"] == 17
    (inp,) = card["inputs"]
    assert inp["name"] == "fields" and inp["shape"] == [1, 2, 768, 768] and inp["dtype"] == "float32"
    assert inp["channels"] == ["C_cos", "C_sin"]
    assert card["outputs"][0]["name"] == "heat" and card["outputs"][0]["shape"] == [1, 1, 768, 768]
    for key in ("iterations", "batch", "seed", "lr", "data"):
        assert key in card["training"], key
    assert card["training"]["iterations"] == 12 and card["training"]["lr"] == 1e-3
    m = card["metrics"]
    assert (m["f1_20px"], m["precision"], m["recall"], m["heldout_images"], m["noise_and_occlusion"]) == (0.5, 0.4, 0.6, 3, True)
    assert card["parity_max_abs_diff"] < 1e-4
    assert card["command"].startswith("python -m cedirnet.train_locnet train-locnet")
    peaks = card["peaks"]
    assert peaks["threshold"] == 0.01 and peaks["max_pool"] == 11 and peaks["border_px"] == 5
    assert peaks["smoothing"]["kernel"] == 7 and peaks["smoothing"]["sigma"] == 1.0
    assert card["file_bytes"] == onnx_path.stat().st_size < 2_000_000
    # The exported model has the dynamic spatial axes the card promises.
    dims = onnx.load(str(onnx_path)).graph.input[0].type.tensor_type.shape.dim
    assert dims[0].dim_value == 1 and dims[1].dim_value == 2 and dims[2].dim_param and dims[3].dim_param
