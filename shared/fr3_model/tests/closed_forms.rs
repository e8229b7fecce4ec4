//! fr3_model against closed forms, published values and its own identities
//! (finite differences, independent recursions), no external tools needed.

use core::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use fr3_model::limits::{velocity_limits, DQ_MAX, Q_LOWER, Q_UPPER, TAU_MAX};
use fr3_model::{Fr3Model, Joints, LinkInertial};
use nalgebra::{Isometry3, Matrix3, SMatrix, Vector3};
use seeded_rng::SplitMix64;

/// Random FR3 configurations and velocities from a seeded generator.
trait RandomJoints {
    fn q(&mut self) -> Joints;
    fn dq(&mut self) -> Joints;
}

impl RandomJoints for SplitMix64 {
    fn q(&mut self) -> Joints {
        self.joints(&Q_LOWER, &Q_UPPER)
    }
    fn dq(&mut self) -> Joints {
        self.joints(&DQ_MAX.map(|v| -v), &DQ_MAX)
    }
}

const CASES: usize = 25;

fn models() -> [(&'static str, Fr3Model); 2] {
    [
        ("arm", Fr3Model::arm_only()),
        ("arm+hand", Fr3Model::with_franka_hand()),
    ]
}

fn max_abs<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> f64 {
    m.iter().fold(0.0, |acc, v| acc.max(v.abs()))
}

fn joints_diff(a: &Joints, b: &Joints) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0, |acc, (x, y)| acc.max((x - y).abs()))
}

fn axpy(q: &Joints, h: f64, d: &Joints) -> Joints {
    core::array::from_fn(|j| q[j] + h * d[j])
}

fn unit(k: usize) -> Joints {
    core::array::from_fn(|j| if j == k { 1.0 } else { 0.0 })
}

// ---------------------------------------------------------------- kinematics

#[test]
fn tcp_at_the_spec_ready_pose() {
    // SPEC §4 (rounded to 0.1 mm): the classic "ready" pose, hand pointing down.
    let q = [
        0.0,
        -FRAC_PI_4,
        0.0,
        -3.0 * FRAC_PI_4,
        0.0,
        FRAC_PI_2,
        FRAC_PI_4,
    ];
    let tcp = fr3_model::tcp_pose(&q);
    let p = tcp.translation.vector;
    assert!(
        (p - Vector3::new(0.3069, 0.0, 0.4869)).abs().max() < 1e-4,
        "tcp at {p}"
    );
    let r = tcp.rotation.to_rotation_matrix().into_inner();
    assert!(
        (r - Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)))
            .abs()
            .max()
            < 1e-4,
        "tcp R {r}"
    );
}

#[test]
fn flange_at_zero_configuration() {
    // SPEC §4: (0.088, 0, 0.926). The DH twists sum to pi about x, so the flange points
    // straight down.
    let flange = fr3_model::flange_pose(&[0.0; 7]);
    let p = flange.translation.vector;
    assert!(
        (p - Vector3::new(0.088, 0.0, 0.926)).abs().max() < 1e-12,
        "flange at {p}"
    );
    let r = flange.rotation.to_rotation_matrix().into_inner();
    assert!(
        (r - Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)))
            .abs()
            .max()
            < 1e-12
    );
}

#[test]
fn forward_kinematics_agrees_with_the_single_pose_functions() {
    let mut rng = SplitMix64::new(7);
    for _ in 0..CASES {
        let q = rng.q();
        let fk = fr3_model::forward_kinematics(&q);
        let d = |a: &Isometry3<f64>, b: &Isometry3<f64>| {
            max_abs(&(a.to_homogeneous() - b.to_homogeneous()))
        };
        assert!(d(&fk.flange, &fr3_model::flange_pose(&q)) < 1e-14);
        assert!(d(&fk.tcp, &fr3_model::tcp_pose(&q)) < 1e-14);
        // Flange and TCP ride 0.107 m and 0.2104 m out along link 7's z axis.
        let z7 = fk.links[6].rotation * Vector3::z();
        let o7 = fk.links[6].translation.vector;
        assert!((fk.flange.translation.vector - (o7 + z7 * 0.107)).norm() < 1e-14);
        assert!((fk.tcp.translation.vector - (o7 + z7 * 0.2104)).norm() < 1e-14);
    }
}

fn check_jacobian_by_finite_differences(
    pose: impl Fn(&Joints) -> Isometry3<f64>,
    jacobian: impl Fn(&Joints) -> fr3_model::Jacobian,
) {
    let mut rng = SplitMix64::new(11);
    let h = 1e-6;
    for _ in 0..CASES {
        let q = rng.q();
        let jac = jacobian(&q);
        for k in 0..7 {
            let plus = pose(&axpy(&q, h, &unit(k)));
            let minus = pose(&axpy(&q, -h, &unit(k)));
            let linear = (plus.translation.vector - minus.translation.vector) / (2.0 * h);
            // Small rotation from minus to plus, expressed in the base frame.
            let angular = (plus.rotation * minus.rotation.inverse()).scaled_axis() / (2.0 * h);
            let column = jac.column(k);
            for i in 0..3 {
                assert!(
                    (column[i] - linear[i]).abs() < 1e-6,
                    "dp/dq{k}: {} vs {}",
                    column[i],
                    linear[i]
                );
                assert!(
                    (column[i + 3] - angular[i]).abs() < 1e-6,
                    "dR/dq{k}: {} vs {}",
                    column[i + 3],
                    angular[i]
                );
            }
        }
    }
}

#[test]
fn tcp_jacobian_is_the_derivative_of_tcp_pose() {
    check_jacobian_by_finite_differences(fr3_model::tcp_pose, fr3_model::tcp_jacobian);
}

#[test]
fn flange_jacobian_is_the_derivative_of_flange_pose() {
    check_jacobian_by_finite_differences(fr3_model::flange_pose, fr3_model::flange_jacobian);
}

// ---------------------------------------------------------------- dynamics

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = SplitMix64::new(13);
    for (name, model) in models() {
        for _ in 0..CASES {
            let m = model.mass_matrix(&rng.q());
            assert!(max_abs(&(m - m.transpose())) < 1e-15, "{name}: asymmetric");
            let smallest = m.symmetric_eigenvalues().min();
            assert!(smallest > 1e-4, "{name}: smallest eigenvalue {smallest}");
        }
    }
}

#[test]
fn rnea_at_rest_is_gravity() {
    // gravity() is a separate statics computation in the base frame, not the recursion.
    let mut rng = SplitMix64::new(17);
    for (name, model) in models() {
        for _ in 0..CASES {
            let q = rng.q();
            let d = joints_diff(&model.rnea(&q, &[0.0; 7], &[0.0; 7]), &model.gravity(&q));
            assert!(d < 1e-12, "{name}: {d}");
        }
    }
}

#[test]
fn joint_1_carries_no_gravity_load() {
    // Joint 1's axis is vertical: gravity can never turn it.
    let mut rng = SplitMix64::new(19);
    for (_, model) in models() {
        for _ in 0..CASES {
            assert!(model.gravity(&rng.q())[0].abs() < 1e-12);
        }
    }
}

#[test]
fn mass_matrix_columns_are_unit_acceleration_torques() {
    let mut rng = SplitMix64::new(23);
    for (name, model) in models() {
        for _ in 0..CASES {
            let q = rng.q();
            let m = model.mass_matrix(&q);
            let g = model.gravity(&q);
            for i in 0..7 {
                let tau = model.rnea(&q, &[0.0; 7], &unit(i));
                for j in 0..7 {
                    assert!(
                        (m[(j, i)] - (tau[j] - g[j])).abs() < 1e-12,
                        "{name}: M[{j},{i}]"
                    );
                }
            }
        }
    }
}

#[test]
fn rnea_splits_into_mass_coriolis_and_gravity() {
    let mut rng = SplitMix64::new(29);
    for (name, model) in models() {
        for _ in 0..CASES {
            let (q, dq, ddq) = (rng.q(), rng.dq(), rng.dq());
            let c = model.coriolis(&q, &dq);
            let g = model.gravity(&q);
            let by_recursion = model.rnea(&q, &dq, &[0.0; 7]);
            let d = joints_diff(&c, &core::array::from_fn(|j| by_recursion[j] - g[j]));
            assert!(d < 1e-12, "{name}: coriolis vs rnea(q, dq, 0) - g: {d}");
            let m_ddq = model.mass_matrix(&q) * SMatrix::<f64, 7, 1>::from(ddq);
            let sum: Joints = core::array::from_fn(|j| m_ddq[j] + c[j] + g[j]);
            let d = joints_diff(&sum, &model.rnea(&q, &dq, &ddq));
            assert!(d < 1e-11, "{name}: M ddq + C dq + g vs rnea: {d}");
        }
    }
}

#[test]
fn coriolis_matrix_is_passive_and_consistent() {
    let mut rng = SplitMix64::new(31);
    let h = 1e-6;
    for (name, model) in models() {
        for _ in 0..CASES {
            let (q, dq) = (rng.q(), rng.dq());
            let c = model.coriolis_matrix(&q, &dq);
            let c_dq = c * SMatrix::<f64, 7, 1>::from(dq);
            let d = joints_diff(&c_dq.into(), &model.coriolis(&q, &dq));
            assert!(d < 1e-12, "{name}: C dq vs coriolis: {d}");
            // dM/dt along dq by central differences: dM/dt - 2C must be skew symmetric,
            // and with the Christoffel C it equals C + Cᵀ.
            let m_dot = (model.mass_matrix(&axpy(&q, h, &dq))
                - model.mass_matrix(&axpy(&q, -h, &dq)))
                / (2.0 * h);
            let n = m_dot - c * 2.0;
            assert!(
                max_abs(&(n + n.transpose())) < 1e-7,
                "{name}: dM/dt - 2C not skew"
            );
            assert!(
                max_abs(&(m_dot - c - c.transpose())) < 1e-7,
                "{name}: dM/dt != C + Cᵀ"
            );
        }
    }
}

#[test]
fn kinetic_energy_rate_equals_power_without_gravity() {
    // With gravity off, d/dt (½ dqᵀ M dq) = dqᵀ tau for any applied torque; here along
    // the free motion tau = 0 => ddq = -M⁻¹ C dq, checked one small step at a time.
    let model = Fr3Model::with_franka_hand().with_gravity(Vector3::zeros());
    let mut rng = SplitMix64::new(37);
    for _ in 0..CASES {
        let (q, dq) = (rng.q(), rng.dq());
        let energy = |q: &Joints, dq: &Joints| {
            let v = SMatrix::<f64, 7, 1>::from(*dq);
            0.5 * (v.transpose() * model.mass_matrix(q) * v)[0]
        };
        let m = model.mass_matrix(&q);
        let c = SMatrix::<f64, 7, 1>::from(model.coriolis(&q, &dq));
        let ddq: Joints = m
            .cholesky()
            .expect("M is positive definite")
            .solve(&(-c))
            .into();
        let h = 1e-6;
        let rate = (energy(&axpy(&q, h, &dq), &axpy(&dq, h, &ddq))
            - energy(&axpy(&q, -h, &dq), &axpy(&dq, -h, &ddq)))
            / (2.0 * h);
        assert!(rate.abs() < 1e-6, "free motion changes energy at {rate} W");
    }
}

#[test]
fn a_point_payload_adds_its_weight_through_the_jacobian() {
    // Holding a mass m at a point p on the flange costs J_p(q)ᵀ (m 9.81 ez) extra.
    let mass = 1.3;
    let at = Vector3::new(0.02, -0.01, 0.15);
    let payload = LinkInertial::point_mass(mass, at);
    let base = Fr3Model::arm_only();
    let loaded = base.with_payload(&payload);
    let mut rng = SplitMix64::new(41);
    for _ in 0..CASES {
        let q = rng.q();
        let jac = fr3_model::tool_jacobian(&q, &Isometry3::translation(at.x, at.y, at.z));
        let lift = jac.fixed_rows::<3>(0).transpose() * Vector3::new(0.0, 0.0, mass * 9.81);
        let (g0, g1) = (base.gravity(&q), loaded.gravity(&q));
        for j in 0..7 {
            assert!((g1[j] - g0[j] - lift[j]).abs() < 1e-12, "joint {}", j + 1);
        }
    }
}

#[test]
fn gravity_is_linear_in_the_gravity_vector() {
    let model = Fr3Model::with_franka_hand();
    assert_eq!(model.gravity_acceleration(), Vector3::new(0.0, 0.0, -9.81));
    let mut rng = SplitMix64::new(43);
    for _ in 0..CASES {
        let q = rng.q();
        let moon = model
            .with_gravity(Vector3::new(0.0, 0.0, -1.62))
            .gravity(&q);
        let earth = model.gravity(&q);
        for j in 0..7 {
            assert!((moon[j] - earth[j] * 1.62 / 9.81).abs() < 1e-12);
        }
    }
}

#[test]
fn the_hand_is_0_71_kg_on_the_flange() {
    let arm = Fr3Model::arm_only();
    let hand = Fr3Model::with_franka_hand();
    let added = hand.links()[6].mass - arm.links()[6].mass;
    assert!((added - 0.7126).abs() < 1e-12);
    assert_eq!(&hand.links()[..6], &arm.links()[..6]);
}

#[test]
fn no_panics_on_extreme_finite_input() {
    let extremes = [0.0, 1e-300, -1e300, 1e300, f64::MAX, f64::MIN, PI * 1e15];
    let model = Fr3Model::with_franka_hand();
    for &x in &extremes {
        let q = [x; 7];
        let _ = fr3_model::forward_kinematics(&q);
        let _ = fr3_model::tcp_jacobian(&q);
        let _ = model.rnea(&q, &q, &q);
        let _ = model.gravity(&q);
        let _ = model.mass_matrix(&q);
        let _ = model.coriolis_matrix(&q, &q);
        let _ = velocity_limits(&q);
        let _ = fr3_model::within_position_limits(&q);
    }
}

// ---------------------------------------------------------------- limits

/// What fr3.urdf says about one revolute joint.
struct UrdfJoint {
    lower: f64,
    upper: f64,
    velocity: f64,
    effort: f64,
    deceleration_limit: f64,
    velocity_offset: f64,
}

/// The seven revolute joints of fr3.urdf, read from the file itself so the limit tests
/// do not trust the crate's copy of the numbers.
fn urdf_joints() -> [UrdfJoint; 7] {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/fr3/fr3.urdf"
    );
    let urdf = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let attr = |element: &str, tag: &str, name: &str| -> f64 {
        let tag_at = element
            .find(&format!("<{tag} "))
            .unwrap_or_else(|| panic!("<{tag}>"));
        let tag = &element[tag_at..];
        let tag = &tag[..tag.find("/>").expect("tag end")];
        let start = tag
            .find(&format!(" {name}=\""))
            .unwrap_or_else(|| panic!("{name}"))
            + name.len()
            + 3;
        let len = tag[start..].find('"').expect("closing quote");
        tag[start..start + len].parse().expect("number")
    };
    let joints: Vec<UrdfJoint> = urdf
        .split("<joint ")
        .filter(|j| j.starts_with("name=\"joint") && j.contains("type=\"revolute\""))
        .map(|j| {
            let j = &j[..j.find("</joint>").expect("joint end")];
            UrdfJoint {
                lower: attr(j, "limit", "lower"),
                upper: attr(j, "limit", "upper"),
                velocity: attr(j, "limit", "velocity"),
                effort: attr(j, "limit", "effort"),
                deceleration_limit: attr(j, "position_based_velocity_limits", "deceleration_limit"),
                velocity_offset: attr(j, "position_based_velocity_limits", "velocity_offset"),
            }
        })
        .collect();
    joints
        .try_into()
        .unwrap_or_else(|_| panic!("expected seven revolute joints"))
}

#[test]
fn velocity_limits_follow_the_urdf_braking_parameters() {
    // The speed from which the joint stops at deceleration d before the URDF limit,
    // v = sqrt(2 d room), less the offset, capped at the URDF velocity.
    let urdf = urdf_joints();
    let mid: Joints = core::array::from_fn(|j| 0.5 * (Q_LOWER[j] + Q_UPPER[j]));
    for (j, u) in urdf.iter().enumerate() {
        let speed = |room: f64| {
            ((2.0 * u.deceleration_limit * room).max(0.0).sqrt() - u.velocity_offset)
                .clamp(0.0, u.velocity)
        };
        let steps = 400;
        for s in 0..=steps {
            let mut q = mid;
            q[j] = (u.lower - 0.05) + (u.upper - u.lower + 0.1) * s as f64 / steps as f64;
            let (lower, upper) = velocity_limits(&q);
            assert!(
                (upper[j] - speed(u.upper - q[j])).abs() < 1e-12,
                "joint {} upper at {}",
                j + 1,
                q[j]
            );
            assert!(
                (lower[j] + speed(q[j] - u.lower)).abs() < 1e-12,
                "joint {} lower at {}",
                j + 1,
                q[j]
            );
        }
    }
}

#[test]
fn velocity_limits_reach_zero_at_the_urdf_position_limits() {
    let urdf = urdf_joints();
    let mid: Joints = core::array::from_fn(|j| 0.5 * (Q_LOWER[j] + Q_UPPER[j]));
    for (j, u) in urdf.iter().enumerate() {
        let mut q = mid;
        q[j] = u.upper;
        let (_, upper) = velocity_limits(&q);
        assert!(
            upper[j].abs() < 1e-12,
            "joint {}: upper {} at URDF upper {}",
            j + 1,
            upper[j],
            u.upper
        );
        q[j] = u.lower;
        let (lower, _) = velocity_limits(&q);
        assert!(
            lower[j].abs() < 1e-12,
            "joint {}: lower {} at URDF lower {}",
            j + 1,
            lower[j],
            u.lower
        );
        // Near the planner's limits the joint may still move away from the stop, and
        // the limit grows as the stop recedes.
        q[j] = Q_UPPER[j] - 0.1;
        let (lower, upper) = velocity_limits(&q);
        assert!(upper[j] > 0.0 && lower[j] == -DQ_MAX[j], "joint {}", j + 1);
        q[j] = Q_UPPER[j] - 0.2;
        assert!(velocity_limits(&q).1[j] > upper[j], "joint {}", j + 1);
        q[j] = Q_LOWER[j] + 0.1;
        let (lower, upper) = velocity_limits(&q);
        assert!(lower[j] < 0.0 && upper[j] == DQ_MAX[j], "joint {}", j + 1);
    }
}

#[test]
fn constant_limits_match_the_urdf() {
    for (j, u) in urdf_joints().iter().enumerate() {
        // The planner's position limits sit inside the URDF's hard stops.
        assert!(
            u.lower < Q_LOWER[j] && Q_UPPER[j] < u.upper,
            "joint {}",
            j + 1
        );
        assert_eq!(DQ_MAX[j], u.velocity, "joint {} velocity", j + 1);
        assert_eq!(TAU_MAX[j], u.effort, "joint {} effort", j + 1);
    }
}

#[test]
fn constant_limits_match_joint_limits_yaml() {
    // joint_limits.yaml: per joint, `lower`, `upper`, `velocity`, `effort` in order.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/fr3/joint_limits.yaml"
    );
    let yaml = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let values = |key: &str| -> Vec<f64> {
        yaml.lines()
            .filter_map(|l| {
                l.trim()
                    .strip_prefix(key)?
                    .strip_prefix(':')
                    .map(|v| v.trim().parse().expect("number"))
            })
            .collect()
    };
    assert_eq!(values("lower"), Q_LOWER);
    assert_eq!(values("upper"), Q_UPPER);
    assert_eq!(values("velocity"), DQ_MAX);
    assert_eq!(values("effort"), TAU_MAX);
}
