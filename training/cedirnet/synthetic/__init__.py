"""Synthetic hanging-cloth samples in the ICRA 2024 dataset format (see README.md).

cloth_sim: rectangular cloth mesh and position-based-dynamics hanging simulation;
render: numpy z-buffer rasteriser (RGB, depth, mask); generate: sample writer, the
labelling rule and the ``generate-synthetic`` command (``main(argv)``).
"""


def main(argv=None) -> int:
    """The ``generate-synthetic`` command (imported lazily, so that
    ``python -m cedirnet.synthetic.generate`` runs without a double import)."""
    from .generate import main as _main

    return _main(argv)


__all__ = ["main"]
