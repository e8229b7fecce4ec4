//! The analytical IK against forward kinematics: every solution reproduces the pose
//! and respects the FR3 limits, the configuration the pose came from is among the
//! solutions, the case-consistent one is that configuration, and the q7 sweep finds
//! the solution closest to a desired configuration.

use fr3_model::limits::{Q_LOWER, Q_UPPER};
use fr3_model::{ik_case_consistent, ik_solutions, ik_sweep_closest, tcp_pose, Joints};
use nalgebra::Matrix4;
use seeded_rng::SplitMix64;

/// Random configurations away from the limits, elbow bent past -0.5 rad (the branch
/// the reference algorithm solves, SPEC §4) and the shoulder off its singularity.
fn random_q(rng: &mut SplitMix64) -> Joints {
    random_q_shoulder(rng, 0.1)
}

/// As [`random_q`], with |q2| above `min_q2` (near the shoulder singularity q1 is
/// ill-conditioned: a tiny q7 step moves it far).
fn random_q_shoulder(rng: &mut SplitMix64, min_q2: f64) -> Joints {
    loop {
        let mut lo = Q_LOWER.map(|v| v + 0.1);
        let mut hi = Q_UPPER.map(|v| v - 0.1);
        hi[3] = -0.55;
        lo[1] = -1.5;
        hi[1] = 1.5;
        let q = rng.joints(&lo, &hi);
        if q[1].abs() > min_q2 {
            return q;
        }
    }
}

fn pose(q: &Joints) -> Matrix4<f64> {
    tcp_pose(q).to_homogeneous()
}

fn max_diff(a: &Joints, b: &Joints) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn every_solution_reproduces_the_pose_within_limits_and_the_source_is_among_them() {
    let mut rng = SplitMix64::new(2024);
    let mut found_source = 0;
    let n = 500;
    for _ in 0..n {
        let q = random_q(&mut rng);
        let target = pose(&q);
        let solutions = ik_solutions(&target, q[6], &q);
        for s in solutions.iter().flatten() {
            let err = (pose(s) - target).abs().max();
            assert!(err < 1e-9, "solution {s:?} misses the pose by {err}");
            for j in 0..7 {
                assert!(s[j] > Q_LOWER[j] && s[j] < Q_UPPER[j], "joint {} = {} outside the FR3 limits", j + 1, s[j]);
            }
            assert_eq!(s[6], q[6], "q7 is the free parameter");
        }
        if solutions.iter().flatten().any(|s| max_diff(s, &q) < 1e-7) {
            found_source += 1;
        }
        assert_eq!(ik_case_consistent(&target, q[6], &q).map(|s| max_diff(&s, &q) < 1e-7), Some(true), "case-consistent of {q:?}");
    }
    assert_eq!(found_source, n, "the source configuration must be one of the solutions");
}

#[test]
fn unreachable_poses_and_out_of_range_q7_give_no_solution() {
    let q = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let mut far = pose(&q);
    far[(0, 3)] = 2.0;
    assert!(ik_solutions(&far, q[6], &q).iter().all(Option::is_none));
    assert!(ik_solutions(&pose(&q), 3.1, &q).iter().all(Option::is_none), "q7 beyond 3.0159");
    let mut nan = pose(&q);
    nan[(1, 1)] = f64::NAN;
    assert!(ik_solutions(&nan, q[6], &q).iter().all(Option::is_none));
}

#[test]
fn the_spec_ready_pose_is_solved_on_its_own_branch() {
    let q = [0.0, -std::f64::consts::FRAC_PI_4, 0.0, -3.0 * std::f64::consts::FRAC_PI_4, 0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_4];
    // TCP (0.3069, 0, 0.4869), R = diag(1, -1, -1) (SPEC §4).
    let mut target = Matrix4::identity();
    target[(1, 1)] = -1.0;
    target[(2, 2)] = -1.0;
    target[(0, 3)] = 0.3069;
    target[(2, 3)] = 0.4869;
    let s = ik_case_consistent(&target, q[6], &q).expect("solution");
    assert!(max_diff(&s, &q) < 2e-3, "{s:?}");
}

#[test]
fn the_q7_sweep_returns_the_valid_solution_closest_to_the_desired_configuration() {
    let mut rng = SplitMix64::new(7);
    for _ in 0..20 {
        let q = random_q_shoulder(&mut rng, 0.4);
        let (best, count) = ik_sweep_closest(&pose(&q), 0.01, &q, &q);
        let best = best.expect("the source pose is reachable");
        assert!(count > 10, "only {count} solutions over the sweep");
        assert!((pose(&best) - pose(&q)).abs().max() < 1e-9);
        assert!(max_diff(&best, &q) < 0.05, "closest {best:?} vs desired {q:?}");
    }
    assert_eq!(ik_sweep_closest(&pose(&[0.0; 7]), 0.0, &[0.0; 7], &[0.0; 7]), (None, 0));
}

/// The round trip: 10,000 configurations over the whole FR3 range with
/// q4 < -0.467 rad (the elbow case the algorithm solves) and |q2| > 0.05 (off the
/// shoulder singularity); the source must come back to 1e-9 rad.
///
/// Within 0.5 mrad of q4 = -0.467 shoulder, elbow and wrist line up (a singularity
/// of the arm): there a pose rounded to 1e-16 by the forward kinematics no longer
/// pins q3 and q5 to 1e-9 (errors up to 1.6e-9 were seen 1.3e-5 rad from the
/// boundary), whatever solves it. Those few samples must reproduce the pose to
/// 1e-12 and the source to 1e-8 instead.
#[test]
fn ten_thousand_round_trips_return_the_source_to_1e_9() {
    let mut rng = SplitMix64::new(10_000);
    let (mut worst, mut worst_near_singular, mut near_singular): (f64, f64, usize) = (0.0, 0.0, 0);
    let mut n = 0;
    while n < 10_000 {
        let mut hi = Q_UPPER;
        hi[3] = -0.467;
        let q = rng.joints(&Q_LOWER, &hi);
        if q[1].abs() <= 0.05 {
            continue;
        }
        n += 1;
        let target = pose(&q);
        let solutions = ik_solutions(&target, q[6], &q);
        let (best, closest) = solutions
            .iter()
            .flatten()
            .map(|s| (max_diff(s, &q), *s))
            .fold((f64::INFINITY, q), |a, b| if b.0 < a.0 { b } else { a });
        if q[3] > -0.4675 {
            near_singular += 1;
            assert!(best < 1e-8, "source {q:?} comes back only to {best:e} rad");
            assert!((pose(&closest) - target).abs().max() < 1e-12);
            worst_near_singular = worst_near_singular.max(best);
        } else {
            assert!(best < 1e-9, "source {q:?} comes back only to {best:e} rad");
            worst = worst.max(best);
        }
    }
    eprintln!("worst round-trip error: {worst:e} rad; {near_singular} samples within 0.5 mrad of the elbow singularity, worst {worst_near_singular:e} rad");
}

#[test]
fn every_solution_of_the_q7_sweep_reproduces_the_pose() {
    // Most q7 of a sweep cannot reach a given pose: each of those must give no
    // solution, never a configuration that only comes close.
    let mut rng = SplitMix64::new(7);
    for _ in 0..200 {
        let q = random_q(&mut rng);
        let target = pose(&q);
        fr3_model::ik_sweep(&target, 0.01, &q, |s| {
            let err = (pose(&s) - target).abs().max();
            assert!(err < 1e-9, "q7 = {}: solution {s:?} misses the pose of {q:?} by {err}", s[6]);
        });
    }
}
