"""The ZED2i bridge's Python side (processes/zed_bridge): recorded samples read back
as written, and the camera's absence is a clear error. Its frames against the Rust
contract: tests/tests/python_frame_publisher.rs."""

import json
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest
import tifffile
from PIL import Image

REPO = Path(__file__).resolve().parents[2]
sys.path.append(str(REPO / "processes"))

from zed_bridge import __main__ as cli  # noqa: E402
from zed_bridge import cell_config, zed_source  # noqa: E402
from zed_bridge.arm_states import ArmSnapshot  # noqa: E402
from zed_bridge.cell_frame import FrameAssembler  # noqa: E402
from zed_bridge.frame_contract import FrameHeader, FrameLayout  # noqa: E402
from zed_bridge.geometry import matrix_from_pose, rotation_from_euler_xyz  # noqa: E402
from zed_bridge.recorder import MissingArmState, record, write_sample  # noqa: E402
from zed_bridge.source import SyntheticSource, synthetic_depth, synthetic_rgb  # noqa: E402

W, H = 40, 30
CAMERA_POSE = ([-1.25, 0.031, 0.95], [-1.95, 0.012, -1.57])
LEFT_BASE = ([0.0, 0.45, 0.0], [0.0, 0.0, -1.5708])
RIGHT_BASE = ([0.0, -0.45, 0.0], [0.0, 0.0, 1.5708])


@pytest.fixture
def config(tmp_path) -> cell_config.BridgeConfig:
    path = tmp_path / "cell.toml"
    path.write_text(
        f"""
[cell]
name = "zedtest"
[camera]
rate_hz = 15.0
width = {W}
height = {H}
[camera.intrinsics]
fx = 51.25
fy = 50.5
cx = 19.5
cy = 14.25
[camera.pose_in_world]
position = {CAMERA_POSE[0]}
euler_xyz = {CAMERA_POSE[1]}
[arms.left]
base.position = {LEFT_BASE[0]}
base.euler_xyz = {LEFT_BASE[1]}
[arms.right]
base.position = {RIGHT_BASE[0]}
base.euler_xyz = {RIGHT_BASE[1]}
[qos.frame]
max_subscribers = 3
subscriber_buffer = 2
[qos.health]
max_publishers = 16
max_subscribers = 4
subscriber_buffer = 64
[supervisor]
heartbeat_period_ms = 100
"""
    )
    return cell_config.load(path)


class FakeArms:
    """Stands in for the torque loops' arm/<arm>/state."""

    def __init__(self, snapshots):
        self.snapshots = snapshots

    def snapshot(self):
        return self.snapshots


def read_pose(path: Path) -> np.ndarray:
    d = json.loads(path.read_text())
    p, r = d["position_in_meters"], d["rotation_euler_xyz_in_radians"]
    return matrix_from_pose([p["x"], p["y"], p["z"]], [r["roll"], r["pitch"], r["yaw"]])


def test_the_shipped_config_is_read(config):
    shipped = cell_config.load()
    assert (shipped.width, shipped.height) == (2208, 1242)
    assert shipped.frame_qos.samples_per_publisher() == 4 * (2 + 1) + 1
    assert config.cell_name == "zedtest" and config.intrinsics.fx == 51.25
    assert cell_config.load(config.path, "other").cell_name == "other"


def test_frame_layout_and_header_match_the_contract():
    layout = FrameLayout(2208, 1242)
    assert layout.depth_offset % 64 == 0 and layout.depth_offset >= layout.rgb_len
    assert layout.payload_len == layout.depth_offset + 2208 * 1242 * 4
    assert FrameHeader.type_name() == "cell_contract::frame::FrameHeader"


def test_a_recorded_sample_reads_back_as_written(config, tmp_path):
    base_from_tcp = matrix_from_pose([0.3, -0.1, 0.5], [3.0, 0.1, -0.2])
    q_left = [0.1, -0.8, 0.0, -2.1, 0.0, 2.7, 0.8]
    arms = FakeArms([ArmSnapshot(base_from_tcp, q_left, 0), None])
    source = SyntheticSource(W, H, "synthetic:pytest")
    frame = FrameAssembler(config, arms).assemble(source.grab())
    out = tmp_path / "data"
    sample = write_sample(out, frame)
    assert sample.name == "sample_000000"
    assert [p.name for p in out.iterdir()] == ["sample_000000"], "no partial directory is left"
    o = sample / "observation_start"

    assert np.array_equal(np.asarray(Image.open(o / "image_left.png").convert("RGB")), synthetic_rgb(W, H, 0))
    depth = tifffile.imread(o / "depth_map.tiff")
    assert depth.dtype == np.float32 and depth.shape == (H, W)
    want = synthetic_depth(W, H, 0)
    assert np.array_equal(np.isnan(depth), np.isnan(want)) and np.isnan(depth).any()
    assert np.array_equal(depth[~np.isnan(want)], want[~np.isnan(want)])

    k = json.loads((o / "camera_intrinsics.json").read_text())
    assert k == {
        "image_resolution": {"width": W, "height": H},
        "focal_lengths_in_pixels": {"fx": 51.25, "fy": 50.5},
        "principal_point_in_pixels": {"cx": 19.5, "cy": 14.25},
    }
    assert np.allclose(read_pose(o / "camera_pose_in_world.json"), matrix_from_pose(*CAMERA_POSE), atol=1e-12)
    assert np.allclose(read_pose(o / "arm_left_pose_in_world.json"), matrix_from_pose(*LEFT_BASE), atol=1e-12)
    assert np.allclose(read_pose(o / "arm_right_pose_in_world.json"), matrix_from_pose(*RIGHT_BASE), atol=1e-12)
    assert np.allclose(read_pose(o / "arm_left_tcp_pose_in_world.json"), matrix_from_pose(*LEFT_BASE) @ base_from_tcp, atol=1e-12)
    assert np.allclose(read_pose(o / "arm_right_tcp_pose_in_world.json"), np.eye(4))
    assert json.loads((o / "arm_left_joints.json").read_text()) == {"values": q_left}
    assert not (o / "arm_right_joints.json").exists()
    capture = json.loads((sample / "capture.json").read_text())
    assert capture["source"] == "synthetic:pytest" and capture["depth_source"] == "measured"
    assert any("right TCP pose identity" in n for n in capture["notes"])

    # The next capture is the next sample, even in a later session.
    frame = FrameAssembler(config, arms).assemble(source.grab())
    assert write_sample(out, frame).name == "sample_000001"
    assert np.array_equal(np.asarray(Image.open(out / "sample_000001/observation_start/image_left.png")), synthetic_rgb(W, H, 1))


def test_the_rust_loader_takes_a_recorded_sample(config, tmp_path):
    cell = next((p for p in (REPO / "target/release/cell", REPO / "target/debug/cell") if p.is_file()), None)
    if cell is None:
        pytest.skip("no cell binary built (cargo build --bins); tests/python_frame_publisher.rs checks this too")
    assembler = FrameAssembler(config, None)
    record(SyntheticSource(W, H), assembler, tmp_path / "data", 1, interval_s=0, require_arms=False)
    result = subprocess.run([str(cell), "dataset", "check", str(tmp_path / "data"), "--json"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert (report["samples"], report["samples_ok"], report["problems"]) == (1, 1, [])


def test_recording_without_arm_states_is_refused(config, tmp_path):
    with pytest.raises(MissingArmState, match="left and right arm"):
        record(SyntheticSource(W, H), FrameAssembler(config, FakeArms([None, None])), tmp_path / "data", 1, interval_s=0)
    assert not (tmp_path / "data").exists() or not any((tmp_path / "data").iterdir())


def test_camera_images_of_another_size_are_refused(config):
    with pytest.raises(ValueError, match="64x48 images"):
        FrameAssembler(config, None).assemble(SyntheticSource(64, 48).grab())


def test_without_the_sdk_the_error_says_so(monkeypatch, config, caplog):
    # A None entry makes `import pyzed.sl` raise ImportError, as on a machine without it.
    monkeypatch.setitem(sys.modules, "pyzed", None)
    monkeypatch.setitem(sys.modules, "pyzed.sl", None)
    with pytest.raises(zed_source.ZedUnavailable) as e:
        zed_source.ZedSource()
    assert str(e.value) == "the Stereolabs SDK (pyzed) is not installed: see docs/zed2i.md"
    assert (REPO / "docs/zed2i.md").is_file()
    out = config.path.parent / "never"
    assert cli.main(["--config", str(config.path), "record", "--out", str(out), "--count", "1"]) == cli.EXIT_NO_CAMERA
    assert "the Stereolabs SDK (pyzed) is not installed: see docs/zed2i.md" in caplog.text
    assert not out.exists()


def fake_pyzed(open_result: str) -> types.ModuleType:
    """Just enough of `pyzed.sl` for ZedSource.__init__ to reach `Camera.open`."""
    import enum

    sl = types.ModuleType("pyzed.sl")

    class ERROR_CODE(enum.Enum):  # noqa: N801 - the SDK's name
        SUCCESS = 0
        CAMERA_NOT_DETECTED = 4

        def __str__(self):
            return self.name.replace("_", " ")

    class InitParameters:
        def set_from_serial_number(self, serial):
            self.serial = serial

    class Camera:
        def open(self, init):
            return ERROR_CODE[open_result]

    sl.ERROR_CODE = ERROR_CODE
    sl.InitParameters = InitParameters
    sl.Camera = Camera
    for name, members in {"RESOLUTION": ["HD2K"], "DEPTH_MODE": ["NEURAL"], "UNIT": ["METER"], "COORDINATE_SYSTEM": ["IMAGE"]}.items():
        setattr(sl, name, enum.Enum(name, members))
    package = types.ModuleType("pyzed")
    package.sl = sl
    return package


def test_with_the_sdk_but_no_camera_the_sdk_error_is_named(monkeypatch):
    package = fake_pyzed("CAMERA_NOT_DETECTED")
    monkeypatch.setitem(sys.modules, "pyzed", package)
    monkeypatch.setitem(sys.modules, "pyzed.sl", package.sl)
    with pytest.raises(zed_source.ZedUnavailable, match=r"CAMERA_NOT_DETECTED \(CAMERA NOT DETECTED\)") as e:
        zed_source.ZedSource(serial=12345)
    assert "serial 12345" in str(e.value)


def test_rotation_convention_is_the_data_sets():
    # R = Rz(yaw) Ry(pitch) Rx(roll): yaw alone turns x into y.
    assert np.allclose(rotation_from_euler_xyz(0, 0, np.pi / 2) @ [1, 0, 0], [0, 1, 0])
    assert np.allclose(rotation_from_euler_xyz(np.pi / 2, 0, 0) @ [0, 1, 0], [0, 0, 1])


def test_layout_command_prints_json(capsys):
    assert cli.main(["layout"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["structs"]["FrameHeader"]["size"] == 824


def test_heartbeats_stop_when_the_main_loop_hangs():
    # The supervisor restarts a process whose heartbeats stop: they must stop when the
    # camera call the main thread is in outlasts its grant, and only then.
    import time

    from zed_bridge.publisher import Counters, Heartbeats

    class FakeHealth:
        def __init__(self):
            self.beats = []

        def send(self, event, counters, detail=""):
            self.beats.append(time.monotonic())

    health = FakeHealth()
    beats = Heartbeats(health, Counters(), 0.02)
    beats.grant(0.3)
    start = time.monotonic()
    beats.start()
    time.sleep(0.6)  # a grab that does not return within its grant
    beats.stop()
    assert len(health.beats) >= 5, "beats while the grant lasts"
    assert max(health.beats) - start < 0.35, "no beats after it ran out"


def test_the_cells_iceoryx2_root_and_prefix_are_the_rust_ones():
    # cell_ipc::cell_root's unit test holds the same values.
    from zed_bridge import ipc
    assert ipc.cell_root("cell") == "/tmp/iox2-cell/"
    assert ipc.cell_file_prefix("cell") == "iox2_68dc9cb5."
    assert ipc.cell_file_prefix("cell2") != ipc.cell_file_prefix("cell")
