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
// Fixed lengths and angles of the shoulder-elbow-wrist triangle (checked against
// their definitions in the tests): |(A4, D3)|, |(A4, D5)|, atan(D5/A4),
// atan(D3/A4); theta_46h = atan(A4/D5) enters only through its cosine and sine.
const L24: f64 = 0.3265918706887849;
const L46: f64 = 0.39276233271534583;
const THETA_H46: f64 = 1.3591695180292669;
const THETA_342: f64 = 1.3154207119075148;
// Cosines and sines of theta_46h, theta_342 and of K = theta_342 - theta_46h: the
// sums of angles below are taken through them rather than through trigonometry.
const C46H: f64 = D5 / L46;
const S46H: f64 = A4 / L46;
const C342: f64 = A4 / L24;
const S342: f64 = D3 / L24;
const CK: f64 = C342 * C46H + S342 * S46H;
const SK: f64 = S342 * C46H - C342 * S46H;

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
    let (l24, l46) = (L24, L46);
    let (theta_h46, theta_342) = (THETA_H46, THETA_342);

    let r_ee: Matrix3<f64> = o_t_ee.fixed_view::<3, 3>(0, 0).into_owned();
    let z_ee: Vector3<f64> = o_t_ee.fixed_view::<3, 1>(0, 2).into_owned();
    let p_ee: Vector3<f64> = o_t_ee.fixed_view::<3, 1>(0, 3).into_owned();
    let p7 = p_ee - D7E * z_ee;
    let x6 = (r_ee * Vector3::new((q7 - std::f64::consts::FRAC_PI_4).cos(), -(q7 - std::f64::consts::FRAC_PI_4).sin(), 0.0)).normalize();
    let p6 = p7 - A7 * x6;

    // q4 from the triangle shoulder (2) – elbow (4) – wrist (6).
    let p2 = Vector3::new(0.0, 0.0, D1);
    let v26 = p6 - p2;
    let l26 = v26.norm();
    if l24 + l46 < l26 || l24 + l26 < l46 || l26 + l46 < l24 {
        return out;
    }
    let elbow = Triangle::new(l24, l46, l26);
    let theta246 = elbow.angle();
    let q4 = theta246 + theta_h46 + theta_342 - 2.0 * std::f64::consts::PI;
    if !(q4 > Q_LOWER[3] && q4 < Q_UPPER[3]) {
        return out;
    }
    let (s246, c246) = elbow.sin_cos();

    // q6: two cases.
    let (s462, c462) = Triangle::new(l26, l46, l24).sin_cos();
    // cos(theta_46h + theta462)
    let d26 = -l26 * (C46H * c462 - S46H * s462);
    let z6 = z_ee.cross(&x6);
    let y6 = z6.cross(&x6);
    let r6 = Matrix3::from_columns(&[x6, y6.normalize(), z6.normalize()]);
    let v6_62 = r6.transpose() * (-v26);
    let rho6 = v6_62.x.hypot(v6_62.y);
    let phi6 = v6_62.y.atan2(v6_62.x);
    // |sin theta6| > 1: the wrist cannot reach p2 for this q7 (the reference's asin
    // gives NaN). Clamping would return a configuration that misses the pose.
    let sin_theta6 = d26 / rho6;
    if !(sin_theta6.abs() <= 1.0) {
        return out;
    }
    let theta6 = sin_theta6.asin();
    let mut q6 = [std::f64::consts::PI - theta6 - phi6, theta6 - phi6];
    // Their sines and cosines from those of theta6 and phi6 (2 pi shifts below
    // change neither).
    let (st, ct, sp, cp) = (sin_theta6, (1.0 - sin_theta6 * sin_theta6).max(0.0).sqrt(), v6_62.y / rho6, v6_62.x / rho6);
    let q6_sin_cos = [(st * cp + ct * sp, -(ct * cp - st * sp)), (st * cp - ct * sp, ct * cp + st * sp)];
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

    // q1, q2: two shoulder cases per q6 case. With theta_p26 = 3 pi/2 - theta462 -
    // theta246 - theta_342 and theta_p = pi - theta_p26 - theta_26h, the reference's
    // lp6 = l26 sin(theta_p26) / sin(theta_p) is l26 cos(X) / cos(theta246 + K),
    // X = theta462 + theta246 + theta_342, K = theta_342 - theta_46h.
    let (s_sum, c_sum) = (s462 * c246 + c462 * s246, c462 * c246 - s462 * s246);
    let cos_x = c_sum * C342 - s_sum * S342;
    let lp6 = l26 * cos_x / (c246 * CK - s246 * SK);
    for b in 0..2 {
        if !q6_valid[b] {
            continue;
        }
        let (s6, c6) = q6_sin_cos[b];
        let z5 = r6 * Vector3::new(s6, c6, 0.0);
        let v2p = p6 - lp6 * z5 - p2;
        let l2p = v2p.norm();
        let singular = (v2p.z / l2p).abs() > 0.999;
        // (q1, q2) with their cosines and sines, read off v2p rather than
        // recomputed by trigonometry (most of this function's cost).
        let shoulders: [(f64, f64, f64, f64, f64, f64); 2] = if singular {
            let (s1, c1) = q_actual[0].sin_cos();
            [(q_actual[0], 0.0, c1, s1, 1.0, 0.0); 2]
        } else {
            let rho = v2p.x.hypot(v2p.y);
            let q1 = v2p.y.atan2(v2p.x);
            // atan2, not acos(z / l): acos loses half the digits near q2 = 0.
            let q2 = rho.atan2(v2p.z);
            let (c1, s1, c2, s2) = (v2p.x / rho, v2p.y / rho, v2p.z / l2p, rho / l2p);
            let q1_flipped = if q1 < 0.0 { q1 + std::f64::consts::PI } else { q1 - std::f64::consts::PI };
            [(q1, q2, c1, s1, c2, s2), (q1_flipped, -q2, -c1, -s1, c2, -s2)]
        };
        // The elbow frame and q5 do not depend on the shoulder case.
        let z3 = v2p / l2p;
        let y3 = (-v26.cross(&v2p)).normalize();
        let x3 = y3.cross(&z3);
        let vh4 = p2 + D3 * z3 + A4 * x3 - p6 + D5 * z5;
        // v5_h4 = R56 · R6ᵀ · vh4, with R56 = Rot_x(pi/2) Rot_z(q6) written out.
        let u = r6.transpose() * vh4;
        let q5 = -(-u.z).atan2(c6 * u.x - s6 * u.y);
        if !within(4, q5) {
            continue;
        }
        // q3 for the first shoulder case: x3 in frame 2, (R1 R12)ᵀ x3 written out.
        // The flipped case negates both of its atan2 arguments: q3 ± pi.
        let (_, _, c1, s1, c2, s2) = shoulders[0];
        let w = Vector3::new(c1 * x3.x + s1 * x3.y, -s1 * x3.x + c1 * x3.y, x3.z);
        let q3_first = w.y.atan2(c2 * w.x - s2 * w.z);
        let q3_flipped = if singular {
            q3_first
        } else if q3_first > 0.0 {
            q3_first - std::f64::consts::PI
        } else {
            q3_first + std::f64::consts::PI
        };
        for (c, (q1, q2, ..)) in shoulders.into_iter().enumerate() {
            if !(within(0, q1) && within(1, q2)) {
                continue;
            }
            let q3 = if c == 0 { q3_first } else { q3_flipped };
            if !within(2, q3) {
                continue;
            }
            let q = [q1, q2, q3, q4, q5, q6[b], q7];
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

/// The angle between sides `a` and `b` of a triangle with third side `c`, in
/// Kahan's form, which keeps full precision near 0 and pi: the law of cosines
/// through acos loses half the digits there, and the elbow case's boundary
/// q4 = -0.467 rad is exactly where the shoulder-elbow-wrist angle reaches pi.
/// The angle is 2 atan(sqrt(num / den)); its sine and cosine follow without
/// trigonometry.
struct Triangle {
    num: f64,
    den: f64,
}

impl Triangle {
    fn new(a: f64, b: f64, c: f64) -> Self {
        let (a, b) = (a.max(b), a.min(b));
        let mu = if b >= c { c - (a - b) } else { b - (a - c) };
        Self { num: (((a - b) + c) * mu).max(0.0), den: ((a + (b + c)) * ((a - c) + b)).max(0.0) }
    }

    fn angle(&self) -> f64 {
        2.0 * self.num.sqrt().atan2(self.den.sqrt())
    }

    /// (sin, cos) of the angle: with t = tan(angle / 2), 2t / (1 + t²) and (1 - t²) / (1 + t²).
    fn sin_cos(&self) -> (f64, f64) {
        let sum = self.num + self.den;
        (2.0 * (self.num * self.den).sqrt() / sum, (self.den - self.num) / sum)
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_constants_match_their_definitions() {
        assert!((L24 - (A4 * A4 + D3 * D3).sqrt()).abs() < 1e-16);
        assert!((L46 - (A4 * A4 + D5 * D5).sqrt()).abs() < 1e-16);
        assert!((THETA_H46 - (D5 / A4).atan()).abs() < 1e-15);
        assert!((THETA_342 - (D3 / A4).atan()).abs() < 1e-15);
    }

    #[test]
    fn triangle_angle_is_the_law_of_cosines_with_its_sine_and_cosine() {
        for (a, b, c) in [(3.0, 4.0, 5.0), (1.0, 1.0, 1.0), (2.0, 3.0, 4.5), (1.0, 1.0, 1.999_999)] {
            let cosine: f64 = (a * a + b * b - c * c) / (2.0 * a * b);
            let t = Triangle::new(a, b, c);
            assert!((t.angle() - cosine.acos()).abs() < 1e-6, "{a} {b} {c}");
            let (s, co) = t.sin_cos();
            assert!((s - t.angle().sin()).abs() < 1e-12 && (co - t.angle().cos()).abs() < 1e-12, "{a} {b} {c}");
        }
    }

    #[test]
    fn angle_constants_match_their_trigonometry() {
        let theta_46h = (A4 / D5).atan();
        assert!((C46H - theta_46h.cos()).abs() < 1e-15 && (S46H - theta_46h.sin()).abs() < 1e-15);
        assert!((C342 - THETA_342.cos()).abs() < 1e-15 && (S342 - THETA_342.sin()).abs() < 1e-15);
        let k = THETA_342 - theta_46h;
        assert!((CK - k.cos()).abs() < 1e-15 && (SK - k.sin()).abs() < 1e-15);
    }
}
