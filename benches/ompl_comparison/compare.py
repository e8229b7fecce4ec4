#!/usr/bin/env python3
"""Our RRT-Connect against OMPL's RRTConnect on the same scene, start/goal set and
collision checks, in the same run.

Both planners get the benchmark scene of motion_planner (the left arm holding a
40 x 55 cm sheet, the right arm behind it) and the 20 standard grasp problems
(start behind the sheet, goal the grasp's farthest approach pose). OMPL calls our
configuration check as its state validity checker and our edge check as its
motion validator (through libplanner_ffi.so), samples the same joint box, extends
by the same 0.3 rad range, and shortcuts its path (PathSimplifier reduceVertices, then
partialShortcutPath) as ours does (greedy pass, then partial shortcuts). Times are reported for the search alone and with shortcutting.
The difference is the search, plus Python's cost per callback, which is measured
separately and reported.

    cargo build --release -p planner_ffi
    python3 benches/ompl_comparison/compare.py [--runs 5]
"""

import argparse
import ctypes
import json
import os
import statistics
import sys
import time
from pathlib import Path

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

ROOT = Path(__file__).resolve().parents[2]
LIB = Path(os.environ.get("PLANNER_FFI", ROOT / "target" / "release" / "libplanner_ffi.so"))
Joints = ctypes.c_double * 7


def load():
    if not LIB.exists():
        sys.exit(f"{LIB} not found: run `cargo build --release -p planner_ffi` first")
    lib = ctypes.CDLL(str(LIB))
    lib.scene_new.restype = ctypes.c_void_p
    for name in ["scene_check", "scene_check_edge", "scene_problem", "scene_plan"]:
        getattr(lib, name).restype = ctypes.c_int
    lib.scene_problem_count.restype = ctypes.c_uint
    lib.scene_checks.restype = ctypes.c_uint64
    for name, args in {
        "scene_check": [ctypes.c_void_p, Joints],
        "scene_check_edge": [ctypes.c_void_p, Joints, Joints],
        "scene_problem": [ctypes.c_void_p, ctypes.c_uint, Joints, Joints],
        "scene_plan": [ctypes.c_void_p, ctypes.c_uint, ctypes.c_uint64, ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_uint)],
        "scene_problem_count": [ctypes.c_void_p],
        "scene_checks": [ctypes.c_void_p],
        "sample_bounds": [Joints, Joints],
    }.items():
        getattr(lib, name).argtypes = args
    return lib


def percentile(values, p):
    s = sorted(values)
    return s[round((len(s) - 1) * p)]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=5, help="seeds per problem (default 5)")
    parser.add_argument("--timeout", type=float, default=5.0, help="OMPL time limit per solve, s")
    args = parser.parse_args()
    ou.setLogLevel(ou.LOG_ERROR)
    # Once, before any sampling: OMPL's RNG is process-wide.
    ou.RNG.setSeed(1)
    lib = load()
    scene = lib.scene_new()
    if not scene:
        sys.exit("scene_new failed (embedded config did not load)")

    lower, upper = Joints(), Joints()
    lib.sample_bounds(lower, upper)
    space = ob.RealVectorStateSpace(7)
    bounds = ob.RealVectorBounds(7)
    for j in range(7):
        bounds.setLow(j, lower[j])
        bounds.setHigh(j, upper[j])
    space.setBounds(bounds)

    qa, qb = Joints(), Joints()
    callbacks = {"validity": 0, "motion": 0}

    def valid(state):
        callbacks["validity"] += 1
        for j in range(7):
            qa[j] = state[j]
        return lib.scene_check(scene, qa) == 1

    class SceneMotionValidator(ob.MotionValidator):
        def checkMotion(self, s1, s2, *rest):
            callbacks["motion"] += 1
            for j in range(7):
                qa[j] = s1[j]
                qb[j] = s2[j]
            return lib.scene_check_edge(scene, qa, qb) == 1

    # Python's cost per callback: the same call pattern with a trivially cheap check.
    probe = Joints(*[0.0] * 7)
    n = 20000
    t = time.perf_counter()
    for _ in range(n):
        for j in range(7):
            qa[j] = probe[j]
        lib.scene_problem_count(scene)
    callback_overhead_us = (time.perf_counter() - t) / n * 1e6

    ours, ours_search, ompl_times, ompl_search, ours_wp, ompl_wp, failures = [], [], [], [], [], [], []
    checks = {"ours": 0, "ompl": 0}
    problems = 0
    for index in range(lib.scene_problem_count(scene)):
        start, goal = Joints(), Joints()
        if lib.scene_problem(scene, index, start, goal) != 1:
            continue
        problems += 1
        for run in range(args.runs):
            before = lib.scene_checks(scene)
            search_ms, ms, wp = ctypes.c_double(), ctypes.c_double(), ctypes.c_uint()
            if lib.scene_plan(scene, index, 1000 + run, ctypes.byref(search_ms), ctypes.byref(ms), ctypes.byref(wp)) == 1:
                ours.append(ms.value)
                ours_search.append(search_ms.value)
                ours_wp.append(wp.value)
            else:
                failures.append(f"ours: problem {index} seed {run}")

            checks["ours"] += lib.scene_checks(scene) - before
            before = lib.scene_checks(scene)
            ss = og.SimpleSetup(space)
            ss.setStateValidityChecker(valid)
            si = ss.getSpaceInformation()
            validator = SceneMotionValidator(si)
            si.setMotionValidator(validator)
            s, g = space.allocState(), space.allocState()
            for j in range(7):
                s[j] = start[j]
                g[j] = goal[j]
            ss.setStartAndGoalStates(s, g)
            planner = og.RRTConnect(si)
            planner.setRange(0.3)
            ss.setPlanner(planner)
            ss.setup()
            t = time.perf_counter()
            solved = ss.solve(args.timeout)
            exact = solved and ss.haveExactSolutionPath()
            searched = (time.perf_counter() - t) * 1e3
            if exact:
                # Shortcutting only, as ours does (a vertex-reducing pass, then
                # partial shortcuts; no B-spline smoothing).
                simplifier = og.PathSimplifier(si)
                simplifier.reduceVertices(ss.getSolutionPath())
                simplifier.partialShortcutPath(ss.getSolutionPath())
            elapsed = (time.perf_counter() - t) * 1e3
            checks["ompl"] += lib.scene_checks(scene) - before
            if exact:
                ompl_times.append(elapsed)
                ompl_search.append(searched)
                ompl_wp.append(ss.getSolutionPath().getStateCount())
            else:
                failures.append(f"ompl: problem {index} seed {run}")

    report = {
        "command": "python3 benches/ompl_comparison/compare.py --runs %d" % args.runs,
        "date_utc": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
        "problems": problems,
        "runs_per_problem": args.runs,
        "ours_median_ms": statistics.median(ours) if ours else None,
        "ours_p95_ms": percentile(ours, 0.95) if ours else None,
        "ompl_median_ms": statistics.median(ompl_times) if ompl_times else None,
        "ompl_p95_ms": percentile(ompl_times, 0.95) if ompl_times else None,
        "ompl_over_ours_median": (statistics.median(ompl_times) / statistics.median(ours)) if ours and ompl_times else None,
        "ours_search_median_ms": statistics.median(ours_search) if ours_search else None,
        "ompl_search_median_ms": statistics.median(ompl_search) if ompl_search else None,
        "search_ompl_over_ours_median": (statistics.median(ompl_search) / statistics.median(ours_search)) if ours_search and ompl_search else None,
        "ours_mean_waypoints": statistics.mean(ours_wp) if ours_wp else None,
        "ompl_mean_waypoints": statistics.mean(ompl_wp) if ompl_wp else None,
        "ompl_callbacks": callbacks,
        "configuration_checks_per_plan": {k: v / max(1, problems * args.runs) for k, v in checks.items()},
        "python_callback_overhead_us": callback_overhead_us,
        "failures": failures,
    }
    print(
        f"{problems} problems x {args.runs} seeds: ours median {report['ours_median_ms']:.2f} ms (p95 {report['ours_p95_ms']:.2f}), "
        f"OMPL RRTConnect median {report['ompl_median_ms']:.2f} ms (p95 {report['ompl_p95_ms']:.2f}), "
        f"OMPL / ours = {report['ompl_over_ours_median']:.2f} (search alone: ours {report['ours_search_median_ms']:.2f} ms, "
        f"OMPL {report['ompl_search_median_ms']:.2f} ms, ratio {report['search_ompl_over_ours_median']:.2f}); Python overhead {callback_overhead_us:.2f} us per callback "
        f"over {sum(callbacks.values())} callbacks; "
        f"configuration checks per plan: ours {report['configuration_checks_per_plan']['ours']:.0f}, OMPL {report['configuration_checks_per_plan']['ompl']:.0f}"
    )
    print(json.dumps(report))
    lib.scene_free(ctypes.c_void_p(scene))


if __name__ == "__main__":
    main()
