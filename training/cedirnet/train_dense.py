"""`pretrain-3dof` and `finetune-6dof`: training of the dense network (SPEC §2) with
progress bar, CSV and TensorBoard logs, checkpoints and `--resume`.

Pre-training (3-DoF) reads the ViCoS Towel format or ICRA-format samples (for
example the synthetic generator's) with flips and rotations; fine-tuning (6-DoF)
reads ICRA-format samples and can start from a pre-trained checkpoint (`--init`):
the backbone, decoder, shared head and yaw head carry over, the roll and pitch heads
start fresh.
"""

from __future__ import annotations

import argparse
import csv
import logging
import math
import sys
import time
from pathlib import Path

import numpy as np
import torch
from PIL import Image
from torch.utils.data import DataLoader, Dataset
from tqdm import tqdm

from .augment import AugmentSettings, background_images
from .examples import Example, from_icra, from_towel, training_example
from .icra_dataset import load_samples
from .losses import DIRECTION_WEIGHTINGS, CeDiRNetLoss
from .model import BACKBONES, CeDiRNet
from .vicos_dataset import load_towel_images

log = logging.getLogger(__name__)


def load_examples(data: Path, data_format: str, variant: str, depth_input: bool) -> list[Example]:
    if data_format == "vicos":
        images, _ = load_towel_images(data)
        examples = [from_towel(t) for t in images]
    else:
        samples, _ = load_samples(data, need_depth=depth_input)
        examples = [from_icra(s, variant) for s in samples]
    if depth_input:
        examples = [e for e in examples if e.depth_channel is not None]
    return examples


class ExampleDataset(Dataset):
    """Examples with fresh augmentation per epoch, deterministic for (seed, epoch, index)."""

    def __init__(self, examples: list[Example], size: tuple[int, int], depth_input: bool, settings: AugmentSettings, seed: int):
        self.examples, self.size, self.depth_input, self.settings, self.seed = examples, size, depth_input, settings, seed
        self.epoch = 0
        self.backgrounds = [np.asarray(Image.open(p).convert("RGB")) for p in settings.backgrounds[:200]]

    def __len__(self) -> int:
        return len(self.examples)

    def __getitem__(self, i: int) -> dict:
        rng = np.random.default_rng([self.seed, self.epoch, i])
        return training_example(self.examples[i], self.size, self.depth_input, self.settings, rng, self.backgrounds)


def poly_lambda(total: int, power: float = 0.9):
    return lambda step: max(0.0, 1.0 - step / max(total, 1)) ** power


def build_parser(command: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=f"cedirnet {command}", description=__doc__.splitlines()[0])
    p.add_argument("--data", type=Path, required=True, help="training samples (a folder of sample_* or a ViCoS folder)")
    p.add_argument("--format", choices=["icra", "vicos"], default="vicos" if command == "pretrain-3dof" else "icra")
    p.add_argument("--out", type=Path, required=True, help="run folder: log.csv, tb/, checkpoint.pt, final.pt")
    p.add_argument("--backbone", choices=BACKBONES, default="convnext_atto")
    p.add_argument("--size", type=int, nargs=2, default=[768, 768], metavar=("H", "W"), help="model input size, multiples of 32 (paper: 768 768)")
    p.add_argument("--depth", action="store_true", help="RGB-D input (SPEC §2 depth encoding)")
    p.add_argument("--iterations", type=int, default=1000)
    p.add_argument("--batch", type=int, default=4)
    p.add_argument("--lr", type=float, default=1e-4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--direction-loss", choices=DIRECTION_WEIGHTINGS, default="balanced",
                   help="centre-direction weighting: balanced = boxes and background half each (authors' CeDiRNet), boxes = only in the boxes")
    p.add_argument("--workers", type=int, default=0)
    p.add_argument("--checkpoint-every", type=int, default=100)
    p.add_argument("--backgrounds", type=Path, help="image folder for background randomisation")
    p.add_argument("--init", type=Path, help="start from this checkpoint (pre-trained 3-DoF)")
    p.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    p.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    p.add_argument("--threads", type=int, default=2, help="CPU threads")
    return p


def save_checkpoint(path: Path, model, loss, optimizer, scheduler, iteration: int, config: dict) -> None:
    tmp = path.with_suffix(".tmp")
    torch.save(
        {"model": model.state_dict(), "loss": loss.state_dict(), "optimizer": optimizer.state_dict(), "scheduler": scheduler.state_dict(), "iteration": iteration, "config": config},
        tmp,
    )
    tmp.replace(path)


def load_model(checkpoint: Path, device: str = "cpu") -> tuple[CeDiRNet, dict]:
    state = torch.load(checkpoint, map_location=device, weights_only=False)
    config = state["config"]
    model = CeDiRNet(config["backbone"], config["variant"], config["depth"])
    model.load_state_dict(state["model"])
    return model.to(device).eval(), config


def train(command: str, argv: list[str]) -> Path:
    args = build_parser(command).parse_args(argv)
    variant = "3dof" if command == "pretrain-3dof" else "6dof"
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    if any(s % 32 for s in args.size):
        raise SystemExit(f"--size {args.size[0]} {args.size[1]}: expected multiples of 32")
    examples = load_examples(args.data, args.format, variant, args.depth)
    if not examples:
        raise SystemExit(f"{args.data}: no usable training samples (see the warnings above)")
    settings = AugmentSettings(flips_and_rotations=variant == "3dof", backgrounds=background_images(args.backgrounds))
    dataset = ExampleDataset(examples, tuple(args.size), args.depth, settings, args.seed)
    loader_generator = torch.Generator().manual_seed(args.seed)
    config = {"command": command, "variant": variant, "backbone": args.backbone, "depth": args.depth, "size": list(args.size), "data": str(args.data),
              "format": args.format, "examples": len(examples), "iterations": args.iterations, "batch": args.batch, "lr": args.lr, "seed": args.seed,
              "direction_loss": args.direction_loss,
              "argv": [command] + argv}

    model = CeDiRNet(args.backbone, variant, args.depth).to(args.device)
    loss_fn = CeDiRNetLoss(variant, args.direction_loss).to(args.device)
    if args.init is not None:
        init = torch.load(args.init, map_location=args.device, weights_only=False)["model"]
        own = model.state_dict()
        carried = {k: v for k, v in init.items() if k in own and own[k].shape == v.shape}
        model.load_state_dict(carried, strict=False)
        log.info("initialised %d of %d tensors from %s", len(carried), len(own), args.init)
    optimizer = torch.optim.Adam(list(model.parameters()) + list(loss_fn.parameters()), lr=args.lr)
    scheduler = torch.optim.lr_scheduler.LambdaLR(optimizer, poly_lambda(args.iterations))
    args.out.mkdir(parents=True, exist_ok=True)
    checkpoint = args.out / "checkpoint.pt"
    iteration = 0
    if args.resume:
        if not checkpoint.is_file():
            raise SystemExit(f"--resume: {checkpoint} does not exist")
        state = torch.load(checkpoint, map_location=args.device, weights_only=False)
        model.load_state_dict(state["model"])
        loss_fn.load_state_dict(state["loss"])
        optimizer.load_state_dict(state["optimizer"])
        scheduler.load_state_dict(state["scheduler"])
        iteration = state["iteration"]
        log.info("resumed at iteration %d", iteration)

    from torch.utils.tensorboard import SummaryWriter

    writer = SummaryWriter(str(args.out / "tb"))
    log_path = args.out / "log.csv"
    new_log = not (args.resume and log_path.is_file())
    with open(log_path, "w" if new_log else "a", newline="") as log_file:
        fields = ["iteration", "loss", "lr", "seconds"] + loss_fn.terms + [f"log_sigma_{t}" for t in loss_fn.terms]
        csv_log = csv.DictWriter(log_file, fieldnames=fields)
        if new_log:
            csv_log.writeheader()
        model.train()
        progress = tqdm(total=args.iterations, initial=iteration, desc=command, unit="it", file=sys.stderr)
        start = time.time()
        while iteration < args.iterations:
            dataset.epoch = iteration // max(len(dataset) // args.batch, 1)
            loader = DataLoader(dataset, batch_size=args.batch, shuffle=True, drop_last=len(dataset) >= args.batch, num_workers=args.workers, generator=loader_generator)
            for batch in loader:
                batch = {k: v.to(args.device) for k, v in batch.items()}
                output = model(batch["input"])
                loss, parts = loss_fn(output, batch)
                optimizer.zero_grad(set_to_none=True)
                loss.backward()
                optimizer.step()
                scheduler.step()
                iteration += 1
                row = {"iteration": iteration, "loss": float(loss.detach()), "lr": scheduler.get_last_lr()[0], "seconds": round(time.time() - start, 2)}
                row.update({t: parts.get(t, "") for t in loss_fn.terms})
                row.update({f"log_sigma_{t}": float(loss_fn.log_sigma[t].detach()) for t in loss_fn.terms})
                csv_log.writerow(row)
                writer.add_scalar("loss/total", float(loss.detach()), iteration)
                for t, v in parts.items():
                    writer.add_scalar(f"loss/{t}", v, iteration)
                progress.update(1)
                progress.set_postfix(loss=f"{float(loss.detach()):.3f}")
                if iteration % args.checkpoint_every == 0 or iteration == args.iterations:
                    log_file.flush()
                    save_checkpoint(checkpoint, model, loss_fn, optimizer, scheduler, iteration, config)
                if iteration >= args.iterations:
                    break
        progress.close()
    writer.close()
    final = args.out / "final.pt"
    save_checkpoint(final, model, loss_fn, optimizer, scheduler, iteration, config)
    log.info("%s: %d iterations, final checkpoint %s", command, iteration, final)
    return final
