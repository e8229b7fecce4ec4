"""The Rust `cell_contract` messages this bridge writes and reads, as ctypes
structures with the same `#[repr(C)]` layout (field order, sizes, alignment and
padding; ctypes lays out a Structure exactly as a C compiler does, which is what
`#[repr(C)]` means).

iceoryx2 only connects ports whose type details agree: type name, size and
alignment of the payload and of the user header (`MessageTypeDetails::is_compatible_to`
in iceoryx2 0.10). The Rust side names its types with `core::any::type_name`
(`#[derive(ZeroCopySend)]` without a `#[type_name]` attribute), i.e. the full Rust
path such as `cell_contract::frame::FrameHeader`. The Python binding takes a type's
name from a `type_name()` classmethod when the class has one
(`iceoryx2.type_name.get_type_name`), so every structure here returns the Rust path.
A slice payload `[u8]` is named by its element, `u8`, which the binding derives from
`ctypes.c_uint8` by itself.

Change a layout in `shared/cell_contract`, bump CONTRACT_VERSION there and here;
`tests/tests/python_frame_publisher.rs` compares every offset with Rust's `offset_of!`.
"""

from __future__ import annotations

import ctypes
import enum
from dataclasses import dataclass

#: `cell_contract::CONTRACT_VERSION`.
CONTRACT_VERSION = 7
#: `cell_contract::CONTRACT_VERSION_ATTRIBUTE`: every cell service carries it.
CONTRACT_VERSION_ATTRIBUTE = "cell.contract_version"
#: `cell_contract::FRAME_PAYLOAD_ALIGNMENT`: the frame service's payload alignment and
#: the granularity of the depth block's offset, so depth reads as `&[f32]` in place.
FRAME_PAYLOAD_ALIGNMENT = 64

CAMERA_FRAME = "camera/frame"
HEALTH = "health"


class PixelFormat(enum.IntEnum):
    RGB8 = 1


class DepthSource(enum.IntEnum):
    MEASURED = 1
    SYNTHETIC_PLANE_THROUGH_GRASP = 2
    SYNTHETIC_PLANE_FIXED = 3


class HealthEvent(enum.IntEnum):
    HEARTBEAT = 1
    STARTED = 2
    WARNING = 3
    ERROR = 4
    STOPPING = 5


class _Named(ctypes.Structure):
    """A structure that tells iceoryx2 its Rust type name."""

    _rust_name = ""

    @classmethod
    def type_name(cls) -> str:
        return cls._rust_name


class MessageHeader(_Named):
    _rust_name = "cell_contract::header::MessageHeader"
    _fields_ = [
        ("contract_version", ctypes.c_uint32),
        ("_reserved", ctypes.c_uint32),
        ("sequence", ctypes.c_uint64),
        ("stamp_monotonic_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def new(sequence: int, stamp_monotonic_ns: int) -> "MessageHeader":
        return MessageHeader(CONTRACT_VERSION, 0, sequence, stamp_monotonic_ns)


_fixed_strings: dict[int, type] = {}


def fixed_string(n: int) -> type:
    """`FixedString<N>`: a u32 length and N inline UTF-8 bytes (one class per N, so
    ctypes sees the same type wherever the same N is used)."""
    if n not in _fixed_strings:

        class FixedString(_Named):
            _rust_name = f"cell_contract::fixed_string::FixedString<{n}>"
            _fields_ = [("len", ctypes.c_uint32), ("bytes", ctypes.c_uint8 * n)]

            def set(self, text: str) -> None:
                # Cut at a character boundary, as the Rust side does, rather than reject:
                # these carry names and details, never data a decision depends on.
                data = text.encode("utf-8")[:n]
                while data:
                    try:
                        data.decode("utf-8")
                        break
                    except UnicodeDecodeError:
                        data = data[:-1]
                ctypes.memset(ctypes.addressof(self.bytes), 0, n)
                ctypes.memmove(ctypes.addressof(self.bytes), data, len(data))
                self.len = len(data)

            def get(self) -> str:
                raw = bytes(self.bytes[: min(self.len, n)])
                return raw.decode("utf-8", errors="ignore")

        FixedString.__name__ = f"FixedString{n}"
        FixedString.__qualname__ = FixedString.__name__
        _fixed_strings[n] = FixedString
    return _fixed_strings[n]


FixedString32 = fixed_string(32)
FixedString64 = fixed_string(64)
FixedString128 = fixed_string(128)

IDENTITY = (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)


class Transform(_Named):
    """4x4 homogeneous matrix, column-major: `numpy.array(t.column_major).reshape(4, 4).T`."""

    _rust_name = "cell_contract::geometry::Transform"
    _fields_ = [("column_major", ctypes.c_double * 16)]

    def set(self, column_major) -> None:
        values = [float(v) for v in column_major]
        if len(values) != 16:
            raise ValueError(f"a transform has 16 values, got {len(values)}")
        self.column_major[:] = values

    def get(self) -> tuple[float, ...]:
        return tuple(self.column_major)


class CameraIntrinsics(_Named):
    _rust_name = "cell_contract::geometry::CameraIntrinsics"
    _fields_ = [
        ("fx", ctypes.c_double),
        ("fy", ctypes.c_double),
        ("cx", ctypes.c_double),
        ("cy", ctypes.c_double),
    ]


class FrameHeader(_Named):
    """The iceoryx2 user header of `<cell>/camera/frame`."""

    _rust_name = "cell_contract::frame::FrameHeader"
    _fields_ = [
        ("header", MessageHeader),
        ("capture_unix_ns", ctypes.c_uint64),
        ("width", ctypes.c_uint32),
        ("height", ctypes.c_uint32),
        ("pixel_format", ctypes.c_uint32),
        ("depth_source", ctypes.c_uint32),
        ("rgb_offset", ctypes.c_uint64),
        ("rgb_len", ctypes.c_uint64),
        ("depth_offset", ctypes.c_uint64),
        ("depth_len", ctypes.c_uint64),
        ("intrinsics", CameraIntrinsics),
        ("world_from_camera", Transform),
        ("world_from_arm_base", Transform * 2),
        ("world_from_tcp", Transform * 2),
        ("source", FixedString64),
    ]


class HealthMessage(_Named):
    """The payload of `<cell>/health` (no user header)."""

    _rust_name = "cell_contract::health::HealthMessage"
    _fields_ = [
        ("header", MessageHeader),
        ("process", FixedString32),
        ("pid", ctypes.c_uint32),
        ("event", ctypes.c_uint32),
        ("uptime_ms", ctypes.c_uint64),
        ("published", ctypes.c_uint64),
        ("received", ctypes.c_uint64),
        ("rejected", ctypes.c_uint64),
        ("sequence_gaps", ctypes.c_uint64),
        ("skipped", ctypes.c_uint64),
        ("last_sequence", ctypes.c_uint64),
        ("detail", FixedString128),
    ]


class LoopTiming(_Named):
    _rust_name = "cell_contract::arm::LoopTiming"
    _fields_ = [
        ("rate_hz", ctypes.c_double),
        ("lateness_p99_ns", ctypes.c_uint64),
        ("lateness_max_ns", ctypes.c_uint64),
        ("compute_p999_ns", ctypes.c_uint64),
        ("compute_max_ns", ctypes.c_uint64),
        ("missed_deadlines", ctypes.c_uint64),
    ]


class ArmState(_Named):
    """The payload of `<cell>/arm/<arm>/state` (1 kHz, from the torque loops)."""

    _rust_name = "cell_contract::arm::ArmState"
    _fields_ = [
        ("header", MessageHeader),
        ("tick", ctypes.c_uint64),
        ("q", ctypes.c_double * 7),
        ("dq", ctypes.c_double * 7),
        ("q_desired", ctypes.c_double * 7),
        ("tau_measured", ctypes.c_double * 7),
        ("tau_commanded", ctypes.c_double * 7),
        ("tau_external", ctypes.c_double * 7),
        ("force_tcp_n", ctypes.c_double * 3),
        ("robot_tick", ctypes.c_uint64),
        ("base_from_tcp", Transform),
        ("gripper_width_m", ctypes.c_double),
        ("gripper_grasped", ctypes.c_uint32),
        ("mode", ctypes.c_uint32),
        ("trajectory_id", ctypes.c_uint64),
        ("completed_trajectory_id", ctypes.c_uint64),
        ("fault_flags", ctypes.c_uint32),
        ("realtime_flags", ctypes.c_uint32),
        ("commanders", ctypes.c_uint32),
        ("_pad2", ctypes.c_uint32),
        ("timing", LoopTiming),
    ]


@dataclass(frozen=True)
class FrameLayout:
    """Where RGB and depth lie in the frame payload (`cell_contract::FrameLayout`)."""

    width: int
    height: int

    @property
    def pixels(self) -> int:
        return self.width * self.height

    @property
    def rgb_offset(self) -> int:
        return 0

    @property
    def rgb_len(self) -> int:
        return self.pixels * 3

    @property
    def depth_offset(self) -> int:
        a = FRAME_PAYLOAD_ALIGNMENT
        return (self.rgb_len + a - 1) // a * a

    @property
    def depth_len(self) -> int:
        return self.pixels * 4

    @property
    def payload_len(self) -> int:
        return self.depth_offset + self.depth_len


@dataclass(frozen=True)
class ServiceQos:
    """`cell_contract::qos::ServiceQos`: a port that asks for more than the service
    was created with fails to open, so these must be the Rust numbers."""

    max_publishers: int
    max_subscribers: int
    max_nodes: int
    subscriber_buffer: int
    subscriber_max_borrowed: int
    history: int
    publisher_max_loans: int
    safe_overflow: bool

    @staticmethod
    def frame(max_subscribers: int, subscriber_buffer: int) -> "ServiceQos":
        return ServiceQos(1, max_subscribers, max_subscribers + 2, subscriber_buffer, 1, 0, 1, True)

    @staticmethod
    def health(max_publishers: int, max_subscribers: int, buffer: int) -> "ServiceQos":
        return ServiceQos(max_publishers, max_subscribers, max_publishers + max_subscribers, buffer, 2, 0, 2, True)

    @staticmethod
    def arm_state() -> "ServiceQos":
        return ServiceQos(1, 8, 10, 128, 2, 1, 2, True)

    def samples_per_publisher(self) -> int:
        return self.max_subscribers * (self.subscriber_buffer + self.subscriber_max_borrowed) + self.history + self.publisher_max_loans

    def shared_memory_bytes(self, payload_bytes: int) -> int:
        return self.max_publishers * self.samples_per_publisher() * payload_bytes


#: `cell_ipc::CellNode::event_service`'s limits (the event service beside each topic).
EVENT_MAX_NOTIFIERS = 16
EVENT_MAX_LISTENERS = 8


def frame_header(layout: FrameLayout, sequence: int, stamp_monotonic_ns: int) -> FrameHeader:
    """`FrameHeader::for_layout`: offsets filled in, poses identity, intrinsics zero."""
    h = FrameHeader()
    h.header = MessageHeader.new(sequence, stamp_monotonic_ns)
    h.width, h.height = layout.width, layout.height
    h.pixel_format = PixelFormat.RGB8
    h.depth_source = DepthSource.MEASURED
    h.rgb_offset, h.rgb_len = layout.rgb_offset, layout.rgb_len
    h.depth_offset, h.depth_len = layout.depth_offset, layout.depth_len
    h.world_from_camera.set(IDENTITY)
    for t in (*h.world_from_arm_base, *h.world_from_tcp):
        t.set(IDENTITY)
    return h


def layout_report() -> dict:
    """Sizes, alignments, offsets and type names of every mirrored structure, for
    the Rust test to compare with `size_of`, `align_of` and `offset_of!`."""

    def describe(cls) -> dict:
        return {
            "type_name": cls.type_name(),
            "size": ctypes.sizeof(cls),
            "align": ctypes.alignment(cls),
            "offsets": {name: getattr(cls, name).offset for name, _ in cls._fields_},
        }

    layout = FrameLayout(2208, 1242)
    return {
        "contract_version": CONTRACT_VERSION,
        "contract_version_attribute": CONTRACT_VERSION_ATTRIBUTE,
        "frame_payload_alignment": FRAME_PAYLOAD_ALIGNMENT,
        "structs": {
            cls.__name__: describe(cls)
            for cls in (MessageHeader, FixedString32, FixedString64, FixedString128, Transform, CameraIntrinsics, FrameHeader, HealthMessage, LoopTiming, ArmState)
        },
        "zed_2k_layout": {
            "rgb_offset": layout.rgb_offset,
            "rgb_len": layout.rgb_len,
            "depth_offset": layout.depth_offset,
            "depth_len": layout.depth_len,
            "payload_len": layout.payload_len,
        },
    }
