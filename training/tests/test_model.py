import pytest
import torch

from cedirnet.model import CHANNELS, CeDiRNet


@pytest.mark.parametrize("variant,depth", [("6dof", False), ("6dof", True), ("3dof", False)])
def test_output_layout_follows_the_contract(variant, depth):
    model = CeDiRNet("convnext_atto", variant, depth_input=depth).eval()
    x = torch.randn(2, 4 if depth else 3, 96, 128)
    with torch.no_grad():
        y = model(x)
    assert y.shape == (2, len(CHANNELS[variant]), 96, 128)
    assert model.channels[:4] == ["C_sin", "C_cos", "R", "S"]
    assert len(model.orientation_heads) == (3 if variant == "6dof" else 1)


def test_heads_are_separate_so_one_head_changes_only_its_channels():
    model = CeDiRNet("convnext_atto", "6dof").eval()
    x = torch.randn(1, 3, 64, 64)
    with torch.no_grad():
        before = model(x)
        model.orientation_heads["y"][-1].bias += 1.0
        after = model(x)
    changed = (after - before).abs().amax(dim=(0, 2, 3)) > 0.5
    assert changed.tolist() == [False] * 6 + [True, True] + [False, False]


def test_unknown_variant_and_backbone_are_named():
    with pytest.raises(ValueError, match="variant '9dof'"):
        CeDiRNet("convnext_atto", "9dof")
    with pytest.raises(ValueError, match="backbone 'resnet9'"):
        CeDiRNet("resnet9")
