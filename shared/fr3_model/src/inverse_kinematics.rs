//! Analytical inverse kinematics of the FR3 with the Franka Hand (He & Liu 2021,
//! the algorithm of the reference `franka_analytical_ik`, SPEC §4), with q7 as the
//! free parameter, and the q7 sweep the method's grasp step uses.
//!
//! Differences from the reference, on purpose: the FR3 joint limits of
//! `joint_limits.yaml` (not the Panda's) are checked strictly, and the
//! case-consistent solution is chosen by solving for the current configuration's own
//! pose and keeping the branch that reproduces it.

use nalgebra::{Matrix3, Matrix4, Vector3};

use crate::limits::{Q_LOWER, Q_UPPER};
use crate::{tcp_pose, Joints};

const D1: f64 = 0.333;
const D3: f64 = 0.316;
const D5: f64 = 0.384;
/// Flange to Franka Hand TCP plus d7 (0.107 + 0.1034).
const D7E: f64 = 0.2104;
const A4: f64 = 0.0825;
const A7: f64 = 0.088;

/// Solutions in the order of the reference: B1C1, B1C2, B2C1, B2C2 (B: the two q6
/// cases, C: the two shoulder cases). `None` where that branch has no valid solution.
pub type IkSolutions = [Option<Joints>; 4];

/// All solutions for the TCP pose `o_t_ee` (base frame) with joint 7 at `q7`;
/// `q_actual` decides the shoulder at its singularity (joint 1 kept, joint 2 = 0).
pub fn ik_solutions(o_t_ee: &Matrix4<f64>, q7: f64, q_actual: &Joints) -> IkSolutions {
    let mut out: [Option<Joints>; 4] = [None; 4];
    if !(within(6, q7) && o_t_ee.iter().all(|v| v.is_finite())) {
        return out;
    }
    let (ll24, ll46) = (A4 * A4 + D3 * D3, A4 * A4 + D5 * D5);
    let (l24, l46) = (ll24.sqrt(), ll46.sqrt());
    let theta_h46 = (D5 / A4).atan();
    let theta_342 = (D3 / A4).atan();
    let theta_46h = (A4 / D5).atan();

    let r_ee: Matrix3<f64> = o_t_ee.fixed_view::<3, 3>(0, 0).into_owned();
    let z_ee: Vector3<f64> = o_t_ee.fixed_view::<3, 1>(0, 2).into_owned();
    let p_ee: Vector3<f64> = o_t_ee.fixed_view::<3, 1>(0, 3).into_owned();
    let p7 = p_ee - D7E * z_ee;
    let x6 = (r_ee * Vector3::new((q7 - std::f64::consts::FRAC_PI_4).cos(), -(q7 - std::f64::consts::FRAC_PI_4).sin(), 0.0)).normalize();
    let p6 = p7 - A7 * x6;

    // q4 from the triangle shoulder (2) – elbow (4) – wrist (6).
    let p2 = Vector3::new(0.0, 0.0, D1);
    let v26 = p6 - p2;
    let ll26 = v26.norm_squared();
    let l26 = ll26.sqrt();
    if l24 + l46 < l26 || l24 + l26 < l46 || l26 + l46 < l24 {
        return out;
    }
    let theta246 = triangle_angle(l24, l46, l26);
    let q4 = theta246 + theta_h46 + theta_342 - 2.0 * std::f64::consts::PI;
    if !(q4 > Q_LOWER[3] && q4 < Q_UPPER[3]) {
        return out;
    }

    // q6: two cases.
    let theta462 = triangle_angle(l26, l46, l24);
    let theta26h = theta_46h + theta462;
    let d26 = -l26 * theta26h.cos();
    let z6 = z_ee.cross(&x6);
    let y6 = z6.cross(&x6);
    let r6 = Matrix3::from_columns(&[x6, y6.normalize(), z6.normalize()]);
    let v6_62 = r6.transpose() * (-v26);
    let phi6 = v6_62.y.atan2(v6_62.x);
    let theta6 = (d26 / (v6_62.x * v6_62.x + v6_62.y * v6_62.y).sqrt()).clamp(-1.0, 1.0).asin();
    let mut q6 = [std::f64::consts::PI - theta6 - phi6, theta6 - phi6];
    let mut q6_valid = [false; 2];
    for (value, valid) in q6.iter_mut().zip(q6_valid.iter_mut()) {
        if *value <= Q_LOWER[5] {
            *value += 2.0 * std::f64::consts::PI;
        } else if *value >= Q_UPPER[5] {
            *value -= 2.0 * std::f64::consts::PI;
        }
        *valid = *value > Q_LOWER[5] && *value < Q_UPPER[5];
    }
    if !q6_valid[0] && !q6_valid[1] {
        return out;
    }

    // q1, q2: two shoulder cases per q6 case.
    let theta_p26 = 3.0 * std::f64::consts::FRAC_PI_2 - theta462 - theta246 - theta_342;
    let theta_p = std::f64::consts::PI - theta_p26 - theta26h;
    let lp6 = l26 * theta_p26.sin() / theta_p.sin();
    for b in 0..2 {
        if !q6_valid[b] {
            continue;
        }
        let z5 = r6 * Vector3::new(q6[b].sin(), q6[b].cos(), 0.0);
        let v2p = p6 - lp6 * z5 - p2;
        let l2p = v2p.norm();
        let singular = (v2p.z / l2p).abs() > 0.999;
        let shoulders: [(f64, f64); 2] = if singular {
            [(q_actual[0], 0.0), (q_actual[0], 0.0)]
        } else {
            let q1 = v2p.y.atan2(v2p.x);
            // atan2, not acos(z / l): acos loses half the digits near q2 = 0.
            let q2 = v2p.x.hypot(v2p.y).atan2(v2p.z);
            let q1_flipped = if q1 < 0.0 { q1 + std::f64::consts::PI } else { q1 - std::f64::consts::PI };
            [(q1, q2), (q1_flipped, -q2)]
        };
        for (c, (q1, q2)) in shoulders.into_iter().enumerate() {
            let mut q = [q1, q2, 0.0, q4, 0.0, q6[b], q7];
            if !(within(0, q1) && within(1, q2)) {
                continue;
            }
            // q3 from the shoulder frame to the elbow.
            let z3 = v2p / l2p;
            let y3 = (-v26.cross(&v2p)).normalize();
            let x3 = y3.cross(&z3);
            let (c1, s1) = (q1.cos(), q1.sin());
            let (c2, s2) = (q2.cos(), q2.sin());
            let r1 = Matrix3::new(c1, -s1, 0.0, s1, c1, 0.0, 0.0, 0.0, 1.0);
            let r12 = Matrix3::new(c2, -s2, 0.0, 0.0, 0.0, 1.0, -s2, -c2, 0.0);
            let x2_3 = (r1 * r12).transpose() * x3;
            q[2] = x2_3.z.atan2(x2_3.x);
            if !within(2, q[2]) {
                continue;
            }
            // q5 from the wrist.
            let vh4 = p2 + D3 * z3 + A4 * x3 - p6 + D5 * z5;
            let (c6, s6) = (q6[b].cos(), q6[b].sin());
            let r56 = Matrix3::new(c6, -s6, 0.0, 0.0, 0.0, -1.0, s6, c6, 0.0);
            let v5_h4 = (r6 * r56.transpose()).transpose() * vh4;
            q[4] = -v5_h4.y.atan2(v5_h4.x);
            if !within(4, q[4]) {
                continue;
            }
            // At the shoulder singularity the reference's q1 = q_actual[0], q2 = 0 is
            // only approximate: keep it only if it really reaches the pose.
            if singular && (tcp_pose(&q).to_homogeneous() - o_t_ee).abs().max() > 1e-6 {
                continue;
            }
            out[2 * b + c] = Some(q);
        }
    }
    out
}

/// The angle between sides `a` and `b` of the triangle with third side `c`, in a
/// form that keeps full precision near 0 and pi (Kahan's): the law of cosines
/// through acos loses half the digits there, and the elbow case's boundary
/// q4 = -0.467 rad is exactly where the shoulder-elbow-wrist angle reaches pi.
fn triangle_angle(a: f64, b: f64, c: f64) -> f64 {
    let (a, b) = (a.max(b), a.min(b));
    let mu = if b >= c { c - (a - b) } else { b - (a - c) };
    let num = ((a - b) + c) * mu;
    let den = (a + (b + c)) * ((a - c) + b);
    2.0 * num.max(0.0).sqrt().atan2(den.max(0.0).sqrt())
}

fn within(joint: usize, value: f64) -> bool {
    value > Q_LOWER[joint] && value < Q_UPPER[joint]
}

/// The solution on the same branches (q6 case and shoulder case) as `q_actual`, so a
/// motion from `q_actual` does not flip elbow, wrist or shoulder.
pub fn ik_case_consistent(o_t_ee: &Matrix4<f64>, q7: f64, q_actual: &Joints) -> Option<Joints> {
    let branch = branch_of(q_actual)?;
    ik_solutions(o_t_ee, q7, q_actual)[branch]
}

/// Which of the four branches `q` itself lies on: the one whose solution for q's
/// own pose reproduces q.
pub fn branch_of(q: &Joints) -> Option<usize> {
    let pose = tcp_pose(q).to_homogeneous();
    let solutions = ik_solutions(&pose, q[6], q);
    solutions
        .iter()
        .enumerate()
        .filter_map(|(i, s)| s.map(|s| (i, s.iter().zip(q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max))))
        .filter(|(_, err)| *err < 1e-6)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// Calls `each` with every valid solution for q7 from the lower to the upper limit
/// in `step_rad` steps (nothing for a step that is not a positive finite number).
pub fn ik_sweep(o_t_ee: &Matrix4<f64>, step_rad: f64, q_actual: &Joints, mut each: impl FnMut(Joints)) {
    if !(step_rad > 0.0 && step_rad.is_finite()) {
        return;
    }
    let mut q7 = Q_LOWER[6] + step_rad / 2.0;
    while q7 < Q_UPPER[6] {
        for q in ik_solutions(o_t_ee, q7, q_actual).into_iter().flatten() {
            each(q);
        }
        q7 += step_rad;
    }
}

/// The q7 sweep of the grasp step: every valid solution for q7 from the lower to the
/// upper limit in `step_rad` steps, and the one closest (Euclidean, joint space) to
/// `desired`. Returns (closest, number of valid solutions found).
pub fn ik_sweep_closest(o_t_ee: &Matrix4<f64>, step_rad: f64, q_actual: &Joints, desired: &Joints) -> (Option<Joints>, usize) {
    let (mut best, mut best_d, mut found) = (None, f64::INFINITY, 0);
    ik_sweep(o_t_ee, step_rad, q_actual, |q| {
        found += 1;
        let d: f64 = q.iter().zip(desired).map(|(a, b)| (a - b) * (a - b)).sum();
        if d < best_d {
            best_d = d;
            best = Some(q);
        }
    });
    (best, found)
}
