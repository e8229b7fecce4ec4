//! Rigid-body dynamics of the FR3: `tau = M(q) ddq + C(q, dq) dq + g(q)`, with the
//! sign conventions of Pinocchio (`rnea`, `computeGeneralizedGravity`, `crba`,
//! `nonLinearEffects`, `computeCoriolisMatrix`).
//!
//! Link quantities live in their own link frames (where the inertials are constant);
//! only [`gravity`] and [`coriolis_matrix`] work in the base frame, where their sums
//! are simplest. Joint friction, rotor inertia and the motor side are not modelled:
//! the FR3 compensates friction itself and `fr3.urdf` carries no armature.

use crate::dh::FR3_DH;
use crate::inertial::steiner;
use crate::kinematics::link_frames;
use crate::model::Fr3Model;
use crate::Joints;
use nalgebra::{IsometryMatrix3, Matrix3, SMatrix, Vector3};

/// A 7×7 joint-space matrix.
pub type JointMatrix = SMatrix<f64, 7, 7>;

fn joint_transforms(q: &Joints) -> [IsometryMatrix3<f64>; 7] {
    core::array::from_fn(|j| FR3_DH[j].transform(q[j]))
}

/// Inverse dynamics, recursive Newton–Euler: the joint torques that produce
/// acceleration `ddq` at state `(q, dq)`, gravity included.
pub fn rnea(model: &Fr3Model, q: &Joints, dq: &Joints, ddq: &Joints) -> Joints {
    // Gravity enters as an upward acceleration of the base, so every link feels it
    // through the same recursion that carries its real acceleration.
    rnea_with_base_acceleration(model, q, dq, ddq, &(-model.gravity_acceleration()))
}

fn rnea_with_base_acceleration(
    model: &Fr3Model,
    q: &Joints,
    dq: &Joints,
    ddq: &Joints,
    base_acceleration: &Vector3<f64>,
) -> Joints {
    let local = joint_transforms(q);
    let z = Vector3::z();
    // Forward: velocity, acceleration of each frame origin, and the force/moment (about
    // the frame origin) that link's own motion needs.
    let mut w = Vector3::zeros();
    let mut wd = Vector3::zeros();
    let mut a = *base_acceleration;
    let mut force = [Vector3::zeros(); 7];
    let mut moment = [Vector3::zeros(); 7];
    for (j, link) in model.links().iter().enumerate() {
        let rt = local[j].rotation.inverse();
        let p = local[j].translation.vector;
        a = rt * (a + wd.cross(&p) + w.cross(&w.cross(&p)));
        let w_in = rt * w;
        let spin = z * dq[j];
        w = w_in + spin;
        wd = rt * wd + w_in.cross(&spin) + z * ddq[j];
        let a_com = a + wd.cross(&link.com) + w.cross(&w.cross(&link.com));
        force[j] = a_com * link.mass;
        moment[j] = link.inertia * wd + w.cross(&(link.inertia * w)) + link.com.cross(&force[j]);
    }
    // Backward: each joint carries its own link and everything outboard of it.
    let mut tau = [0.0; 7];
    let mut f = Vector3::zeros();
    let mut n = Vector3::zeros();
    for j in (0..7).rev() {
        if let Some(child) = local.get(j + 1) {
            let f_here = child.rotation * f;
            n = child.rotation * n + child.translation.vector.cross(&f_here);
            f = f_here;
        }
        f += force[j];
        n += moment[j];
        tau[j] = n.z;
    }
    tau
}

/// Generalised gravity `g(q)`: the torques that hold the arm still
/// (`rnea(q, 0, 0)`, Pinocchio's `computeGeneralizedGravity`).
pub fn gravity(model: &Fr3Model, q: &Joints) -> Joints {
    // Statics directly in the base frame: joint j carries the weight of links j..7,
    // acting at their common centre of mass. Cheaper than the full recursion, and an
    // independent path the tests can hold `rnea` against.
    let frames = link_frames(q);
    let lift = -model.gravity_acceleration();
    let mut mass = 0.0;
    let mut first_moment = Vector3::zeros();
    let mut tau = [0.0; 7];
    for j in (0..7).rev() {
        let link = &model.links()[j];
        mass += link.mass;
        first_moment += (frames[j].rotation * link.com + frames[j].translation.vector) * link.mass;
        let lever = first_moment - frames[j].translation.vector * mass;
        tau[j] = (frames[j].rotation * Vector3::z()).dot(&lever.cross(&lift));
    }
    tau
}

/// Joint-space mass matrix `M(q)` (composite rigid body algorithm; symmetric positive
/// definite, Pinocchio's `crba` with the lower triangle filled in).
pub fn mass_matrix(model: &Fr3Model, q: &Joints) -> JointMatrix {
    let local = joint_transforms(q);
    // Composite body j = links j..7 welded together, in frame j: mass, first moment
    // and rotational inertia about the frame origin.
    let mut mass = [0.0; 7];
    let mut first_moment = [Vector3::zeros(); 7];
    let mut inertia = [Matrix3::zeros(); 7];
    for (j, link) in model.links().iter().enumerate() {
        mass[j] = link.mass;
        first_moment[j] = link.first_moment();
        inertia[j] = link.inertia_about_origin();
    }
    for j in (1..7).rev() {
        let r = local[j].rotation.matrix();
        let p = local[j].translation.vector;
        let h = r * first_moment[j];
        let m = mass[j];
        // Inertia about the parent origin of a body known about its own origin
        // (offset p): rotate, then the parallel-axis shift with the cross terms that
        // remain because the body's centre of mass is not at its origin.
        let shifted = r * inertia[j] * r.transpose()
            + steiner(m, &p)
            + Matrix3::identity() * (2.0 * p.dot(&h))
            - p * h.transpose()
            - h * p.transpose();
        mass[j - 1] += m;
        first_moment[j - 1] += h + p * m;
        inertia[j - 1] += shifted;
    }
    let z = Vector3::z();
    let mut mm = JointMatrix::zeros();
    for i in 0..7 {
        // Force and moment (about origin i) that a unit acceleration of joint i
        // demands from composite body i; joint j < i feels it along its own axis.
        let mut f = z.cross(&first_moment[i]);
        let mut n = inertia[i] * z;
        mm[(i, i)] = n.z;
        for j in (0..i).rev() {
            let child = &local[j + 1];
            let f_here = child.rotation * f;
            n = child.rotation * n + child.translation.vector.cross(&f_here);
            f = f_here;
            mm[(i, j)] = n.z;
            mm[(j, i)] = n.z;
        }
    }
    mm
}

/// Coriolis and centrifugal torques `C(q, dq) dq` (Pinocchio's `nonLinearEffects`
/// minus `computeGeneralizedGravity`).
pub fn coriolis(model: &Fr3Model, q: &Joints, dq: &Joints) -> Joints {
    // Zero base acceleration instead of subtracting g(q) from rnea(q, dq, 0): the same
    // quantity without the cancellation of two gravity-sized terms.
    rnea_with_base_acceleration(model, q, dq, &[0.0; 7], &Vector3::zeros())
}

/// Coriolis matrix `C(q, dq)` from the Christoffel symbols of `M(q)`, as Pinocchio's
/// `computeCoriolisMatrix`: `C dq` = [`coriolis`] and `dM/dt = C + Cᵀ`, so
/// `dM/dt - 2 C` is skew symmetric (what passivity-based controllers rely on).
///
/// Per link, `C += m Jvᵀ dJv + Jwᵀ (I dJw + B)`, with `Jv` the Jacobian of the link's
/// centre of mass, `Jw` its angular Jacobian, `I` its inertia about the centre of mass
/// (base frame) and `B = ½ ([w]x I - I [w]x - [I w]x) Jw`. The translational term is
/// already Christoffel (its `dJv` is a second derivative of one position); `B` is the
/// symmetrised gyroscopic term, needed because `dJw` is not.
pub fn coriolis_matrix(model: &Fr3Model, q: &Joints, dq: &Joints) -> JointMatrix {
    let frames = link_frames(q);
    let axis: [Vector3<f64>; 7] = frames.map(|f| f.rotation * Vector3::z());
    let origin: [Vector3<f64>; 7] = frames.map(|f| f.translation.vector);
    // Angular velocity of link k and velocity of origin k; origin k rides on link k-1.
    let mut w = [Vector3::zeros(); 7];
    let mut v = [Vector3::zeros(); 7];
    let (mut w_prev, mut v_prev, mut o_prev) =
        (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    for k in 0..7 {
        v[k] = v_prev + w_prev.cross(&(origin[k] - o_prev));
        w[k] = w_prev + axis[k] * dq[k];
        (w_prev, v_prev, o_prev) = (w[k], v[k], origin[k]);
    }
    let axis_rate: [Vector3<f64>; 7] = core::array::from_fn(|k| w[k].cross(&axis[k]));

    let mut c = JointMatrix::zeros();
    for (b, link) in model.links().iter().enumerate() {
        let r = frames[b].rotation.matrix();
        let com = r * link.com + origin[b];
        let com_velocity = v[b] + w[b].cross(&(com - origin[b]));
        let inertia = r * link.inertia * r.transpose();
        let mut jv = SMatrix::<f64, 3, 7>::zeros();
        let mut jv_rate = SMatrix::<f64, 3, 7>::zeros();
        let mut jw = SMatrix::<f64, 3, 7>::zeros();
        let mut jw_rate = SMatrix::<f64, 3, 7>::zeros();
        for k in 0..=b {
            let lever = com - origin[k];
            jv.set_column(k, &axis[k].cross(&lever));
            jv_rate.set_column(
                k,
                &(axis_rate[k].cross(&lever) + axis[k].cross(&(com_velocity - v[k]))),
            );
            jw.set_column(k, &axis[k]);
            jw_rate.set_column(k, &axis_rate[k]);
        }
        let spin = w[b].cross_matrix();
        let gyroscopic = (spin * inertia - inertia * spin - (inertia * w[b]).cross_matrix()) * 0.5;
        c += jv.transpose() * jv_rate * link.mass
            + jw.transpose() * (inertia * jw_rate + gyroscopic * jw);
    }
    c
}
