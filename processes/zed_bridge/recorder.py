"""Records captures as ICRA 2024 samples (SPEC §3), the layout `shared/icra_dataset`
and the training package read: `sample_NNNNNN/observation_start/` with
image_left.png, depth_map.tiff (float32 metres, NaN where unmeasured),
camera_intrinsics.json, camera_pose_in_world.json, arm_{left,right}_pose_in_world.json,
arm_{left,right}_tcp_pose_in_world.json and, where a torque loop reported them,
arm_{left,right}_joints.json (the same files `icra_dataset::write_observation`
writes). `grasp/` is left to the annotation that follows; `capture.json` beside it
says when, from which camera and with what caveats the sample was taken.
"""

from __future__ import annotations

import json
import logging
import os
import re
import shutil
import time
from pathlib import Path

import numpy as np
import tifffile
from PIL import Image

from .cell_frame import CellFrame
from .geometry import pose_from_matrix

log = logging.getLogger("zed_bridge")

OBSERVATION_START = "observation_start"
_SAMPLE = re.compile(r"sample_(\d{6})")


def pose_json(m: np.ndarray) -> dict:
    (x, y, z), (roll, pitch, yaw) = pose_from_matrix(m)
    return {
        "position_in_meters": {"x": x, "y": y, "z": z},
        "rotation_euler_xyz_in_radians": {"roll": roll, "pitch": pitch, "yaw": yaw},
    }


def _write_json(path: Path, value) -> None:
    path.write_text(json.dumps(value, indent=4) + "\n")


def write_observation(directory: Path, frame: CellFrame) -> None:
    """One observation directory from `frame`."""
    h, w = frame.image.depth.shape
    directory.mkdir(parents=True, exist_ok=True)
    k = frame.intrinsics
    _write_json(
        directory / "camera_intrinsics.json",
        {
            "image_resolution": {"width": w, "height": h},
            "focal_lengths_in_pixels": {"fx": k.fx, "fy": k.fy},
            "principal_point_in_pixels": {"cx": k.cx, "cy": k.cy},
        },
    )
    _write_json(directory / "camera_pose_in_world.json", pose_json(frame.world_from_camera))
    for k_arm, arm in enumerate(("left", "right")):
        _write_json(directory / f"arm_{arm}_pose_in_world.json", pose_json(frame.world_from_arm_base[k_arm]))
        _write_json(directory / f"arm_{arm}_tcp_pose_in_world.json", pose_json(frame.world_from_tcp[k_arm]))
        q = frame.arm_joints[k_arm]
        if q is not None:
            _write_json(directory / f"arm_{arm}_joints.json", {"values": [float(v) for v in q]})
    Image.fromarray(np.ascontiguousarray(frame.image.rgb, dtype=np.uint8)).save(directory / "image_left.png")
    tifffile.imwrite(directory / "depth_map.tiff", np.ascontiguousarray(frame.image.depth, dtype=np.float32))


def next_sample_index(root: Path) -> int:
    """One past the highest `sample_NNNNNN` under `root`, so a second session adds to
    the first instead of overwriting it."""
    found = [int(m.group(1)) for p in root.iterdir() if (m := _SAMPLE.fullmatch(p.name))] if root.is_dir() else []
    return max(found, default=-1) + 1


def write_sample(root: Path, frame: CellFrame, index: int | None = None) -> Path:
    """Writes `frame` as the next sample under `root` and returns its directory. The
    sample appears whole or not at all: it is written beside and renamed into place."""
    root.mkdir(parents=True, exist_ok=True)
    index = next_sample_index(root) if index is None else index
    final = root / f"sample_{index:06d}"
    if final.exists():
        raise FileExistsError(f"{final} exists: not overwriting a recorded sample")
    partial = root / f".{final.name}.partial"
    shutil.rmtree(partial, ignore_errors=True)
    write_observation(partial / OBSERVATION_START, frame)
    _write_json(
        partial / "capture.json",
        {
            "capture_unix_ns": int(frame.image.capture_unix_ns),
            "source": frame.image.source,
            "depth_source": frame.image.depth_source.name.lower(),
            "notes": frame.notes,
        },
    )
    os.rename(partial, final)
    return final


class MissingArmState(RuntimeError):
    pass


def record(source, assembler, out: Path, count: int, interval_s: float = 1.0, require_arms: bool = True, prompt=None) -> list[Path]:
    """Takes `count` captures from `source`, `interval_s` apart (or each when `prompt()`
    returns), and writes each as a sample. With `require_arms`, a capture without
    both arms' states is refused: a TCP pose of identity in a training sample would
    crop it wrongly (the crop's top is the holding gripper)."""
    written = []
    for n in range(count):
        if prompt is not None:
            prompt(n)
        elif n and interval_s > 0:
            time.sleep(interval_s)
        frame = assembler.assemble(source.grab())
        missing = [arm for arm, q in zip(("left", "right"), frame.arm_joints) if q is None]
        if require_arms and missing:
            raise MissingArmState(
                f"no state from the {' and '.join(missing)} arm's torque loop ({assembler.config.cell_name}/arm/<arm>/state): "
                "start the cell's torque loops, or pass --without-arms to record identity TCP poses"
            )
        path = write_sample(out, frame)
        written.append(path)
        log.info("recorded %s (%s)%s", path, frame.image.source, f": {'; '.join(frame.notes)}" if frame.notes else "")
    return written
