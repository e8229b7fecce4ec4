"""The dense CeDiRNet network (SPEC §2): a timm ConvNeXt backbone, an FPN decoder
shaped like the authors' (segmentation_models_pytorch FPN, encoder depth 4, pyramid
256 channels, segmentation 128 channels, merged by addition, dropout 0.2) and four
heads (Conv3x3 + GN + ReLU 128->64, bilinear x4, Conv3x3 64->n, no activation): one
shared head for C + R + S and one per orientation axis, each a sin/cos pair.

Output channels, in order (the model card lists them; the Rust cell reads them from
there): see :data:`CHANNELS`.
"""

from __future__ import annotations

import timm
import torch
import torch.nn.functional as F
from torch import nn

#: Output channels of each variant. 6dof: the grasp's roll, pitch and yaw relative
#: to the camera frame; 3dof: only the rotation about the camera axis (yaw).
CHANNELS = {
    "6dof": ["C_sin", "C_cos", "R", "S", "Dx_sin", "Dx_cos", "Dy_sin", "Dy_cos", "Dz_sin", "Dz_cos"],
    "3dof": ["C_sin", "C_cos", "R", "S", "Dz_sin", "Dz_cos"],
}
#: Orientation axes of each variant (heads after the shared one).
AXES = {"6dof": ["x", "y", "z"], "3dof": ["z"]}
#: Backbones: ConvNeXt-B is the paper's; the small ones train on a CPU.
BACKBONES = ["convnext_base", "convnext_small", "convnext_tiny", "convnext_nano", "convnext_pico", "convnext_femto", "convnext_atto"]


def _gn(channels: int) -> nn.GroupNorm:
    return nn.GroupNorm(32 if channels % 32 == 0 else 8, channels)


class ConvGnRelu(nn.Sequential):
    def __init__(self, cin: int, cout: int):
        super().__init__(nn.Conv2d(cin, cout, 3, padding=1, bias=False), _gn(cout), nn.ReLU(inplace=True))


class SegmentationBlock(nn.Module):
    """One pyramid level brought to 1/4 scale: `upsamples` x (conv + GN + ReLU + x2)."""

    def __init__(self, cin: int, cout: int, upsamples: int):
        super().__init__()
        self.upsamples = upsamples
        blocks = [ConvGnRelu(cin, cout)]
        blocks += [ConvGnRelu(cout, cout) for _ in range(max(upsamples - 1, 0))]
        self.blocks = nn.ModuleList(blocks)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for block in self.blocks:
            x = block(x)
            if self.upsamples > 0:
                x = F.interpolate(x, scale_factor=2.0, mode="bilinear", align_corners=True)
        return x


class FpnDecoder(nn.Module):
    def __init__(self, in_channels: list[int], pyramid: int = 256, segmentation: int = 128, dropout: float = 0.2):
        super().__init__()
        self.lateral = nn.ModuleList(nn.Conv2d(c, pyramid, 1) for c in in_channels)
        self.levels = nn.ModuleList(SegmentationBlock(pyramid, segmentation, upsamples=i) for i in range(len(in_channels)))
        self.dropout = nn.Dropout2d(dropout)

    def forward(self, features: list[torch.Tensor]) -> torch.Tensor:
        p = self.lateral[-1](features[-1])
        pyramid = [p]
        for lateral, f in zip(reversed(self.lateral[:-1]), reversed(features[:-1])):
            p = lateral(f) + F.interpolate(p, size=f.shape[-2:], mode="nearest")
            pyramid.insert(0, p)
        merged = sum(level(p) for level, p in zip(self.levels, pyramid))
        return self.dropout(merged)


class Head(nn.Sequential):
    def __init__(self, cin: int, cout: int):
        super().__init__(ConvGnRelu(cin, 64), nn.Upsample(scale_factor=4.0, mode="bilinear", align_corners=True), nn.Conv2d(64, cout, 3, padding=1))


class CeDiRNet(nn.Module):
    """Dense fields (B, len(CHANNELS[variant]), H, W) of an image (B, 3 or 4, H, W);
    H and W multiples of 32."""

    def __init__(self, backbone: str = "convnext_atto", variant: str = "6dof", depth_input: bool = False, dropout: float = 0.2):
        super().__init__()
        if variant not in CHANNELS:
            raise ValueError(f"variant {variant!r}: expected one of {sorted(CHANNELS)}")
        if backbone not in BACKBONES:
            raise ValueError(f"backbone {backbone!r}: expected one of {BACKBONES}")
        self.variant, self.backbone_name, self.depth_input = variant, backbone, depth_input
        self.encoder = timm.create_model(backbone, pretrained=False, features_only=True, out_indices=(0, 1, 2, 3), in_chans=4 if depth_input else 3)
        self.decoder = FpnDecoder(self.encoder.feature_info.channels(), dropout=dropout)
        self.shared_head = Head(128, 4)
        self.orientation_heads = nn.ModuleDict({axis: Head(128, 2) for axis in AXES[variant]})

    @property
    def channels(self) -> list[str]:
        return CHANNELS[self.variant]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        decoded = self.decoder(self.encoder(x))
        outputs = [self.shared_head(decoded)] + [head(decoded) for head in self.orientation_heads.values()]
        return torch.cat(outputs, dim=1)
