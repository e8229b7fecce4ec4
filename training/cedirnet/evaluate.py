"""`evaluate`: the dense model plus LocNet on ICRA-format samples, as the cell runs
them (robot-aware crop, resize, fields, LocNet, peaks): F1 at 20 px after Hungarian
matching in 768 x 768 coordinates (SPEC §2), per-image P/R/F1 averaged; for matched
peaks the position error in full-image pixels and the per-axis angle errors.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from tqdm import tqdm

from .augment import AugmentSettings
from .examples import from_icra, training_example
from .icra_dataset import load_samples
from .metrics import average_f1, match_points
from .onnx_export import run_onnx
from .peaks import find_peaks
from .train_dense import load_model

log = logging.getLogger(__name__)

#: SPEC §2: matches are counted in 768 x 768 coordinates.
EVAL_SIZE = 768
REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_LOCNET = REPO_ROOT / "models" / "locnet.onnx"


def locnet_heat(path: Path, c_sin: torch.Tensor, c_cos: torch.Tensor) -> torch.Tensor:
    """LocNet's heat map (768, 768) for one direction field, resized to 768 x 768 and
    renormalised (directions do not change with scale)."""
    field = torch.stack([c_cos, c_sin])[None]
    field = F.interpolate(field, size=(EVAL_SIZE, EVAL_SIZE), mode="bilinear", align_corners=False)
    field = field / field.norm(dim=1, keepdim=True).clamp(min=1e-6)
    return torch.from_numpy(run_onnx(path, [field.numpy()])[0])[0, 0]


def evaluate(checkpoint: Path, data: Path, locnet: Path, threshold: float = 0.01) -> dict:
    model, config = load_model(checkpoint)
    samples, skipped = load_samples(data, need_depth=config["depth"])
    size = tuple(config["size"])
    axes = ["roll", "pitch", "yaw"] if config["variant"] == "6dof" else ["yaw"]
    pairs, position_errors = [], []
    angle_errors: dict[str, list[float]] = {a: [] for a in axes}
    rng = np.random.default_rng(0)
    for sample in tqdm(samples, desc="evaluate", unit="sample", file=sys.stderr):
        example = from_icra(sample, config["variant"])
        t = training_example(example, size, config["depth"], AugmentSettings.none(), rng)
        with torch.no_grad():
            out = model(t["input"][None])[0]
        heat = locnet_heat(locnet, out[0], out[1])
        peaks = find_peaks(heat, threshold=threshold)
        to_eval = np.array([EVAL_SIZE / size[1], EVAL_SIZE / size[0]])
        gt = t["points"][: int(t["count"])].numpy() * to_eval
        pred = np.array([[x, y] for x, y, _ in peaks], dtype=float).reshape(-1, 2)
        pairs.append((pred, gt))
        x0, y0, x1, y1 = example.window
        to_image = np.array([(x1 - x0) / EVAL_SIZE, (y1 - y0) / EVAL_SIZE])
        for p, g, _ in match_points(pred, gt):
            position_errors.append(float(np.linalg.norm((pred[p] - gt[g]) * to_image)))
            mx = min(int(pred[p][0] / to_eval[0]), size[1] - 1)
            my = min(int(pred[p][1] / to_eval[1]), size[0] - 1)
            for i, axis in enumerate(axes):
                predicted = math.atan2(float(out[4 + 2 * i, my, mx]), float(out[5 + 2 * i, my, mx]))
                truth = float(t["angles"][g, i])
                angle_errors[axis].append(abs(math.degrees(math.atan2(math.sin(predicted - truth), math.cos(predicted - truth)))))
    f1 = average_f1(pairs)
    return {
        "checkpoint": str(checkpoint),
        "data": str(data),
        "samples": len(samples),
        "skipped": [{"sample": s, "reason": r} for s, r in skipped],
        "f1_20px": f1.f1,
        "precision": f1.precision,
        "recall": f1.recall,
        "matched": len(position_errors),
        "position_error_px": {"mean": float(np.mean(position_errors)) if position_errors else None, "median": float(np.median(position_errors)) if position_errors else None},
        "angle_error_deg": {a: {"mean": float(np.mean(v)) if v else None, "median": float(np.median(v)) if v else None} for a, v in angle_errors.items()},
        "locnet": str(locnet),
        "peak_threshold": threshold,
    }


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="cedirnet evaluate", description=__doc__.splitlines()[0])
    p.add_argument("--checkpoint", type=Path, required=True, help="a dense checkpoint (final.pt)")
    p.add_argument("--data", type=Path, required=True, help="ICRA-format samples")
    p.add_argument("--locnet", type=Path, default=DEFAULT_LOCNET)
    p.add_argument("--threshold", type=float, default=0.01)
    p.add_argument("--json", type=Path, help="also write the report here")
    args = p.parse_args(argv)
    torch.set_num_threads(2)
    if not args.locnet.is_file():
        raise SystemExit(f"--locnet {args.locnet}: file missing (train it with `train-locnet` or use the shipped models/locnet.onnx)")
    report = evaluate(args.checkpoint, args.data, args.locnet, args.threshold)
    text = json.dumps(report, indent=2)
    if args.json:
        args.json.write_text(text + "\n")
    print(text)
    return 0
