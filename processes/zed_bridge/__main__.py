"""`python -m zed_bridge` (or `training/run zed-bridge`, or `cell-zed-bridge`):

  bridge  publish the ZED2i's frames on <cell>/camera/frame (instead of cell-camera)
  record  write ZED2i captures as ICRA 2024 samples, for training data
  layout  print the mirrored contract layout as JSON (for the Rust layout test)

The supervisor starts a process as `BINARY --name CELL [--config FILE]
[--grasp-policy P] ARGS...`, so the options it passes are accepted before the
command as well as after it.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

from . import cell_config
from .frame_contract import layout_report

#: Exit status when the camera cannot be used at all (no SDK, no camera): systemd's
#: `RestartPreventExitStatus=3` then stops retrying what a restart cannot fix.
EXIT_NO_CAMERA = 3


def _cell_options(parser: argparse.ArgumentParser, top: bool) -> None:
    # Defaults only on the top-level parser: a subparser's default would overwrite a
    # value given before the command.
    d = {} if top else {"default": argparse.SUPPRESS}
    parser.add_argument("--name", help="cell name (prefix of every service); default: cell.name of the config", **d)
    parser.add_argument("--config", type=Path, help=f"cell description (TOML); default: {cell_config.DEFAULT_CONFIG}", **d)
    parser.add_argument("--grasp-policy", help=argparse.SUPPRESS, **d)  # passed to every child by the supervisor; not the camera's business


def _source_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--synthetic", action="store_true", help="a synthetic pattern instead of the camera (tests, no SDK needed)")
    parser.add_argument("--source-name", default="synthetic:zed_bridge", help="the frames' source string with --synthetic")
    parser.add_argument("--serial", type=int, help="serial number of the ZED2i to open (default: the first found)")
    parser.add_argument("--depth-mode", default="NEURAL", help="the SDK's DEPTH_MODE (default NEURAL)")
    parser.add_argument(
        "--intrinsics",
        choices=("config", "sdk"),
        default="config",
        help="intrinsics in frames and samples: [camera.intrinsics] of the config (default) or the camera's factory calibration",
    )


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="zed_bridge", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    _cell_options(p, top=True)
    commands = p.add_subparsers(dest="command", required=True)

    b = commands.add_parser("bridge", help="publish frames on <cell>/camera/frame")
    _cell_options(b, top=False)
    _source_options(b)
    b.add_argument("--rate-hz", type=float, help="frames per second (default: camera.rate_hz of the config)")
    b.add_argument("--process-name", default="zed_bridge", help="name in health messages (the [[process]] name)")
    b.add_argument("--no-arm-states", action="store_true", help="do not read arm/<arm>/state: TCP poses identity")
    b.add_argument("--count", type=int, help="stop after this many frames (tests)")

    r = commands.add_parser("record", help="record ICRA 2024 samples")
    _cell_options(r, top=False)
    _source_options(r)
    r.add_argument("--out", type=Path, required=True, help="data set directory; samples are numbered on from the last one there")
    r.add_argument("--count", type=int, required=True, help="samples to record")
    r.add_argument("--interval-s", type=float, default=1.0, help="seconds between samples (default 1)")
    r.add_argument("--prompt", action="store_true", help="wait for Enter before each sample")
    r.add_argument("--without-arms", action="store_true", help="record even without both arms' states (TCP poses identity, no joints)")

    commands.add_parser("layout", help="print the mirrored contract layout as JSON")
    return p


def _open_source(args, config):
    if args.synthetic:
        from .source import SyntheticSource

        return SyntheticSource(config.width, config.height, args.source_name)
    from .zed_source import ZedSource

    return ZedSource(serial=args.serial, depth_mode=args.depth_mode)


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="zed_bridge %(levelname)s %(message)s", stream=sys.stderr)
    log = logging.getLogger("zed_bridge")
    if args.command == "layout":
        print(json.dumps(layout_report(), indent=2))
        return 0

    from . import ipc
    from .zed_source import ZedUnavailable

    try:
        config = cell_config.load(args.config, args.name)
        if args.command == "bridge":
            from .publisher import run_bridge

            run_bridge(
                config,
                lambda: _open_source(args, config),
                rate_hz=args.rate_hz,
                process_name=args.process_name,
                arm_states=not args.no_arm_states,
                intrinsics_from=args.intrinsics,
                max_frames=args.count,
            )
        else:
            _record(args, config)
    except ZedUnavailable as e:
        log.error("%s", e)
        return EXIT_NO_CAMERA
    except (cell_config.ConfigError, ipc.IpcError, OSError, ValueError, RuntimeError) as e:
        log.error("%s", e)
        return 1
    return 0


def _record(args, config) -> None:
    from . import ipc
    from .arm_states import ArmStateTracker
    from .cell_frame import FrameAssembler
    from .recorder import record

    if args.count < 1:
        raise ValueError(f"--count {args.count}: expected at least 1")
    source = _open_source(args, config)
    try:
        node = ipc.create_node(config.cell_name, "zed_recorder")
        tracker = ArmStateTracker(node, config.cell_name)
    except BaseException:
        source.close()
        raise
    for e in tracker.errors:
        logging.getLogger("zed_bridge").warning("%s", e)
    prompt = (lambda n: input(f"sample {n + 1}/{args.count}: press Enter to capture ")) if args.prompt else None
    try:
        assembler = FrameAssembler(config, tracker, args.intrinsics)
        if not args.without_arms:
            # The torque loops publish at 1 kHz: a short wait lets the first states in.
            tracker.wait_for_states(1.0)
        written = record(source, assembler, args.out, args.count, args.interval_s, require_arms=not args.without_arms, prompt=prompt)
        print("\n".join(str(p) for p in written))
    finally:
        source.close()
        tracker.close()


if __name__ == "__main__":
    sys.exit(main())
