"""A dense CeDiRNet checkpoint with random weights, in the training package's format,
for timing the full-size model (`compare.sh`): the weights do not change the time.

    training/run python benches/grasp_model/random_checkpoint.py --backbone convnext_base --size 1024 --out ckpt.pt
"""

from __future__ import annotations

import argparse
from pathlib import Path

import torch

from cedirnet.model import CeDiRNet


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--backbone", default="convnext_base")
    p.add_argument("--variant", default="6dof")
    p.add_argument("--size", type=int, default=768, help="square input size, a multiple of 32")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    torch.manual_seed(0)
    model = CeDiRNet(args.backbone, args.variant, depth_input=False).eval()
    config = {
        "command": "random weights (benches/grasp_model/random_checkpoint.py): timing only",
        "variant": args.variant, "backbone": args.backbone, "depth": False, "size": [args.size, args.size],
        "data": "none", "format": "none", "examples": 0, "iterations": 0, "batch": 0, "lr": 0.0, "seed": 0, "argv": [],
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"model": model.state_dict(), "iteration": 0, "config": config}, args.out)
    print(f"{args.out}: {args.backbone} {args.variant} {args.size}x{args.size}, {sum(p.numel() for p in model.parameters()) / 1e6:.1f} M parameters")


if __name__ == "__main__":
    main()
