"""Publishes camera frames on `<cell>/camera/frame` as `cell-camera` does: the RGB8
image and the f32 depth written in place into a loaned shared-memory sample (a
`[u8]` slice, 64-byte aligned), the `FrameHeader` as its iceoryx2 user header, then
an event on the same-named event service so consumers sleeping on it wake up. It
also sends the process's heartbeats on `<cell>/health`, which the supervisor needs
to keep it running, and systemd's READY/WATCHDOG when run as a unit."""

from __future__ import annotations

import ctypes
import logging
import os
import signal
import socket
import threading
import time
from dataclasses import dataclass, replace

import iceoryx2 as iox
import numpy as np

from . import ipc
from .arm_states import ArmStateTracker
from .cell_config import BridgeConfig
from .cell_frame import CellFrame, FrameAssembler
from .frame_contract import (
    CAMERA_FRAME,
    FRAME_PAYLOAD_ALIGNMENT,
    HEALTH,
    FrameHeader,
    FrameLayout,
    HealthEvent,
    HealthMessage,
    MessageHeader,
    ServiceQos,
    frame_header,
)
from .geometry import column_major

log = logging.getLogger("zed_bridge")

SHM_DIR = "/dev/shm"
#: Running torque loops publish at 1 kHz: this is ample for their states to arrive
#: before the first frame, which then carries the TCPs instead of identity.
ARM_STATE_SETTLE_S = 0.3


def monotonic_ns() -> int:
    # CLOCK_MONOTONIC is what every stamp of the cell is in (`cell_contract::clock`).
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC)


def check_shared_memory(required_bytes: int, what: str, directory: str = SHM_DIR) -> None:
    st = os.statvfs(directory)
    free = st.f_bavail * st.f_frsize
    if free < required_bytes:
        raise ipc.IpcError(
            f"{directory} has {free // 1_000_000} MB free but the cell's services need about "
            f"{-(-required_bytes // 1_000_000)} MB ({what}); enlarge it (e.g. `mount -o remount,size=1G {directory}`) "
            "or lower qos.* in rt_config"
        )


def fill_header(header: FrameHeader, frame: CellFrame) -> None:
    k = frame.intrinsics
    header.capture_unix_ns = frame.image.capture_unix_ns
    header.depth_source = int(frame.image.depth_source)
    header.intrinsics.fx, header.intrinsics.fy, header.intrinsics.cx, header.intrinsics.cy = k.fx, k.fy, k.cx, k.cy
    header.world_from_camera.set(column_major(frame.world_from_camera))
    for k_arm in range(2):
        header.world_from_arm_base[k_arm].set(column_major(frame.world_from_arm_base[k_arm]))
        header.world_from_tcp[k_arm].set(column_major(frame.world_from_tcp[k_arm]))
    header.source.set(frame.image.source)


class FramePublisher:
    def __init__(self, node: iox.Node, cell: str, qos: ServiceQos, layout: FrameLayout):
        self.layout = layout
        self.service = ipc.pubsub_service(
            node, cell, CAMERA_FRAME, iox.Slice[ctypes.c_uint8], qos, user_header=FrameHeader, payload_alignment=FRAME_PAYLOAD_ALIGNMENT
        )
        try:
            self.publisher = (
                self.service.publisher_builder()
                .initial_max_slice_len(layout.payload_len)
                .allocation_strategy(iox.AllocationStrategy.Static)
                .max_loaned_samples(qos.publisher_max_loans)
                .create()
            )
        except Exception as e:
            # max_publishers is 1: a camera (cell-camera or another bridge) already runs.
            raise ipc.IpcError(f"service {cell}/{CAMERA_FRAME}: cannot create the publisher (is another camera process running for this cell?): {e!r}") from e
        self.notifier = ipc.notifier(node, cell, CAMERA_FRAME)

    def publish(self, frame: CellFrame, sequence: int) -> None:
        layout = self.layout
        rgb = np.ascontiguousarray(frame.image.rgb, dtype=np.uint8).reshape(-1)
        depth = np.ascontiguousarray(frame.image.depth, dtype=np.float32).reshape(-1)
        if rgb.size != layout.rgb_len or depth.size * 4 != layout.depth_len:
            raise ValueError(f"frame of {rgb.size} RGB bytes and {depth.size} depth values does not fit {layout.width}x{layout.height}")
        sample = self.publisher.loan_slice_uninit(layout.payload_len)
        payload = np.frombuffer((ctypes.c_uint8 * layout.payload_len).from_address(sample.payload_ptr), dtype=np.uint8)
        payload[layout.rgb_offset : layout.rgb_offset + layout.rgb_len] = rgb
        # The gap before the aligned depth block is written too: every byte of a sent
        # sample is defined, whatever an earlier sample left there.
        payload[layout.rgb_len : layout.depth_offset] = 0
        payload[layout.depth_offset : layout.depth_offset + layout.depth_len].view(np.float32)[:] = depth
        header = frame_header(layout, sequence, monotonic_ns())
        fill_header(header, frame)
        header.header = MessageHeader.new(sequence, monotonic_ns())
        ctypes.memmove(sample.user_header_ptr, ctypes.addressof(header), ctypes.sizeof(FrameHeader))
        sample.assume_init().send()
        try:
            self.notifier.notify()
        except Exception as e:
            log.warning("frame notification failed: %r", e)

    def close(self) -> None:
        self.notifier.delete()
        self.publisher.delete()


@dataclass
class Counters:
    published: int = 0
    received: int = 0
    rejected: int = 0
    sequence_gaps: int = 0
    skipped: int = 0
    last_sequence: int = 0


class HealthReporter:
    """`cell_ipc::HealthReporter`: the supervisor takes a heartbeat as this process's
    only when its pid is the child's it started, so every wrapper in front of the
    interpreter must `exec` (cell-zed-bridge and training/run do)."""

    def __init__(self, node: iox.Node, cell: str, qos: ServiceQos, process: str):
        service = ipc.pubsub_service(node, cell, HEALTH, HealthMessage, qos)
        self.publisher = service.publisher_builder().max_loaned_samples(qos.publisher_max_loans).create()
        self.process = process
        self.pid = os.getpid()
        self.started_ns = monotonic_ns()
        self.sequence = 0
        # The heartbeat thread and the main thread (start, last words) both send.
        self._lock = threading.Lock()

    def send(self, event: HealthEvent, counters: Counters, detail: str = "") -> None:
        with self._lock:
            self._send(event, counters, detail)

    def _send(self, event: HealthEvent, counters: Counters, detail: str) -> None:
        now = monotonic_ns()
        m = HealthMessage()
        m.header = MessageHeader.new(self.sequence, now)
        m.process.set(self.process)
        m.pid = self.pid
        m.event = int(event)
        m.uptime_ms = (now - self.started_ns) // 1_000_000
        m.published, m.received, m.rejected = counters.published, counters.received, counters.rejected
        m.sequence_gaps, m.skipped, m.last_sequence = counters.sequence_gaps, counters.skipped, counters.last_sequence
        m.detail.set(detail)
        self.sequence += 1
        self.publisher.send_copy(m)

    def last_words(self, counters: Counters, reason: str) -> None:
        """The reason this process exits, kept by the supervisor; then a second's wait,
        because the sample lives in this process's segment and exit unmaps it."""
        try:
            self.send(HealthEvent.ERROR, counters, reason)
            time.sleep(1.0)
        except Exception:
            pass

    def close(self) -> None:
        self.publisher.delete()


def sd_notify(state: str) -> None:
    """systemd's notify protocol (`Type=notify`, `WatchdogSec=`); a no-op outside systemd."""
    address = os.environ.get("NOTIFY_SOCKET")
    if not address:
        return
    if address.startswith("@"):
        address = "\0" + address[1:]
    try:
        with socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM) as s:
            s.sendto(state.encode(), address)
    except OSError:
        pass


class Heartbeats:
    """Heartbeats from their own thread, as the inference process sends them, so a
    long camera call (the SDK's open loads the depth network for seconds) is not
    taken for a hang. Before each blocking step the main thread grants a time; once
    it has run out the beats stop and the supervisor restarts the process as hung
    (a grab that never returns)."""

    def __init__(self, health: HealthReporter, counters: Counters, period_s: float):
        self.health, self.counters, self.period_s = health, counters, period_s
        self._alive_until = 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="heartbeats", daemon=True)

    def grant(self, seconds: float) -> None:
        self._alive_until = time.monotonic() + seconds

    def start(self) -> None:
        self._thread.start()

    def _run(self) -> None:
        # The first beat waits one period: if the camera call that follows holds the
        # GIL, nothing is sent before it returns and the supervisor's start-up
        # allowance (5 x heartbeat timeout) applies instead of the heartbeat timeout.
        while not self._stop.wait(self.period_s):
            if time.monotonic() < self._alive_until:
                try:
                    self.health.send(HealthEvent.HEARTBEAT, self.counters)
                except Exception as e:
                    log.warning("heartbeat not sent: %r", e)
                sd_notify("WATCHDOG=1")

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()


#: Seconds the camera may take to open: the first NEURAL run of an SDK optimises the
#: depth network for the GPU, which takes minutes (docs/zed2i.md says to do it once
#: beforehand).
OPEN_ALLOWANCE_S = 600.0
#: Beyond the frame period, how long one grab and publish may take before the
#: process counts as hung (a ZED grab gives up after 2 s by itself).
FRAME_ALLOWANCE_S = 5.0


class _StopFlag:
    def __init__(self):
        self.stop = False
        self.signal = None

    def __call__(self, signum, _frame):
        self.stop = True
        self.signal = signum


def run_bridge(
    config: BridgeConfig,
    open_source,
    *,
    rate_hz: float | None = None,
    process_name: str = "zed_bridge",
    arm_states: bool = True,
    intrinsics_from: str = "config",
    max_frames: int | None = None,
) -> int:
    """Publishes frames from the source `open_source()` returns at `rate_hz` (default
    camera.rate_hz) until SIGINT/SIGTERM or `max_frames`; returns the number
    published. The camera is opened once the health publisher is up, so a camera that
    cannot be opened or fails later ends the process with the reason sent to the
    supervisor (`cell status` shows it), which restarts the process."""
    rate = rate_hz if rate_hz is not None else config.rate_hz
    if not 0 < rate <= 120:
        raise ValueError(f"--rate-hz {rate}: expected 0 < rate <= 120")
    cell = config.cell_name
    layout = FrameLayout(config.width, config.height)
    node = ipc.create_node(cell, process_name)
    health = HealthReporter(node, cell, config.health_qos, process_name)
    counters = Counters()
    stop = _StopFlag()
    previous = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    frames = tracker = source = None
    beats = Heartbeats(health, replace(counters), config.heartbeat_period_s)
    try:
        qos = config.frame_qos
        check_shared_memory(
            qos.shared_memory_bytes(layout.payload_len), f"camera frames: {qos.samples_per_publisher()} samples of {layout.payload_len} bytes"
        )
        beats.grant(OPEN_ALLOWANCE_S)
        beats.start()
        source = open_source()
        health.send(HealthEvent.STARTED, counters)
        frames = FramePublisher(node, cell, qos, layout)
        if arm_states:
            tracker = ArmStateTracker(node, cell)
            for e in tracker.errors:
                log.warning("%s: TCP poses and joints stay unknown", e)
            tracker.wait_for_states(ARM_STATE_SETTLE_S)
        assembler = FrameAssembler(config, tracker, intrinsics_from)
        log.info("publishing %s/%s at %.1f Hz, %dx%d, from %s", cell, CAMERA_FRAME, rate, layout.width, layout.height, type(source).__name__)
        period = 1.0 / rate
        next_frame = time.monotonic()
        while not stop.stop and (max_frames is None or counters.published < max_frames):
            beats.grant(period + FRAME_ALLOWANCE_S)
            now = time.monotonic()
            if now >= next_frame:
                frame = assembler.assemble(source.grab())
                try:
                    frames.publish(frame, counters.published)
                except Exception as e:
                    # A lost frame is not worth a restart (as in cell-camera); a camera
                    # failure (grab, assemble) is, and propagates.
                    log.warning("frame %d not published: %r", counters.published, e)
                else:
                    if counters.published == 0:
                        sd_notify("READY=1")
                    counters.last_sequence = counters.published
                    counters.published += 1
                    # A copy: the heartbeat thread must never see half an update.
                    beats.counters = replace(counters)
                next_frame += period
                if next_frame < now:
                    next_frame = now + period  # behind (a slow grab): skip, do not burst
            wait = next_frame - time.monotonic()
            if wait > 0:
                # Short sleeps: a signal only sets a flag, and the loop should see it soon.
                time.sleep(min(wait, 0.1))
        sd_notify("STOPPING=1")
        log.info("bridge stopping after %d frames%s", counters.published, f" (signal {stop.signal})" if stop.signal else "")
        return counters.published
    except BaseException as e:
        beats.stop()
        health.last_words(counters, str(e)[:128])
        raise
    finally:
        beats.stop()
        for s, h in previous.items():
            signal.signal(s, h)
        for port in (frames, tracker, health, source):
            if port is not None:
                port.close()
