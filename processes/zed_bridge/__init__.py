"""The ZED2i camera as a source of the cell's frames: a Python process (the
Stereolabs SDK's API is C++ and Python) that publishes on `<cell>/camera/frame`
exactly what `cell-camera` publishes, and records captures as ICRA 2024 samples.
See docs/zed2i.md."""
