//! One valid trajectory, then one test per way a trajectory can be rejected, each
//! asserting the specific [`TrajectoryRejection`] variant.

use arm_safety::{TrajectoryCheck, TrajectoryRejection};
use cell_contract::TrajectoryPoint;
use fr3_model::limits::{velocity_limits, DDQ_MAX, DQ_MAX, Q_UPPER};

const HOME: [f64; 7] = [
    0.0,
    -core::f64::consts::FRAC_PI_4,
    0.0,
    -3.0 * core::f64::consts::FRAC_PI_4,
    0.0,
    core::f64::consts::FRAC_PI_2,
    core::f64::consts::FRAC_PI_4,
];
const REST: [f64; 7] = [0.0; 7];

/// Rest-to-rest quintic `q0 -> q1` in `duration_s`, sampled every `dt_s` (the last
/// point exactly at the end).
fn quintic(q0: [f64; 7], q1: [f64; 7], duration_s: f64, dt_s: f64) -> Vec<TrajectoryPoint> {
    let intervals = (duration_s / dt_s).round() as usize;
    (0..=intervals)
        .map(|i| {
            let s = i as f64 / intervals as f64;
            let t = s * duration_s;
            let mut p = TrajectoryPoint { time_from_start_s: t, ..Default::default() };
            for j in 0..7 {
                let d = q1[j] - q0[j];
                p.q[j] = q0[j] + d * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
                p.dq[j] = d / duration_s * 30.0 * s * s * (1.0 - s) * (1.0 - s);
                p.ddq[j] = d / (duration_s * duration_s) * 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
            }
            p
        })
        .collect()
}

fn target() -> [f64; 7] {
    let delta = [0.5, 0.3, -0.4, 0.5, 0.6, -0.3, 0.8];
    core::array::from_fn(|j| HOME[j] + delta[j])
}

fn valid() -> Vec<TrajectoryPoint> {
    quintic(HOME, target(), 3.0, 0.01)
}

fn check(points: &[TrajectoryPoint]) -> Result<(), TrajectoryRejection> {
    let first = points.first().map_or(HOME, |p| p.q);
    TrajectoryCheck::default().check(points, &first, &REST)
}

fn with_joint(q: [f64; 7], joint: usize, value: f64) -> [f64; 7] {
    let mut q = q;
    q[joint] = value;
    q
}

#[test]
fn valid_quintic_passes_at_10_ms_and_1_ms() {
    assert_eq!(check(&valid()), Ok(()));
    assert_eq!(check(&quintic(HOME, target(), 3.0, 0.001)), Ok(()));
    // Also at a tighter margin (peak velocity 0.5 rad/s, acceleration 0.51 rad/s²).
    let strict = TrajectoryCheck { limit_margin: 0.5, ..Default::default() };
    assert_eq!(strict.check(&valid(), &HOME, &REST), Ok(()));
    // Within the start tolerances counts as "at the current state".
    let q_now = with_joint(HOME, 2, HOME[2] + 0.009);
    let dq_now = with_joint(REST, 4, -0.04);
    assert_eq!(TrajectoryCheck::default().check(&valid(), &q_now, &dq_now), Ok(()));
}

#[test]
fn empty_is_rejected() {
    assert_eq!(check(&[]), Err(TrajectoryRejection::Empty));
}

#[test]
fn nan_inside_is_non_finite() {
    let mut points = valid();
    points[150].dq[3] = f64::NAN;
    assert_eq!(
        check(&points),
        Err(TrajectoryRejection::NonFinite { point: 150, field: "dq", joint: Some(4) })
    );
}

#[test]
fn positive_infinity_is_non_finite() {
    let mut points = valid();
    points[42].q[6] = f64::INFINITY;
    let err = check(&points).unwrap_err();
    assert_eq!(err, TrajectoryRejection::NonFinite { point: 42, field: "q", joint: Some(7) });
    assert_eq!(err.to_string(), "point 42, joint 7: q is not finite");
    let mut points = valid();
    points[300].ddq[0] = f64::INFINITY;
    assert_eq!(
        check(&points),
        Err(TrajectoryRejection::NonFinite { point: 300, field: "ddq", joint: Some(1) })
    );
}

#[test]
fn starting_5_cm_away_is_a_start_mismatch() {
    let q_now = with_joint(HOME, 1, HOME[1] + 0.05);
    let err = TrajectoryCheck::default().check(&valid(), &q_now, &REST).unwrap_err();
    match err {
        TrajectoryRejection::StartMismatch { joint: 2, field: "q", trajectory, actual, tolerance } => {
            assert_eq!(trajectory, HOME[1]);
            assert_eq!(actual, HOME[1] + 0.05);
            assert_eq!(tolerance, 0.01);
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("must start at the current state"), "{err}");
    // A moving arm cannot start a trajectory that starts at rest.
    let dq_now = with_joint(REST, 0, 0.2);
    assert!(matches!(
        TrajectoryCheck::default().check(&valid(), &HOME, &dq_now),
        Err(TrajectoryRejection::StartMismatch { joint: 1, field: "dq", .. })
    ));
}

#[test]
fn jump_of_0_2_rad_is_a_discontinuity() {
    let mut points = valid();
    points[120].q[2] += 0.2;
    match check(&points) {
        Err(TrajectoryRejection::Discontinuity { point: 120, joint: 3, field: "q", error, tolerance }) => {
            assert!((error - 0.2).abs() < 0.01, "{error}");
            assert_eq!(tolerance, 1e-3);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn velocities_inconsistent_with_accelerations_are_a_discontinuity() {
    // ddq zeroed: positions and velocities are still consistent, velocity changes are not
    // (1 rad in 1 s: up to 5.8 rad/s², 0.058 rad/s of velocity change per 10 ms point).
    let mut points = quintic(HOME, with_joint(HOME, 0, 1.0), 1.0, 0.01);
    assert_eq!(check(&points), Ok(()));
    for p in &mut points {
        p.ddq = [0.0; 7];
    }
    assert!(matches!(check(&points), Err(TrajectoryRejection::Discontinuity { joint: 1, field: "dq", .. })));
}

#[test]
fn a_point_past_a_position_limit_is_rejected() {
    // The arm at rest just past joint 4's upper limit (-0.1518), moving back in: every
    // velocity is admissible there (moving away from the stop), only the position is not.
    let start = with_joint(HOME, 3, -0.15);
    let points = quintic(start, with_joint(HOME, 3, -0.6), 2.0, 0.01);
    match TrajectoryCheck::default().check(&points, &start, &REST) {
        Err(TrajectoryRejection::PositionLimit { point: 0, joint: 4, value, upper, .. }) => {
            assert_eq!(value, -0.15);
            assert_eq!(upper, Q_UPPER[3]);
        }
        other => panic!("{other:?}"),
    }
    // One point in the middle pushed past joint 1's upper limit is reported as a
    // position violation (limits are checked before the continuity of its pair).
    let mut points = valid();
    points[200].q[0] = Q_UPPER[0] + 0.01;
    assert!(matches!(
        check(&points),
        Err(TrajectoryRejection::PositionLimit { point: 200, joint: 1, .. })
    ));
}

#[test]
fn velocity_above_the_position_dependent_limit_but_below_dq_max_is_rejected() {
    // Joint 1 from 1.2 to 2.70 rad (limit 2.7437) in 1.2 s: peak 2.34 rad/s < 2.62 and
    // 6 rad/s² < 10, but still ~1.65 rad/s at 2.45 rad where the FR3 allows ~1.58.
    let start = with_joint(HOME, 0, 1.2);
    let points = quintic(start, with_joint(HOME, 0, 2.70), 1.2, 0.01);
    assert!(points.iter().all(|p| p.dq[0].abs() < DQ_MAX[0] && p.ddq[0].abs() < DDQ_MAX[0]));
    let err = TrajectoryCheck::default().check(&points, &start, &REST).unwrap_err();
    match err {
        TrajectoryRejection::VelocityLimit { point, joint: 1, value, upper, q, position_dependent: true, .. } => {
            assert!(value > upper && value < DQ_MAX[0], "{value} vs {upper}");
            assert_eq!(q, points[point].q[0]);
            assert_eq!(upper, velocity_limits(&points[point].q).1[0]);
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("position-dependent FR3 limit at q = "), "{err}");
}

#[test]
fn acceleration_too_high_is_rejected() {
    // 0.3 rad in 0.3 s: 1.9 rad/s peak (fine), 19 rad/s² peak (not).
    let points = quintic(HOME, with_joint(HOME, 0, 0.3), 0.3, 0.01);
    match check(&points) {
        Err(TrajectoryRejection::AccelerationLimit { joint: 1, value, limit, .. }) => {
            assert!(value.abs() > limit);
            assert_eq!(limit, DDQ_MAX[0]);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn jerk_too_high_is_rejected() {
    // A 0.38 mrad twitch in 15 ms at 1 ms sampling: 9.75 rad/s² peak (within 10),
    // 6750 rad/s³ peak jerk (5000 allowed).
    let points = quintic(HOME, with_joint(HOME, 4, HOME[4] + 3.8e-4), 0.015, 0.001);
    assert!(points.iter().all(|p| p.ddq[4].abs() < DDQ_MAX[4]));
    match check(&points) {
        Err(TrajectoryRejection::JerkLimit { joint: 5, value, limit, .. }) => {
            assert!(value > limit && limit == 5000.0, "{value}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn not_at_rest_at_the_end_is_rejected() {
    let mut points = valid();
    points.truncate(150); // stops mid-motion
    match check(&points) {
        Err(TrajectoryRejection::NotAtRest { point: 149, joint: 1, dq, .. }) => assert!(dq > 0.1),
        other => panic!("{other:?}"),
    }
}

#[test]
fn time_not_increasing_is_rejected() {
    let mut points = valid();
    points[77].time_from_start_s = points[76].time_from_start_s;
    assert_eq!(
        check(&points),
        Err(TrajectoryRejection::Timing {
            point: 77,
            time: points[76].time_from_start_s,
            previous: points[76].time_from_start_s,
        })
    );
    let mut points = valid();
    points[10].time_from_start_s = 0.05; // earlier than point 9 at 0.09
    assert!(matches!(check(&points), Err(TrajectoryRejection::Timing { point: 10, .. })));
}
