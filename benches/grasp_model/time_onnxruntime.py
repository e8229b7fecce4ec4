"""The bare ONNX Runtime sessions from Python: the dense model and LocNet (at the
dense size, as the Rust pipeline runs a dynamic LocNet), each `run` on fixed inputs,
the baseline the Rust frame -> candidates time is compared with (`compare.sh`).

    training/run python benches/grasp_model/time_onnxruntime.py DENSE.onnx LOCNET.onnx FRAMES THREADS
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np
import onnxruntime as ort


def session(path: str, threads: int) -> ort.InferenceSession:
    options = ort.SessionOptions()
    options.intra_op_num_threads = threads
    return ort.InferenceSession(path, options, providers=["CPUExecutionProvider"])


def main() -> None:
    dense_path, locnet_path, frames, threads = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    dense, locnet = session(dense_path, threads), session(locnet_path, threads)
    shape = dense.get_inputs()[0].shape
    image = np.random.default_rng(0).standard_normal(shape).astype(np.float32)
    field = np.zeros((1, 2, shape[2], shape[3]), np.float32)
    times = []
    for i in range(frames + 1):
        start = time.perf_counter()
        out = dense.run(None, {dense.get_inputs()[0].name: image})[0]
        field[0, 0], field[0, 1] = out[0, 1], out[0, 0]  # LocNet takes [C_cos, C_sin]
        locnet.run(None, {locnet.get_inputs()[0].name: field})
        if i > 0:  # the first run is the warm-up, as in the Rust example
            times.append(time.perf_counter() - start)
    print(f"python onnxruntime {ort.__version__} dense + LocNet sessions: median {1e3 * statistics.median(times):.1f} ms, worst {1e3 * max(times):.1f} ms over {frames} frames")


if __name__ == "__main__":
    main()
