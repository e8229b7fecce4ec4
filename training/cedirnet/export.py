"""`export`: a dense checkpoint as ONNX (opset 17) with its model card
(`NAME.card.json`): input size, channels and normalisation, the depth encoding, the
variant and output channels, the training run, metrics (from `evaluate --json`), the
onnxruntime-vs-PyTorch parity and the command that produced it. The Rust inference
process validates the model against this card at start.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

import torch

from .crop import ABOVE_GRIPPER_M
from .examples import IMAGENET_MEAN, IMAGENET_STD
from .onnx_export import export_onnx, parity, write_card
from .train_dense import load_model

OPSET = 17
#: Parity the export must reach (issue: onnxruntime vs PyTorch < 1e-4).
PARITY_LIMIT = 1e-4


def export_dense(checkpoint: Path, out: Path, metrics: dict | None = None, command: str | None = None) -> dict:
    model, config = load_model(checkpoint)
    h, w = config["size"]
    channels = 4 if config["depth"] else 3
    example = (torch.randn(1, channels, h, w, generator=torch.Generator().manual_seed(0)),)
    export_onnx(model, example, out, ["image"], ["fields"], opset=OPSET)
    difference = parity(model, out, example)
    if difference >= PARITY_LIMIT:
        raise SystemExit(f"{out}: onnxruntime and PyTorch differ by {difference:.2e} (limit {PARITY_LIMIT:.0e})")
    card = {
        "model": "cedirnet",
        "format": "onnx",
        "opset": OPSET,
        "file": out.name,
        "variant": config["variant"],
        "backbone": config["backbone"],
        "inputs": [
            {
                "name": "image",
                "shape": [1, channels, h, w],
                "dtype": "float32",
                "channels": ["R", "G", "B"] + (["D"] if config["depth"] else []),
                "normalisation": {"mean": list(IMAGENET_MEAN), "std": list(IMAGENET_STD), "scale": "RGB / 255 then (x - mean) / std"},
                "depth_encoding": "signed distance to the world XZ-plane through the holding gripper, [-0.5, 0.5] m -> [-1, 1], 0 without depth" if config["depth"] else None,
                "crop": f"robot-aware (SPEC §2): arm bases left/right/lower, {ABOVE_GRIPPER_M} m above the holding gripper; resized to {w} x {h}, aspect not kept",
            }
        ],
        "outputs": [{"name": "fields", "shape": [1, len(model.channels), h, w], "dtype": "float32", "channels": model.channels}],
        "training": {k: config[k] for k in ("command", "data", "format", "examples", "iterations", "batch", "lr", "seed", "argv")}
        | ({"direction_loss": config["direction_loss"]} if "direction_loss" in config else {})  # older checkpoints lack it
        | {"checkpoint_iteration": torch.load(checkpoint, map_location="cpu", weights_only=False)["iteration"]},
        "metrics": metrics,
        "parity_max_abs_diff": difference,
        "command": command or "python -m cedirnet export " + " ".join(shlex.quote(a) for a in sys.argv[1:]),
    }
    write_card(out, card)
    return card


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="cedirnet export", description=__doc__.splitlines()[0])
    p.add_argument("--checkpoint", type=Path, required=True)
    p.add_argument("--out", type=Path, required=True, help="the .onnx file; the card goes beside it")
    p.add_argument("--metrics", type=Path, help="an `evaluate --json` report to put in the card")
    args = p.parse_args(argv)
    metrics = json.loads(args.metrics.read_text()) if args.metrics else None
    command = "training/run export " + " ".join(shlex.quote(a) for a in argv)
    card = export_dense(args.checkpoint, args.out, metrics, command)
    print(json.dumps({"model": str(args.out), "parity_max_abs_diff": card["parity_max_abs_diff"]}))
    return 0
