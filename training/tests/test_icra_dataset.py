"""The ICRA-format loader against the Rust reader (`cell dataset inspect --json`) on
the ten shared samples, and its handling of bad samples."""

import json
import math
import subprocess

import numpy as np
import pytest
import tifffile

from cedirnet.geometry import DatasetFileError, Intrinsics, read_pose
from cedirnet.icra_dataset import load_icra_sample, load_samples, read_grasp_label
from cedirnet.crop import robot_aware_crop

from conftest import REPO, SHARED

CELL = REPO / "target" / "debug" / "cell"


def inspect(sample_dir):
    assert CELL.is_file(), f"{CELL} missing: build the workspace first (cargo build --workspace --bins)"
    out = subprocess.run([str(CELL), "dataset", "inspect", str(sample_dir), "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def test_crop_grasp_pixel_and_angles_agree_with_the_rust_reader_on_all_shared_samples():
    dirs = sorted(SHARED.glob("sample_*"))
    assert len(dirs) == 10
    for d in dirs:
        rust = inspect(d)
        obs = d / "observation_start"
        k = Intrinsics.read(obs / "camera_intrinsics.json")
        camera = read_pose(obs / "camera_pose_in_world.json")
        crop = robot_aware_crop(
            k, camera, read_pose(obs / "arm_left_pose_in_world.json").position, read_pose(obs / "arm_right_pose_in_world.json").position,
            read_pose(obs / "arm_left_tcp_pose_in_world.json").position,
        )
        assert list(crop) == rust["crop"], d.name
        label = read_grasp_label(d, camera, k)
        assert np.allclose(label.pixel, rust["grasp_pixel"], atol=1e-6), d.name
        assert np.allclose(label.euler_camera, rust["grasp_pose_camera"]["euler_xyz"], atol=1e-9), d.name
        assert np.allclose(label.position_camera, rust["grasp_pose_camera"]["position"], atol=1e-9), d.name
        x0, y0, x1, y1 = crop
        assert x0 <= label.pixel[0] < x1 and y0 <= label.pixel[1] < y1, d.name


def test_the_sample_with_its_image_loads_and_the_rest_are_skipped_with_the_reason(caplog):
    samples, skipped = load_samples(SHARED)
    assert [s.name for s in samples] == ["sample_000005"]
    s = samples[0]
    assert s.image.shape == (1242, 2208, 3) and s.depth is None and s.mask is None
    clicked = json.loads((SHARED / "sample_000005/grasp/grasp_annotation.json").read_text())["clicked_point_frontal"]
    assert np.hypot(*(s.grasps[0].pixel - clicked)) < 0.5
    assert len(skipped) == 9 and all("image_left.png: file missing" in reason for _, reason in skipped)
    assert "skipping sample sample_000000" in caplog.text


def test_bad_samples_are_skipped_with_a_reason_that_names_the_file(sample_copy):
    root = sample_copy.parent
    # A NaN depth map.
    tifffile.imwrite(sample_copy / "observation_start/depth_map.tiff", np.full((1242, 2208), np.nan, np.float32))
    with pytest.raises(DatasetFileError, match="depth_map.tiff: no valid depth"):
        load_icra_sample(sample_copy)
    (sample_copy / "observation_start/depth_map.tiff").unlink()
    # An annotation outside the image: the grasp moved far to the side.
    pose_path = sample_copy / "grasp/grasp_pose.json"
    good_pose = pose_path.read_text()
    pose = json.loads(good_pose)
    pose["position_in_meters"]["y"] += 3.0
    pose_path.write_text(json.dumps(pose))
    with pytest.raises(DatasetFileError, match=r"grasp_pose.json: the grasp projects to pixel .* outside the 2208 x 1242 image"):
        load_icra_sample(sample_copy)
    pose_path.write_text(good_pose)
    # A missing file and a broken field.
    (sample_copy / "observation_start/camera_pose_in_world.json").unlink()
    with pytest.raises(DatasetFileError, match="camera_pose_in_world.json: file missing"):
        load_icra_sample(sample_copy)
    (sample_copy / "observation_start/camera_pose_in_world.json").write_text('{"position_in_meters": {"x": 1, "y": "a", "z": 0}}')
    with pytest.raises(DatasetFileError, match=r"field `position_in_meters.y` = 'a': expected a finite number"):
        load_icra_sample(sample_copy)
    samples, skipped = load_samples(root)
    assert samples == [] and skipped[0][0] == "sample_000005"


def test_depth_encoding_is_the_signed_distance_to_the_gripper_plane(sample_copy):
    from cedirnet.icra_dataset import depth_encoding

    s = load_icra_sample(sample_copy)
    depth = np.full((1242, 2208), 1.3, np.float32)
    depth[0, 0] = np.nan
    enc = depth_encoding(depth, s.intrinsics, s.world_from_camera, s.left_tcp_world)
    assert enc[0, 0] == 0.0 and enc.min() >= -1 and enc.max() <= 1
    # Back-project one pixel by hand.
    u, v = 1500, 600
    p = np.array([(u - s.intrinsics.cx) / s.intrinsics.fx * 1.3, (v - s.intrinsics.cy) / s.intrinsics.fy * 1.3, 1.3])
    world = s.world_from_camera.apply(p)
    assert math.isclose(enc[v, u], np.clip((world[1] - s.left_tcp_world[1]) / 0.5, -1, 1), abs_tol=1e-5)
