"""Where both arms' TCPs are at a capture: the newest `<cell>/arm/<arm>/state` of
each torque loop (1 kHz), as the Rust camera reads it. The frame header needs them
(the inference process crops the image 5 cm above the holding gripper) and so does
a recorded sample (`arm_*_tcp_pose_in_world.json`, `arm_*_joints.json`)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from . import ipc
from .frame_contract import CONTRACT_VERSION, ArmState, ServiceQos
from .geometry import from_column_major

ARMS = ("left", "right")
#: A state older than this is not where the arm is now (its torque loop stopped).
MAX_AGE_S = 0.5
#: Only the newest state matters; a short queue keeps each drain cheap.
SUBSCRIBER_BUFFER = 2


@dataclass(frozen=True)
class ArmSnapshot:
    base_from_tcp: np.ndarray
    q: list[float]
    stamp_monotonic_ns: int


def _valid(s: ArmState) -> bool:
    values = [*s.q, *s.base_from_tcp.column_major]
    return s.header.contract_version == CONTRACT_VERSION and all(math.isfinite(v) for v in values)


class ArmStateTracker:
    def __init__(self, node, cell: str):
        self._subscribers = []
        self.errors: list[str] = []
        for arm in ARMS:
            try:
                service = ipc.pubsub_service(node, cell, f"arm/{arm}/state", ArmState, ServiceQos.arm_state())
                self._subscribers.append(service.subscriber_builder().buffer_size(SUBSCRIBER_BUFFER).create())
            except Exception as e:
                # The frames are still worth publishing; the note in the log says why
                # the TCPs are identity.
                self._subscribers.append(None)
                self.errors.append(f"arm/{arm}/state: {e}")
        self._latest: list[ArmSnapshot | None] = [None, None]
        self.rejected = 0

    def poll(self) -> None:
        for k, sub in enumerate(self._subscribers):
            if sub is None:
                continue
            while True:
                sample = sub.receive()
                if sample is None:
                    break
                state = ipc.copy_payload(sample, ArmState)
                sample.delete()
                if _valid(state):
                    self._latest[k] = ArmSnapshot(from_column_major(state.base_from_tcp.column_major), list(state.q), state.header.stamp_monotonic_ns)
                else:
                    self.rejected += 1

    def snapshot(self, now_monotonic_ns: int | None = None) -> list[ArmSnapshot | None]:
        """The newest fresh state per arm (`None`: no torque loop is publishing)."""
        self.poll()
        now = now_monotonic_ns if now_monotonic_ns is not None else time.clock_gettime_ns(time.CLOCK_MONOTONIC)
        return [s if s is not None and now - s.stamp_monotonic_ns <= MAX_AGE_S * 1e9 else None for s in self._latest]

    def wait_for_states(self, timeout_s: float) -> None:
        """Returns once both arms have a fresh state, or after `timeout_s`."""
        deadline = time.monotonic() + timeout_s
        while None in self.snapshot() and time.monotonic() < deadline:
            time.sleep(0.01)

    def close(self) -> None:
        for sub in self._subscribers:
            if sub is not None:
                sub.delete()
        self._subscribers = [None, None]
