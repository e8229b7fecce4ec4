import shutil
from pathlib import Path

import pytest
import torch

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared" / "data" / "icra2024"
#: The one shared sample with its left image (SPEC §3: the others lack the large files).
SAMPLE_WITH_IMAGE = SHARED / "sample_000005"

torch.set_num_threads(2)


@pytest.fixture
def sample_copy(tmp_path) -> Path:
    """A writable copy of the shared sample that has its image."""
    dst = tmp_path / "samples" / "sample_000005"
    shutil.copytree(SAMPLE_WITH_IMAGE, dst)
    return dst
