"""LocNet, CeDiRNet's second stage (SPEC §2; the authors' Conv2dDilatedLocalization).

It turns the dense network's centre-direction field into a heat map of grasp points:

- input: (B, 2, H, W) with channels **[C_cos, C_sin]** in this order (note: the dense
  model's output lists C_sin before C_cos; swap them when feeding LocNet), H and W
  multiples of 16;
- 4 x [Conv3x3 stride 2 + BN + ReLU], channels 2 -> 16 -> 16 -> 32 -> 32 (1/16 scale);
- 4 parallel dilated Conv3x3 (dilation 1, 4, 8, 12) 32 -> 32 + BN + ReLU, concatenated
  (128 channels);
- 4 x [ConvTranspose5x5 stride 2 padding 2 output-padding 1 + BN + ReLU], channels
  128 -> 32 -> 32 -> 16 -> 16 (back to full scale);
- Conv3x3 16 -> 1 (with bias); ReLU on the output.

Convolutions followed by BN have no bias. :meth:`LocNet.forward` returns the heat
(ReLU applied), which is what is exported; training uses :meth:`LocNet.forward_raw`,
the pre-ReLU response, as the authors did (an L1 loss through the ReLU would get no
gradient wherever the response is negative). The network is fully convolutional.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

#: Input channel order.
INPUT_CHANNELS = ("C_cos", "C_sin")
#: H and W must be multiples of this.
SIZE_MULTIPLE = 16
DILATIONS = (1, 4, 8, 12)


def _conv_bn_relu(cin: int, cout: int, stride: int = 1, dilation: int = 1) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, stride=stride, padding=dilation, dilation=dilation, bias=False),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
    )


def _deconv_bn_relu(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(
        nn.ConvTranspose2d(cin, cout, 5, stride=2, padding=2, output_padding=1, bias=False),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
    )


class LocNet(nn.Module):
    """Centre-direction field [C_cos, C_sin] -> grasp-point heat map (B, 1, H, W)."""

    def __init__(self, inner_channels: int = 16, dilations: tuple[int, ...] = DILATIONS):
        super().__init__()
        c = inner_channels
        self.encoder = nn.Sequential(
            _conv_bn_relu(2, c, stride=2),
            _conv_bn_relu(c, c, stride=2),
            _conv_bn_relu(c, 2 * c, stride=2),
            _conv_bn_relu(2 * c, 2 * c, stride=2),
        )
        self.dilated = nn.ModuleList([_conv_bn_relu(2 * c, 2 * c, dilation=d) for d in dilations])
        self.decoder = nn.Sequential(
            _deconv_bn_relu(len(dilations) * 2 * c, 2 * c),
            _deconv_bn_relu(2 * c, 2 * c),
            _deconv_bn_relu(2 * c, c),
            _deconv_bn_relu(c, c),
        )
        self.head = nn.Conv2d(c, 1, 3, padding=1)
        # A small output layer so that the untrained heat starts near zero.
        nn.init.xavier_normal_(self.head.weight, gain=0.05)
        nn.init.zeros_(self.head.bias)

    def forward_raw(self, fields: torch.Tensor) -> torch.Tensor:
        """Pre-ReLU response (B, 1, H, W); the training loss is taken on this."""
        h, w = fields.shape[-2:]
        if not torch.jit.is_tracing() and (h % SIZE_MULTIPLE or w % SIZE_MULTIPLE):
            raise ValueError(f"LocNet needs H and W multiples of {SIZE_MULTIPLE}, got {h}x{w}")
        x = self.encoder(fields)
        x = torch.cat([branch(x) for branch in self.dilated], dim=1)
        return self.head(self.decoder(x))

    def forward(self, fields: torch.Tensor) -> torch.Tensor:
        """Heat map relu(response), (B, 1, H, W), non-negative."""
        return F.relu(self.forward_raw(fields))


def parameter_count(module: nn.Module) -> int:
    return sum(p.numel() for p in module.parameters())
