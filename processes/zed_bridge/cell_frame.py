"""One capture with the cell's geometry attached: everything a `FrameHeader` or a
recorded sample holds. The camera gives image and depth; the cell description the
intrinsics and the camera's and arm bases' poses in the world; the torque loops the
TCPs and joints."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from .cell_config import BridgeConfig, Intrinsics
from .source import CapturedImage

log = logging.getLogger("zed_bridge")

#: Pixels: SDK and cell.toml intrinsics further apart than this are worth a warning.
INTRINSICS_TOLERANCE_PX = 1.0


@dataclass
class CellFrame:
    image: CapturedImage
    intrinsics: Intrinsics
    world_from_camera: np.ndarray
    world_from_arm_base: tuple[np.ndarray, np.ndarray]
    world_from_tcp: tuple[np.ndarray, np.ndarray]
    #: 7 joint angles per arm, or None where no torque loop reported them.
    arm_joints: tuple[list[float] | None, list[float] | None]
    notes: list[str] = field(default_factory=list)


class FrameAssembler:
    def __init__(self, config: BridgeConfig, arms=None, intrinsics_from: str = "config"):
        if intrinsics_from not in ("config", "sdk"):
            raise ValueError(f"intrinsics_from = {intrinsics_from!r}: expected 'config' or 'sdk'")
        self.config = config
        self.arms = arms
        self.intrinsics_from = intrinsics_from
        self._said: set[str] = set()

    def _once(self, key: str, message: str) -> None:
        if key not in self._said:
            self._said.add(key)
            log.warning(message)

    def _intrinsics(self, image: CapturedImage) -> Intrinsics:
        configured = self.config.intrinsics
        sdk = image.sdk_intrinsics
        if sdk is None:
            return configured
        if max(abs(a - b) for a, b in zip(sdk, (configured.fx, configured.fy, configured.cx, configured.cy))) > INTRINSICS_TOLERANCE_PX:
            self._once(
                "intrinsics",
                f"the camera reports intrinsics fx={sdk[0]:.2f} fy={sdk[1]:.2f} cx={sdk[2]:.2f} cy={sdk[3]:.2f}, "
                f"{self.config.path} [camera.intrinsics] has fx={configured.fx} fy={configured.fy} cx={configured.cx} cy={configured.cy}: "
                f"using the {self.intrinsics_from}'s (docs/zed2i.md, calibration)",
            )
        return Intrinsics(*sdk) if self.intrinsics_from == "sdk" else configured

    def assemble(self, image: CapturedImage) -> CellFrame:
        if image.rgb.shape != (self.config.height, self.config.width, 3) or image.depth.shape != (self.config.height, self.config.width):
            raise ValueError(
                f"the camera delivers {image.rgb.shape[1]}x{image.rgb.shape[0]} images, {self.config.path} says "
                f"camera.width x height = {self.config.width}x{self.config.height} (frame buffers are sized from it)"
            )
        notes = list(image.notes)
        snapshots = self.arms.snapshot() if self.arms is not None else [None, None]
        tcps, joints = [], []
        for k, arm in enumerate(("left", "right")):
            s = snapshots[k]
            if s is None:
                # No torque loop is publishing: the header has no better pose to give.
                # Identity is finite (frames validate) and plainly not a real pose.
                tcps.append(np.eye(4))
                joints.append(None)
                notes.append(f"no arm/{arm}/state: {arm} TCP pose identity, joints unknown")
                if self.arms is None:
                    self._once("tcp", "arm states are not read: TCP poses are identity in frames and recordings")
                else:
                    self._once(f"tcp-{arm}", f"no fresh state on {self.config.cell_name}/arm/{arm}/state: the {arm} TCP pose is identity in frames and recordings until its torque loop publishes")
            else:
                tcps.append(self.config.world_from_arm_base[k] @ s.base_from_tcp)
                joints.append(s.q)
                self._said.discard(f"tcp-{arm}")
        return CellFrame(
            image=image,
            intrinsics=self._intrinsics(image),
            world_from_camera=self.config.world_from_camera,
            world_from_arm_base=self.config.world_from_arm_base,
            world_from_tcp=(tcps[0], tcps[1]),
            arm_joints=(joints[0], joints[1]),
            notes=notes,
        )
