"""Train, evaluate and export LocNet (SPEC §2) on synthetic direction fields.

    python -m cedirnet.train_locnet train-locnet --out DIR [--iterations N] [--batch B]
        [--size 512] [--seed S] [--resume] [--lr 1e-4] [--export models/locnet.onnx]
    python -m cedirnet.train_locnet eval-locnet --checkpoint DIR/checkpoint.pt
    python -m cedirnet.train_locnet export-locnet --checkpoint DIR/checkpoint.pt --onnx models/locnet.onnx

train-locnet: Adam, poly 0.9 LR decay per iteration (lr * (1 - it / N) ** 0.9), L1 with
x50 on positives (target > 0; --loss, see :func:`locnet_loss`); sample i of iteration it is
(seed, it * batch + i) of :mod:`cedirnet.locnet_data`, so a resumed run sees the same
data as an uninterrupted one. Writes DIR/log.csv (iteration, loss, lr, elapsed_s),
TensorBoard scalars in DIR/tb, DIR/checkpoint.pt (model, optimizer, scheduler,
iteration, arguments) every --checkpoint-every iterations and at the end, then
evaluates F1 at 20 px on a held-out synthetic set (another seed, augmentation on,
--eval-size, 512 by default) into DIR/metrics.json, and with --export writes the ONNX
model and its card. ``--resume`` continues from DIR/checkpoint.pt at its iteration.

The shipped models/locnet.onnx came from a CPU run (its card has the exact command):
256x256 training images (LocNet is fully convolutional; the held-out set is 512x512),
lr 1e-3 rather than the authors' 1e-4 since the run is some 100x shorter than theirs,
and the heat loss with a 0.1 background margin: with the plain L1 the background keeps
many faint local maxima above the 0.01 peak threshold (in 300-iteration trials the
held-out precision was 0.04 with the raw L1, 0.11 with the heat loss, 0.84 with the
margin; recall 0.99 throughout).
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import os
import shlex
import sys
import time
from pathlib import Path

import torch
from torch.utils.data import DataLoader

from . import locnet_data
from .locnet import INPUT_CHANNELS, SIZE_MULTIPLE, LocNet, parameter_count
from .locnet_data import STRESS_CONFIG, TRAIN_CONFIG, LocNetDataset, collate
from .metrics import MAX_DIST_PX, average_f1
from .onnx_export import export_onnx, parity, write_card
from .peaks import PEAKS_CARD, THRESHOLD, find_peaks

POSITIVE_WEIGHT = 50.0
POLY_POWER = 0.9
EXPORT_SIZE = 768
OPSET = 17
DEFAULT_EVAL_SEED = 987654321


LOSSES = ("heat", "raw")


def locnet_loss(raw: torch.Tensor, target: torch.Tensor, positive_weight: float = POSITIVE_WEIGHT, kind: str = "heat", margin: float = 0.0) -> torch.Tensor:
    """Mean over pixels of w * L1, w = positive_weight on positives (target > 0), else 1.

    kind "raw" (the authors'): |raw - target| everywhere, so the background response
    hovers around 0 on both sides and part of it stays above the 0.01 peak threshold.
    kind "heat" (default): the L1 of the heat relu(raw) on the background (a hinge that
    pushes the response to <= 0, which the output ReLU turns into exactly 0) and of the
    raw response on positives (so a negative response there still gets a gradient).
    With ``margin`` > 0 the background term is relu(raw + margin): the background
    response is pushed below -margin, a safety margin under the 0.01 peak threshold.
    """
    positive = target > 0
    weight = torch.where(positive, torch.full_like(target, positive_weight), torch.ones_like(target))
    if kind == "raw":
        err = (raw - target).abs()
    elif kind == "heat":
        err = torch.where(positive, (raw - target).abs(), torch.relu(raw + margin))
    else:
        raise ValueError(f"loss kind {kind!r} not in {LOSSES}")
    return (weight * err).mean()


def poly_lambda(total: int, power: float = POLY_POWER):
    return lambda it: max(0.0, 1.0 - it / float(max(total, 1))) ** power


def _command(argv: list[str]) -> str:
    main_file = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else ""
    module = "cedirnet" if main_file == "__main__.py" else "cedirnet.train_locnet"
    return shlex.join(["python", "-m", module, *argv])


def _save_checkpoint(path: Path, model, optimizer, scheduler, iteration: int, args: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    torch.save(
        {"model": model.state_dict(), "optimizer": optimizer.state_dict(), "scheduler": scheduler.state_dict(), "iteration": iteration, "args": args},
        tmp,
    )
    os.replace(tmp, path)


def _trim_log(log_path: Path, upto: int) -> None:
    """Keep the log rows of iterations <= upto (a resumed run rewrites the rest)."""
    if not log_path.exists():
        return
    with log_path.open() as f:
        rows = list(csv.reader(f))
    if not rows:
        return
    kept = [rows[0]] + [r for r in rows[1:] if r and int(r[0]) <= upto]
    with log_path.open("w", newline="") as f:
        csv.writer(f).writerows(kept)


def log_wall_s(log_path: Path) -> float:
    """Training wall time summed over the resumed segments of a log (elapsed_s restarts
    at each resume; work lost after the last checkpoint of a killed run is not counted)."""
    if not log_path.exists():
        return 0.0
    with log_path.open() as f:
        elapsed = [float(r["elapsed_s"]) for r in csv.DictReader(f)]
    total, last = 0.0, 0.0
    for e in elapsed:
        if e < last:
            total += last
        last = e
    return round(total + last, 1)


def evaluate(model: LocNet, images: int, seed: int, size: int, config=TRAIN_CONFIG, threshold: float = THRESHOLD, max_dist: float = MAX_DIST_PX, batch: int = 4) -> dict:
    """Held-out F1 at max_dist px: per-image P/R/F1 averaged over `images` samples."""
    data = LocNetDataset(images, seed, size, config)
    loader = DataLoader(data, batch_size=batch, shuffle=False, collate_fn=collate)
    was_training = model.training
    model.eval()
    pairs = []
    with torch.no_grad():
        for b in loader:
            peaks = find_peaks(model(b["input"]), threshold=threshold)
            pairs.extend(([(x, y) for x, y, _ in p], pts.numpy()) for p, pts in zip(peaks, b["points"]))
    model.train(was_training)
    result = average_f1(pairs, max_dist).as_dict()
    result.update({"seed": seed, "size": size, "max_dist_px": max_dist, "threshold": threshold, "augmentation": config.augmentation()})
    return result


def evaluate_all(model: LocNet, images: int, seed: int, size: int) -> dict:
    return {
        "heldout": evaluate(model, images, seed, size, TRAIN_CONFIG),
        "heldout_all_occluded_and_noisy": evaluate(model, images, seed, size, STRESS_CONFIG),
    }


def train(args: argparse.Namespace, argv: list[str]) -> dict:
    torch.set_num_threads(args.threads)
    if args.size % SIZE_MULTIPLE or args.eval_size % SIZE_MULTIPLE:
        raise SystemExit(f"--size and --eval-size must be multiples of {SIZE_MULTIPLE}")
    if args.eval_seed == args.seed:
        raise SystemExit("--eval-seed must differ from --seed (held-out set)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    ckpt_path, log_path = out / "checkpoint.pt", out / "log.csv"
    run_args = {k: v for k, v in vars(args).items() if k not in ("func", "resume", "stop_at")}

    torch.manual_seed(args.seed)
    model = LocNet()
    optimizer = torch.optim.Adam(model.parameters(), lr=args.lr)
    scheduler = torch.optim.lr_scheduler.LambdaLR(optimizer, poly_lambda(args.iterations))
    start = 0
    if args.resume and ckpt_path.exists():
        ckpt = torch.load(ckpt_path, map_location="cpu", weights_only=False)
        model.load_state_dict(ckpt["model"])
        optimizer.load_state_dict(ckpt["optimizer"])
        scheduler.load_state_dict(ckpt["scheduler"])
        start = int(ckpt["iteration"])
        print(f"resumed from {ckpt_path} at iteration {start}", file=sys.stderr)
    elif args.resume:
        print(f"--resume: no {ckpt_path}, starting at iteration 0", file=sys.stderr)
    _trim_log(log_path, start)

    from torch.utils.tensorboard import SummaryWriter
    from tqdm import tqdm

    writer = SummaryWriter(str(out / "tb"))
    data = LocNetDataset(args.iterations * args.batch, args.seed, args.size, TRAIN_CONFIG)
    stop = args.iterations if args.stop_at is None else max(start, min(args.stop_at, args.iterations))
    sampler = range(start * args.batch, stop * args.batch)
    loader = DataLoader(data, batch_size=args.batch, sampler=sampler, collate_fn=collate, num_workers=args.workers, persistent_workers=False)
    new_log = not log_path.exists() or log_path.stat().st_size == 0
    t0 = time.time()
    model.train()
    iteration = start
    with log_path.open("a", newline="") as log_file:
        log = csv.writer(log_file)
        if new_log:
            log.writerow(["iteration", "loss", "lr", "elapsed_s"])
        bar = tqdm(loader, total=stop, initial=start, desc="train-locnet", mininterval=5.0, file=sys.stderr)
        for batch in bar:
            lr = optimizer.param_groups[0]["lr"]
            loss = locnet_loss(model.forward_raw(batch["input"]), batch["target"], kind=args.loss, margin=args.margin)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            scheduler.step()
            iteration += 1
            value = float(loss.detach())
            log.writerow([iteration, f"{value:.6g}", f"{lr:.6g}", f"{time.time() - t0:.1f}"])
            writer.add_scalar("train/loss", value, iteration)
            writer.add_scalar("train/lr", lr, iteration)
            bar.set_postfix(loss=f"{value:.4f}", lr=f"{lr:.2e}", refresh=False)
            if iteration % args.checkpoint_every == 0 or iteration == stop:
                log_file.flush()
                _save_checkpoint(ckpt_path, model, optimizer, scheduler, iteration, run_args)
        bar.close()
    if iteration == start:
        _save_checkpoint(ckpt_path, model, optimizer, scheduler, iteration, run_args)
    train_s = time.time() - t0
    if iteration < args.iterations:
        print(f"stopped at iteration {iteration} of {args.iterations} (--stop-at); continue with --resume", file=sys.stderr)
        writer.close()
        return {"iteration": iteration, "train_wall_s": round(train_s, 1)}

    metrics = {"iteration": iteration, "train_wall_s": log_wall_s(log_path), "last_segment_wall_s": round(train_s, 1)}
    if args.eval_images > 0:
        t1 = time.time()
        metrics.update(evaluate_all(model, args.eval_images, args.eval_seed, args.eval_size))
        metrics["eval_wall_s"] = round(time.time() - t1, 1)
        for name in ("heldout", "heldout_all_occluded_and_noisy"):
            writer.add_scalar(f"eval/{name}_f1_20px", metrics[name]["f1"], iteration)
        print(json.dumps({k: metrics[k]["f1"] for k in ("heldout", "heldout_all_occluded_and_noisy")}), file=sys.stderr)
    metrics["command"] = _command(argv)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    writer.close()
    if args.export:
        export(model, Path(args.export), run_args, metrics, _command(argv))
    return metrics


def locnet_card(run_args: dict, metrics: dict, command: str, parity_diff: float, parity_sizes: list, onnx_path: Path, model: LocNet) -> dict:
    held = metrics.get("heldout", {})
    stress = metrics.get("heldout_all_occluded_and_noisy", {})
    data = onnx_path.read_bytes()
    return {
        "model": "locnet",
        "format": "onnx",
        "file": onnx_path.name,
        "file_bytes": len(data),
        "sha256": hashlib.sha256(data).hexdigest(),
        "opset": OPSET,
        "architecture": "CeDiRNet Conv2dDilatedLocalization (SPEC §2), cedirnet.locnet.LocNet",
        "parameters": parameter_count(model),
        "inputs": [
            {
                "name": "fields",
                "shape": [1, 2, EXPORT_SIZE, EXPORT_SIZE],
                "dtype": "float32",
                "channels": list(INPUT_CHANNELS),
                "dynamic_axes": {"2": "height", "3": "width"},
                "size_multiple": SIZE_MULTIPLE,
                "meaning": "centre-direction field, C_cos = dy / r, C_sin = dx / r (dx = cx - x, x column)",
            }
        ],
        "outputs": [
            {
                "name": "heat",
                "shape": [1, 1, EXPORT_SIZE, EXPORT_SIZE],
                "dtype": "float32",
                "dynamic_axes": {"2": "height", "3": "width"},
                "meaning": "grasp-point heat map, ReLU applied (non-negative), about 1 at a point",
            }
        ],
        "training": {
            "data": locnet_data.describe(TRAIN_CONFIG),
            "iterations": metrics.get("iteration", run_args.get("iterations")),
            "batch": run_args.get("batch"),
            "size": run_args.get("size"),
            "seed": run_args.get("seed"),
            "lr": run_args.get("lr"),
            "margin": run_args.get("margin"),
            "optimizer": "Adam",
            "schedule": f"poly {POLY_POWER} per iteration",
            "loss": f"{run_args.get('loss', 'heat')}: " + (
                f"L1 of the heat on the background as relu(raw + {run_args.get('margin', 0.0):g}), of the raw response on positives"
                if run_args.get("loss", "heat") == "heat"
                else "L1 of the raw (pre-ReLU) response"
            ) + f", x{POSITIVE_WEIGHT:g} where target > 0",
            "train_wall_s": metrics.get("train_wall_s"),
            "device": "cpu",
        },
        "metrics": {
            "f1_20px": held.get("f1"),
            "precision": held.get("precision"),
            "recall": held.get("recall"),
            "heldout_images": held.get("images"),
            "heldout_size": held.get("size"),
            "heldout_seed": held.get("seed"),
            "noise_and_occlusion": True,
            "augmentation": held.get("augmentation"),
            "all_occluded_and_noisy": {k: stress.get(k) for k in ("f1", "precision", "recall", "images", "augmentation")} if stress else None,
            "matching": "Hungarian, match if distance < 20 px, per-image P/R/F1 averaged",
        },
        "parity_max_abs_diff": parity_diff,
        "parity_sizes": parity_sizes,
        "command": command,
        "cwd": "training",
        "peaks": PEAKS_CARD,
        "torch": torch.__version__,
    }


def export(model: LocNet, onnx_path: Path, run_args: dict, metrics: dict, command: str) -> dict:
    """Write `onnx_path` (dynamic H, W; traced at 1x2x768x768) and its card."""
    model = model.eval()
    example = torch.from_numpy(locnet_data.make_sample(DEFAULT_EVAL_SEED + 1, 0, EXPORT_SIZE).input)[None]
    export_onnx(model, (example,), onnx_path, ["fields"], ["heat"], opset=OPSET, dynamic_axes={"fields": {2: "height", 3: "width"}, "heat": {2: "height", 3: "width"}})
    second = torch.from_numpy(locnet_data.make_sample(DEFAULT_EVAL_SEED + 1, 1, 512, 256, STRESS_CONFIG).input)[None]
    diff = max(parity(model, onnx_path, (example,)), parity(model, onnx_path, (second,)))
    card = locnet_card(run_args, metrics, command, diff, [[1, 2, EXPORT_SIZE, EXPORT_SIZE], [1, 2, 512, 256]], onnx_path, model)
    path = write_card(onnx_path, card)
    print(f"wrote {onnx_path} ({onnx_path.stat().st_size} bytes) and {path}; parity max |diff| {diff:.3g}", file=sys.stderr)
    return card


def _load(checkpoint: Path) -> tuple[LocNet, dict]:
    ckpt = torch.load(checkpoint, map_location="cpu", weights_only=False)
    model = LocNet()
    model.load_state_dict(ckpt["model"])
    return model.eval(), ckpt


def cmd_eval(args: argparse.Namespace, argv: list[str]) -> dict:
    torch.set_num_threads(args.threads)
    model, _ = _load(Path(args.checkpoint))
    metrics = evaluate_all(model, args.eval_images, args.eval_seed, args.eval_size)
    print(json.dumps(metrics, indent=2))
    return metrics


def cmd_export(args: argparse.Namespace, argv: list[str]) -> dict:
    torch.set_num_threads(args.threads)
    ckpt_path = Path(args.checkpoint)
    model, ckpt = _load(ckpt_path)
    metrics_path = Path(args.metrics) if args.metrics else ckpt_path.parent / "metrics.json"
    metrics = json.loads(metrics_path.read_text()) if metrics_path.exists() else {"iteration": ckpt["iteration"]}
    if "last_segment_wall_s" not in metrics:  # metrics.json of a run before train_wall_s summed the segments
        metrics["train_wall_s"] = log_wall_s(ckpt_path.parent / "log.csv")
    command = metrics.get("command", "") + " && " + _command(argv) if metrics.get("command") else _command(argv)
    return export(model, Path(args.onnx), ckpt.get("args", {}), metrics, command)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="cedirnet.train_locnet", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p):
        p.add_argument("--threads", type=int, default=2, help="torch threads (default 2; on cores busy with other work 1 is many times faster)")
        p.add_argument("--eval-images", type=int, default=100, help="held-out images (default 100)")
        p.add_argument("--eval-size", type=int, default=512, help="held-out image size (default 512)")
        p.add_argument("--eval-seed", type=int, default=DEFAULT_EVAL_SEED, help="held-out seed")

    t = sub.add_parser("train-locnet", help="train LocNet on synthetic direction fields")
    t.add_argument("--out", required=True, help="run folder: log.csv, tb/, checkpoint.pt, metrics.json")
    t.add_argument("--iterations", type=int, default=20000)
    t.add_argument("--batch", type=int, default=8)
    t.add_argument("--size", type=int, default=512, help="training image size (multiple of 16)")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    t.add_argument("--lr", type=float, default=1e-4)
    t.add_argument("--stop-at", type=int, default=None, help="stop after this iteration (checkpointed), as if interrupted; --resume goes on")
    t.add_argument("--margin", type=float, default=0.1, help="background margin of the heat loss (default 0.1, see locnet_loss)")
    t.add_argument("--loss", choices=LOSSES, default="heat", help="see locnet_loss (default heat)")
    t.add_argument("--checkpoint-every", type=int, default=250)
    t.add_argument("--workers", type=int, default=1, help="data-loader worker processes (0: in the main process)")
    t.add_argument("--export", default=None, help="also write this ONNX model and its card")
    common(t)
    t.set_defaults(func=train)

    e = sub.add_parser("eval-locnet", help="held-out F1 of a checkpoint")
    e.add_argument("--checkpoint", required=True)
    common(e)
    e.set_defaults(func=cmd_eval)

    x = sub.add_parser("export-locnet", help="write the ONNX model and card of a checkpoint")
    x.add_argument("--checkpoint", required=True)
    x.add_argument("--onnx", required=True, help="e.g. ../models/locnet.onnx")
    x.add_argument("--metrics", default=None, help="metrics.json (default: next to the checkpoint)")
    common(x)
    x.set_defaults(func=cmd_export)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    threads = torch.get_num_threads()
    try:
        args.func(args, argv)
    finally:
        torch.set_num_threads(threads)
    return 0


if __name__ == "__main__":
    sys.exit(main())
