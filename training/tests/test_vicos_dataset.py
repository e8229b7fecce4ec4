import json
import math

import numpy as np
import pytest
from PIL import Image

from cedirnet.geometry import DatasetFileError
from cedirnet.vicos_dataset import load_towel_images


def write_folder(root, annotations, depth=None):
    root.mkdir(parents=True, exist_ok=True)
    (root / "rgb").mkdir(exist_ok=True)
    Image.fromarray(np.zeros((40, 60, 3), np.uint8)).save(root / "rgb/a.png")
    if depth is not None:
        np.save(root / "rgb/a.npy", depth)
    (root / "annotations.json").write_text(json.dumps(annotations))


def test_points_angles_and_depth_are_read(tmp_path):
    write_folder(tmp_path, {"rgb/a.png": {"points": [[10, 20, 20, 30], [50, 5, 50, 0]]}}, depth=np.full((40, 60), 1.2, np.float32))
    images, skipped = load_towel_images(tmp_path)
    assert skipped == [] and len(images) == 1
    t = images[0]
    assert t.points.tolist() == [[10, 20], [50, 5]]
    assert np.allclose(t.angles, [math.pi / 4, -math.pi / 2])
    assert t.depth.shape == (40, 60)


def test_bad_entries_are_skipped_with_the_reason(tmp_path, caplog):
    write_folder(
        tmp_path,
        {
            "rgb/a.png": [[70, 20, 80, 30]],  # outside the 60 x 40 image
            "rgb/missing.png": [[1, 1, 2, 2]],
            "rgb/b.png": [[1, 2, 3]],
        },
    )
    images, skipped = load_towel_images(tmp_path)
    assert images == []
    reasons = dict(skipped)
    assert "point 0 (70, 20) is outside the 60 x 40 image" in reasons["rgb/a.png"]
    assert "missing.png: file missing" in reasons["rgb/missing.png"]
    assert "expected [x1, y1, x2, y2]" in reasons["rgb/b.png"]
    assert "skipping rgb/b.png" in caplog.text
    write_folder(tmp_path, {"rgb/a.png": [[10, 10, 12, 12]]}, depth=np.full((40, 60), np.nan, np.float32))
    assert "no valid depth" in load_towel_images(tmp_path)[1][0][1]
    (tmp_path / "annotations.json").write_text("[1, 2]")
    with pytest.raises(DatasetFileError, match="expected an object"):
        load_towel_images(tmp_path)
