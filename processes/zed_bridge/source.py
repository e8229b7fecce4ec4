"""Frame sources: the ZED2i (`zed_source`) and a synthetic stand-in with a known
pattern, so everything downstream of the camera (publishing, recording) is tested
without the camera or its SDK."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .frame_contract import DepthSource


@dataclass
class CapturedImage:
    """What a camera delivers for one capture: aligned left image and depth."""

    #: (height, width, 3) uint8, RGB.
    rgb: np.ndarray
    #: (height, width) float32, metres along the camera axis, NaN where unmeasured.
    depth: np.ndarray
    capture_unix_ns: int
    #: Where the frame came from (camera serial), at most 64 bytes in the header.
    source: str
    depth_source: DepthSource = DepthSource.MEASURED
    #: The camera's own left-image intrinsics (fx, fy, cx, cy) when it reports them.
    sdk_intrinsics: tuple[float, float, float, float] | None = None
    notes: list[str] = field(default_factory=list)


class FrameSource(Protocol):
    width: int
    height: int

    def grab(self) -> CapturedImage:
        """Blocks until the next capture; raises on a camera failure."""
        ...

    def close(self) -> None: ...


#: Every this-many-th pixel of the synthetic depth is NaN, as unmeasured ZED pixels are.
SYNTHETIC_NAN_EVERY = 997


def synthetic_rgb(width: int, height: int, index: int) -> np.ndarray:
    """Byte i of capture `index` (row-major, 3 per pixel) is (i + 7 * index) mod 256."""
    n = width * height * 3
    return ((np.arange(n, dtype=np.uint64) + 7 * index) % 256).astype(np.uint8).reshape(height, width, 3)


def synthetic_depth(width: int, height: int, index: int) -> np.ndarray:
    """Pixel p of capture `index` is 0.001 * (500 + (7 p + index) mod 3000) metres (f32
    arithmetic, which Rust reproduces bit for bit), NaN at every 997th pixel."""
    p = np.arange(width * height, dtype=np.int64)
    depth = ((7 * p + index) % 3000 + 500).astype(np.float32) * np.float32(0.001)
    depth[p % SYNTHETIC_NAN_EVERY == 0] = np.nan
    return depth.reshape(height, width)


class SyntheticSource:
    """A stand-in camera whose n-th capture is `synthetic_rgb/depth(.., n)`."""

    def __init__(self, width: int, height: int, name: str = "synthetic:zed_bridge"):
        self.width, self.height = width, height
        self.name = name
        self.index = 0
        # Only capture 0 is built: uint8 addition wraps modulo 256 by itself.
        self._rgb_base = synthetic_rgb(width, height, 0)

    def grab(self) -> CapturedImage:
        i = self.index
        self.index += 1
        return CapturedImage(
            rgb=self._rgb_base + np.uint8((7 * i) % 256),
            depth=synthetic_depth(self.width, self.height, i),
            capture_unix_ns=time.time_ns(),
            source=self.name,
        )

    def close(self) -> None:
        pass
