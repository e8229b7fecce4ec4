#!/usr/bin/env bash
# Our analytical IK against the reference C++ implementation (He & Liu's
# franka_analytical_ik, SPEC §4), on the same 10 000 poses, in the same run.
#
#   benches/ik_reference/compare.sh PATH/TO/franka_ik_He.hpp
#
# The reference is not shipped: pass the header of a franka_analytical_ik checkout.
# Needs g++ and Eigen 3 (apt install libeigen3-dev).
set -euo pipefail
header=$(realpath "${1:?usage: compare.sh PATH/TO/franka_ik_He.hpp}")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
eigen=${EIGEN_INCLUDE:-/usr/include/eigen3}
[ -d "$eigen/Eigen" ] || { echo "compare.sh: Eigen not found in $eigen (apt install libeigen3-dev, or set EIGEN_INCLUDE)" >&2; exit 1; }
g++ -O3 -march=native -std=c++17 -I"$eigen" -DFRANKA_IK_HEADER="\"$header\"" "$here/time_reference.cpp" -o "$work/time_reference"
cargo build --release -q -p cell_benches --bin ik_timing
# Alternate the two three times so both see the same machine load.
for run in 1 2 3; do
    echo "run $run"
    "$here/../../target/release/ik_timing" --poses-out "$work/poses.txt" 
    "$work/time_reference" "$work/poses.txt"
done
