"""The CeDiRNet training loss (SPEC §2): L1 on the centre direction, on R and on each orientation
sin/cos pair (inside the 30 x 30 px boxes), BCE on the segmentation logit (only for examples
with a cloth mask). Terms are combined by uncertainty weighting, L / (2 sigma^2) +
log sigma, with one learnable log sigma per term that is a parameter of this module,
so the optimiser updates it (the authors' 3-DoF code never handed it over).

The centre direction is weighted one of two ways (`direction`):
- "balanced" (default): every pixel but the centre-ignore ones, the boxes and the
  background each half of the weight (`fields.direction_weights`), as the authors'
  CeDiRNet loss weights foreground instances and background;
- "boxes": only inside the boxes, the literal reading of SPEC §2, which leaves the
  field away from the grasp free (LocNet then finds extra peaks there).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from .model import AXES


def masked_l1(prediction: torch.Tensor, target: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean |prediction - target| over the pixels where `mask` (B, 1, H, W) is true."""
    m = mask.to(prediction.dtype)
    count = m.sum() * prediction.shape[1]
    return ((prediction - target).abs() * m).sum() / count.clamp(min=1.0)


DIRECTION_WEIGHTINGS = ("balanced", "boxes")


def weighted_l1(prediction: torch.Tensor, target: torch.Tensor, weight: torch.Tensor) -> torch.Tensor:
    """Sum of weight * |prediction - target| per example (weights (B, 1, H, W) summing
    to 1 each), averaged over the examples and the channels."""
    per_example = ((prediction - target).abs() * weight).sum(dim=(1, 2, 3))
    return per_example.mean() / prediction.shape[1]


class CeDiRNetLoss(nn.Module):
    def __init__(self, variant: str, direction: str = "balanced"):
        super().__init__()
        if direction not in DIRECTION_WEIGHTINGS:
            raise ValueError(f"direction weighting {direction!r}: expected one of {', '.join(DIRECTION_WEIGHTINGS)}")
        self.direction = direction
        self.axes = AXES[variant]
        self.terms = ["direction", "distance", "segmentation"] + [f"orientation_{a}" for a in self.axes]
        self.log_sigma = nn.ParameterDict({t: nn.Parameter(torch.zeros(())) for t in self.terms})

    def forward(self, output: torch.Tensor, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, float]]:
        parts: dict[str, torch.Tensor] = {
            "direction": weighted_l1(output[:, 0:2], batch["c"], batch["direction_weight"])
            if self.direction == "balanced"
            else masked_l1(output[:, 0:2], batch["c"], batch["direction_valid"]),
            "distance": masked_l1(output[:, 2:3], batch["r"], batch["box"]),
        }
        has_seg = batch["has_seg"].bool()
        if has_seg.any():
            parts["segmentation"] = F.binary_cross_entropy_with_logits(output[has_seg, 3:4], batch["seg"][has_seg])
        for i, axis in enumerate(self.axes):
            parts[f"orientation_{axis}"] = masked_l1(output[:, 4 + 2 * i : 6 + 2 * i], batch["orientation"][:, 2 * i : 2 * i + 2], batch["box"])
        total = output.new_zeros(())
        for name, value in parts.items():
            log_sigma = self.log_sigma[name]
            total = total + value * 0.5 * torch.exp(-2.0 * log_sigma) + log_sigma
        return total, {name: float(v.detach()) for name, v in parts.items()}
