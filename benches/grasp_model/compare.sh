#!/usr/bin/env bash
# The full-size grasp model (ConvNeXt-B CeDiRNet-6DoF, random weights: timing only)
# at 768 and 1024: the Rust detection, frame -> world-frame candidates
# (detection_timing), against the bare ONNX Runtime sessions from Python on the same
# model files, alternated in one run. CPU, THREADS intra-op threads.
#
#     benches/grasp_model/compare.sh [FRAMES] [THREADS] [SIZES...]
#
# The exported models (about 350 MB each) go to ${BENCH_DIR:-target/grasp_model_bench}.
set -euo pipefail
cd "$(dirname "$0")/../.."
frames=${1:-3}
threads=${2:-2}
shift 2 || true
sizes=("${@:-768 1024}")
read -r -a sizes <<< "${sizes[*]}"
dir=$(realpath -m "${BENCH_DIR:-target/grasp_model_bench}")
mkdir -p "$dir"
cargo build -q --release -p cell_benches --bin detection_timing
export PYTHONPATH="$PWD/training${PYTHONPATH:+:$PYTHONPATH}"
for size in "${sizes[@]}"; do
  model="$dir/cedirnet_convnext_base_$size.onnx"
  if [[ ! -f $model ]]; then
    training/run python "$PWD"/benches/grasp_model/random_checkpoint.py --backbone convnext_base --size "$size" --out "$dir/random_$size.pt"
    training/run export --checkpoint "$dir/random_$size.pt" --out "$model"
  fi
  echo "== ConvNeXt-B $size x $size, $threads threads, $frames frames, $(date -u +%FT%TZ), load $(cut -d' ' -f1 /proc/loadavg)"
  for round in 1 2; do
    target/release/detection_timing "$model" models/locnet.onnx "$frames" "$threads" 2>/dev/null | grep -E "dense model|LocNet|frame -> candidates|outside the sessions:"
    training/run python "$PWD"/benches/grasp_model/time_onnxruntime.py "$model" "$PWD/models/locnet.onnx" "$frames" "$threads"
  done
done
