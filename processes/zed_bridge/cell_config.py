"""What the bridge needs from the cell description (`rt_config/cell.toml`).

The Rust loader (`cell_config`) is the one that validates the whole file; a file it
accepts is assumed here, so only the keys the bridge uses are read, with a clear
error when one is missing or of the wrong kind.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .frame_contract import ServiceQos
from .geometry import matrix_from_pose

#: The shipped description, used when neither `--config` nor the supervisor names one
#: (`cell up` without `--config` runs its embedded copy of this file).
DEFAULT_CONFIG = Path(__file__).resolve().parents[2] / "rt_config" / "cell.toml"

ARMS = ("left", "right")


class ConfigError(ValueError):
    pass


@dataclass(frozen=True)
class Intrinsics:
    fx: float
    fy: float
    cx: float
    cy: float


@dataclass(frozen=True)
class BridgeConfig:
    path: Path
    cell_name: str
    width: int
    height: int
    rate_hz: float
    intrinsics: Intrinsics
    #: 4x4, the left camera in the world (camera Z forward, X right, Y down).
    world_from_camera: np.ndarray
    #: 4x4 per arm, `left` then `right` (the contract's ArmId order).
    world_from_arm_base: tuple[np.ndarray, np.ndarray]
    frame_qos: ServiceQos
    health_qos: ServiceQos
    heartbeat_period_s: float


def _get(doc: dict, key: str, path: Path):
    node = doc
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise ConfigError(f"{path}: missing key `{key}`")
        node = node[part]
    return node


def _number(doc: dict, key: str, path: Path) -> float:
    v = _get(doc, key, path)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ConfigError(f"{path}: {key} = {v!r}: expected a finite number")
    return float(v)


def _int(doc: dict, key: str, path: Path) -> int:
    v = _get(doc, key, path)
    if isinstance(v, bool) or not isinstance(v, int) or v <= 0:
        raise ConfigError(f"{path}: {key} = {v!r}: expected a positive integer")
    return v


def _triple(doc: dict, key: str, path: Path) -> list[float]:
    v = _get(doc, key, path)
    if not (isinstance(v, list) and len(v) == 3 and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v)):
        raise ConfigError(f"{path}: {key} = {v!r}: expected [x, y, z] of finite numbers")
    return [float(x) for x in v]


def _pose(doc: dict, key: str, path: Path) -> np.ndarray:
    return matrix_from_pose(_triple(doc, f"{key}.position", path), _triple(doc, f"{key}.euler_xyz", path))


def load(path: Path | None = None, cell_name: str | None = None) -> BridgeConfig:
    path = Path(path) if path is not None else DEFAULT_CONFIG
    try:
        doc = tomllib.loads(path.read_text())
    except OSError as e:
        raise ConfigError(f"{path}: cannot read the cell description: {e.strerror}") from e
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: not valid TOML: {e}") from e
    name = cell_name or _get(doc, "cell.name", path)
    return BridgeConfig(
        path=path,
        cell_name=name,
        width=_int(doc, "camera.width", path),
        height=_int(doc, "camera.height", path),
        rate_hz=_number(doc, "camera.rate_hz", path),
        intrinsics=Intrinsics(*(_number(doc, f"camera.intrinsics.{k}", path) for k in ("fx", "fy", "cx", "cy"))),
        world_from_camera=_pose(doc, "camera.pose_in_world", path),
        world_from_arm_base=tuple(_pose(doc, f"arms.{arm}.base", path) for arm in ARMS),
        frame_qos=ServiceQos.frame(_int(doc, "qos.frame.max_subscribers", path), _int(doc, "qos.frame.subscriber_buffer", path)),
        health_qos=ServiceQos.health(
            _int(doc, "qos.health.max_publishers", path),
            _int(doc, "qos.health.max_subscribers", path),
            _int(doc, "qos.health.subscriber_buffer", path),
        ),
        heartbeat_period_s=_int(doc, "supervisor.heartbeat_period_ms", path) / 1000.0,
    )
