"""Generic ONNX export of a torch module, an onnxruntime (CPU) parity check and the
JSON model card written next to the model (``locnet.onnx`` -> ``locnet.card.json``).

The export uses the TorchScript-based exporter (``dynamo=False``), one file with the
weights inside (no external data), the module in eval mode.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import torch


def export_onnx(
    module: torch.nn.Module,
    example_inputs: tuple,
    path: str | os.PathLike,
    input_names: Sequence[str],
    output_names: Sequence[str],
    opset: int = 17,
    dynamic_axes: Mapping[str, Mapping[int, str]] | None = None,
) -> Path:
    """Export `module(*example_inputs)` to `path` (fixed shapes unless `dynamic_axes`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    was_training = module.training
    module.eval()
    try:
        with torch.no_grad():
            torch.onnx.export(
                module,
                tuple(example_inputs),
                str(path),
                input_names=list(input_names),
                output_names=list(output_names),
                opset_version=opset,
                dynamic_axes=dict(dynamic_axes) if dynamic_axes else None,
                do_constant_folding=True,
                dynamo=False,
            )
    finally:
        module.train(was_training)
    import onnx

    onnx.checker.check_model(onnx.load(str(path)))
    return path


def run_onnx(path: str | os.PathLike, inputs: Sequence) -> list[np.ndarray]:
    """Run the model at `path` on CPU with onnxruntime; inputs in the model's order."""
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads = max(1, min(2, os.cpu_count() or 1))
    session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
    feed = {i.name: np.ascontiguousarray(np.asarray(x.detach().cpu() if torch.is_tensor(x) else x, dtype=np.float32)) for i, x in zip(session.get_inputs(), inputs)}
    return session.run(None, feed)


def parity(module: torch.nn.Module, path: str | os.PathLike, example_inputs: tuple) -> float:
    """Largest |onnxruntime - PyTorch| over all outputs (module in eval mode)."""
    was_training = module.training
    module.eval()
    try:
        with torch.no_grad():
            expected = module(*example_inputs)
    finally:
        module.train(was_training)
    if torch.is_tensor(expected):
        expected = (expected,)
    got = run_onnx(path, example_inputs)
    if len(got) != len(expected):
        raise ValueError(f"ONNX model has {len(got)} outputs, the module {len(expected)}")
    diff = 0.0
    for e, g in zip(expected, got):
        e = e.detach().cpu().numpy()
        if e.shape != g.shape:
            raise ValueError(f"output shape {g.shape} != {e.shape}")
        diff = max(diff, float(np.max(np.abs(e.astype(np.float64) - g.astype(np.float64)))) if e.size else 0.0)
    return diff


def card_path(model_path: str | os.PathLike) -> Path:
    """``dir/name.onnx`` -> ``dir/name.card.json`` (a path already ending so is kept)."""
    p = Path(model_path)
    if p.name.endswith(".card.json"):
        return p
    return p.with_name(p.name[: -len(p.suffix)] + ".card.json" if p.suffix else p.name + ".card.json")


def write_card(path: str | os.PathLike, card: Mapping[str, Any]) -> Path:
    """Write `card` as JSON next to the model at `path`; returns the card's path."""
    out = card_path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(card, indent=2, sort_keys=False) + "\n")
    os.replace(tmp, out)
    return out
