"""`python -m cedirnet COMMAND ...` (or `training/run COMMAND ...`): the training
package's commands. Each takes `--help`."""

from __future__ import annotations

import logging
import sys

COMMANDS = {
    "pretrain-3dof": "train the 3-DoF dense model (ViCoS Towel or ICRA format)",
    "finetune-6dof": "train the 6-DoF dense model on ICRA-format samples",
    "train-locnet": "train LocNet on synthetic direction fields",
    "evaluate": "F1 at 20 px, position and per-axis angle errors on ICRA-format samples",
    "export": "ONNX export of a dense checkpoint with its model card",
    "generate-synthetic": "write synthetic hanging-cloth samples in the ICRA format",
}


def main(argv: list[str]) -> int:
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    if not argv or argv[0] not in COMMANDS:
        width = max(map(len, COMMANDS))
        listing = "\n".join(f"  {name:<{width}}  {what}" for name, what in COMMANDS.items())
        print(f"usage: python -m cedirnet COMMAND [ARGS]\n\ncommands:\n{listing}", file=sys.stderr)
        return 2
    command, rest = argv[0], argv[1:]
    if command in ("pretrain-3dof", "finetune-6dof"):
        from .train_dense import train

        train(command, rest)
    elif command == "train-locnet":
        from .train_locnet import main as train_locnet

        return train_locnet(["train-locnet"] + rest) or 0
    elif command == "evaluate":
        from .evaluate import main as evaluate

        return evaluate(rest) or 0
    elif command == "export":
        from .export import main as export

        return export(rest) or 0
    elif command == "generate-synthetic":
        from .synthetic.generate import main as generate

        return generate(rest) or 0
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
