"""The Stereolabs ZED2i through its SDK's Python API (`pyzed.sl`): the left image
and the depth aligned to it, in metres, at 2K (HD2K, 2208 x 1242, the ICRA 2024
data set's resolution) with the NEURAL depth mode.

Kept thin on purpose: nothing here can run without the camera and the SDK (which
needs an NVIDIA GPU and is not on PyPI), so everything else takes frames through
`source.FrameSource` and is tested with the synthetic source. Install: docs/zed2i.md.
"""

from __future__ import annotations

import time

import numpy as np

from .source import CapturedImage

NO_SDK = "the Stereolabs SDK (pyzed) is not installed: see docs/zed2i.md"


class ZedUnavailable(RuntimeError):
    """The camera cannot be opened: no SDK, no camera, or the SDK refused. A restart
    does not help (the CLI's exit status 3)."""


class ZedStopped(RuntimeError):
    """An open camera stopped delivering (a USB glitch, an unplugged cable): a
    restart may well help."""


def _import_sl():
    try:
        import pyzed.sl as sl  # noqa: PLC0415 - optional, only on the robot PC
    except ImportError as e:
        raise ZedUnavailable(NO_SDK) from e
    return sl


def _error_name(code) -> str:
    # ERROR_CODE is an enum in every SDK version; its repr differs between them.
    name = getattr(code, "name", None) or str(code).split(".")[-1]
    return f"{name} ({code})" if str(code) != name else name


class ZedSource:
    def __init__(self, serial: int | None = None, depth_mode: str = "NEURAL", grab_timeout_s: float = 2.0):
        sl = _import_sl()
        self._sl = sl
        init = sl.InitParameters()
        init.camera_resolution = sl.RESOLUTION.HD2K
        init.camera_fps = 15  # the most HD2K offers
        mode = getattr(sl.DEPTH_MODE, depth_mode, None)
        if mode is None:
            raise ZedUnavailable(f"--depth-mode {depth_mode}: this SDK has no such DEPTH_MODE")
        init.depth_mode = mode
        init.coordinate_units = sl.UNIT.METER
        # The SDK's default view frame: X right, Y down, Z forward, the cell's camera frame.
        init.coordinate_system = sl.COORDINATE_SYSTEM.IMAGE
        init.depth_minimum_distance = 0.3
        if serial is not None:
            init.set_from_serial_number(serial)
        self._camera = sl.Camera()
        err = self._camera.open(init)
        if err != sl.ERROR_CODE.SUCCESS:
            which = f"serial {serial}" if serial is not None else "the first ZED found"
            raise ZedUnavailable(f"the ZED2i ({which}) did not open: {_error_name(err)}; is it plugged into a USB 3 port and seen by `ZED_Explorer`?")
        info = self._camera.get_camera_information()
        # SDK >= 4 nests resolution and calibration in camera_configuration; 3.x did not.
        config = getattr(info, "camera_configuration", None) or info
        resolution = getattr(config, "resolution", None) or info.camera_resolution
        self.width, self.height = int(resolution.width), int(resolution.height)
        left = config.calibration_parameters.left_cam
        self.intrinsics = (float(left.fx), float(left.fy), float(left.cx), float(left.cy))
        self.serial = int(info.serial_number)
        self._runtime = sl.RuntimeParameters()
        self._image = sl.Mat()
        self._depth = sl.Mat()
        self._grab_timeout_s = grab_timeout_s

    def grab(self) -> CapturedImage:
        sl = self._sl
        deadline = time.monotonic() + self._grab_timeout_s
        while True:
            err = self._camera.grab(self._runtime)
            if err == sl.ERROR_CODE.SUCCESS:
                break
            # A dropped frame now and then is normal; a camera that stops is not.
            if time.monotonic() > deadline:
                raise ZedStopped(f"ZED2i {self.serial}: no frame for {self._grab_timeout_s} s: {_error_name(err)}")
            time.sleep(0.01)  # a failing grab returns at once
        self._camera.retrieve_image(self._image, sl.VIEW.LEFT)
        self._camera.retrieve_measure(self._depth, sl.MEASURE.DEPTH)
        stamp = self._camera.get_timestamp(sl.TIME_REFERENCE.IMAGE).get_nanoseconds()
        bgra = self._image.get_data()
        rgb = np.ascontiguousarray(bgra[:, :, 2::-1])  # BGRA to RGB; a view, then one copy
        depth = np.array(self._depth.get_data(), dtype=np.float32, copy=True)
        # The SDK marks no measurement as NaN, too close as -inf and too far as +inf;
        # the cell and the data set use NaN for all of them.
        depth[~np.isfinite(depth)] = np.nan
        return CapturedImage(rgb=rgb, depth=depth, capture_unix_ns=int(stamp), source=f"zed2i:{self.serial}", sdk_intrinsics=self.intrinsics)

    def close(self) -> None:
        self._camera.close()
