//! fr3_model against Pinocchio (PyPI `pin`) on the same `fr3.urdf`.
//!
//! Random `(q, dq, ddq)` inside the FR3 limits go as JSON to
//! `tests/pinocchio_reference.py`, which answers with Pinocchio's RNEA, gravity, mass
//! matrix, Coriolis terms, placements and Jacobians; every value must agree to
//! `|a - b| <= 1e-9 max(1, |b|)`. Without Pinocchio the test is skipped, except under
//! `CI`, where it fails.

use fr3_model::limits::{DDQ_MAX, DQ_MAX, Q_LOWER, Q_UPPER};
use fr3_model::{Fr3Model, Joints};
use nalgebra::{Isometry3, SMatrix};
use serde_json::{json, Value};
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

const SAMPLES: usize = 50;
const SEED: u64 = 0x00f3_2024_c10f;
const REL_TOL: f64 = 1e-9;
/// Exit status of the script when `import pinocchio` fails.
const NO_PINOCCHIO: i32 = 3;



struct Sample {
    q: Joints,
    dq: Joints,
    ddq: Joints,
}

fn samples() -> Vec<Sample> {
    let mut rng = seeded_rng::SplitMix64::new(SEED);
    let neg = |v: &Joints| v.map(|x| -x);
    (0..SAMPLES)
        .map(|_| Sample {
            q: rng.joints(&Q_LOWER, &Q_UPPER),
            dq: rng.joints(&neg(&DQ_MAX), &DQ_MAX),
            ddq: rng.joints(&neg(&DDQ_MAX), &DDQ_MAX),
        })
        .collect()
}

/// Pinocchio's answer, or `None` when Pinocchio is unavailable outside CI.
fn pinocchio_reference(samples: &[Sample]) -> Option<Value> {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/pinocchio_reference.py");
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/fr3/fr3.urdf"
    );
    assert!(Path::new(urdf).is_file(), "missing {urdf}");
    let request = json!({
        "samples": samples.iter().map(|s| json!({"q": s.q, "dq": s.dq, "ddq": s.ddq})).collect::<Vec<_>>()
    });
    let unavailable = |why: String| {
        if std::env::var_os("CI").is_some() {
            panic!("{why}; the Pinocchio reference test needs it in CI: run `pip install pin`");
        }
        // Straight to stderr: libtest swallows `eprintln!` of passing tests, and a skip
        // must be visible.
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED pinocchio_reference: {why} (install with `pip install pin`)"
        );
        None
    };
    let mut child = match Command::new("python3")
        .arg(script)
        .arg(urdf)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
    {
        Ok(child) => child,
        Err(err) => return unavailable(format!("cannot start python3: {err}")),
    };
    child
        .stdin
        .take()
        .expect("stdin is piped")
        .write_all(request.to_string().as_bytes())
        .expect("write samples to the reference script");
    let output = child
        .wait_with_output()
        .expect("wait for the reference script");
    let stderr = String::from_utf8_lossy(&output.stderr);
    if output.status.code() == Some(NO_PINOCCHIO) {
        return unavailable(stderr.trim().to_string());
    }
    assert!(
        output.status.success(),
        "pinocchio_reference.py failed ({}):\n{stderr}",
        output.status
    );
    Some(serde_json::from_slice(&output.stdout).expect("reference output is JSON"))
}

/// Largest discrepancies seen, for the report at the end.
#[derive(Default)]
struct Worst {
    abs: f64,
    rel: f64,
    what: String,
}

impl Worst {
    fn check(&mut self, what: &str, sample: usize, got: &[f64], want: &[f64]) {
        assert_eq!(got.len(), want.len(), "{what}: length");
        for (k, (a, b)) in got.iter().zip(want).enumerate() {
            let err = (a - b).abs();
            let scaled = err / b.abs().max(1.0);
            assert!(
                scaled <= REL_TOL,
                "sample {sample} {what}[{k}]: fr3_model {a:e} vs Pinocchio {b:e} (|diff| {err:e})"
            );
            if scaled > self.rel {
                self.rel = scaled;
                self.what = format!("{what}[{k}] sample {sample}");
            }
            self.abs = self.abs.max(err);
        }
    }
}

fn flat(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(items) => items.iter().flat_map(flat).collect(),
        Value::Number(n) => vec![n.as_f64().expect("finite number")],
        other => panic!("unexpected JSON {other}"),
    }
}

/// Row-major entries, the layout of the numpy `tolist()` on the other side.
fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<f64> {
    (0..R)
        .flat_map(|r| (0..C).map(move |c| m[(r, c)]))
        .collect()
}

fn pose(p: &Isometry3<f64>) -> Vec<f64> {
    rows(&p.to_homogeneous())
}

#[test]
fn agrees_with_pinocchio() {
    let samples = samples();
    let Some(reference) = pinocchio_reference(&samples) else {
        return;
    };
    let arm = Fr3Model::arm_only();
    let hand = Fr3Model::with_franka_hand();
    let mut worst = Worst::default();

    // The const table must be exactly what Pinocchio read from the URDF.
    let inertias = reference["inertias"].as_array().expect("inertias");
    for (j, (ours, theirs)) in arm.links().iter().zip(inertias).enumerate() {
        let name = format!("link{} inertial", j + 1);
        worst.check(
            &name,
            0,
            &[ours.mass],
            &[theirs["mass"].as_f64().expect("mass")],
        );
        worst.check(&name, 0, ours.com.as_slice(), &flat(&theirs["com"]));
        worst.check(&name, 0, &rows(&ours.inertia), &flat(&theirs["inertia"]));
    }

    let answers = reference["samples"].as_array().expect("samples");
    assert_eq!(answers.len(), samples.len());
    for (i, (s, r)) in samples.iter().zip(answers).enumerate() {
        let (q, dq, ddq) = (&s.q, &s.dq, &s.ddq);
        worst.check("rnea", i, &arm.rnea(q, dq, ddq), &flat(&r["rnea"]));
        worst.check("gravity", i, &arm.gravity(q), &flat(&r["gravity"]));
        worst.check(
            "mass_matrix",
            i,
            &rows(&arm.mass_matrix(q)),
            &flat(&r["mass_matrix"]),
        );
        worst.check("coriolis", i, &arm.coriolis(q, dq), &flat(&r["coriolis"]));
        worst.check(
            "coriolis_matrix",
            i,
            &rows(&arm.coriolis_matrix(q, dq)),
            &flat(&r["coriolis_matrix"]),
        );

        let fk = fr3_model::forward_kinematics(q);
        for (j, link) in fk.links.iter().enumerate() {
            worst.check(
                &format!("link{} pose", j + 1),
                i,
                &pose(link),
                &flat(&r["links"][j]),
            );
        }
        worst.check(
            "flange pose (fk)",
            i,
            &pose(&fk.flange),
            &flat(&r["flange_pose"]),
        );
        worst.check("tcp pose (fk)", i, &pose(&fk.tcp), &flat(&r["tcp_pose"]));
        worst.check(
            "flange_pose",
            i,
            &pose(&fr3_model::flange_pose(q)),
            &flat(&r["flange_pose"]),
        );
        worst.check(
            "tcp_pose",
            i,
            &pose(&fr3_model::tcp_pose(q)),
            &flat(&r["tcp_pose"]),
        );
        worst.check(
            "flange_jacobian",
            i,
            &rows(&fr3_model::flange_jacobian(q)),
            &flat(&r["flange_jacobian"]),
        );
        worst.check(
            "tcp_jacobian",
            i,
            &rows(&fr3_model::tcp_jacobian(q)),
            &flat(&r["tcp_jacobian"]),
        );

        worst.check(
            "hand rnea",
            i,
            &hand.rnea(q, dq, ddq),
            &flat(&r["hand_rnea"]),
        );
        worst.check(
            "hand gravity",
            i,
            &hand.gravity(q),
            &flat(&r["hand_gravity"]),
        );
        worst.check(
            "hand mass_matrix",
            i,
            &rows(&hand.mass_matrix(q)),
            &flat(&r["hand_mass_matrix"]),
        );
    }
    eprintln!(
        "fr3_model vs Pinocchio {} on {} samples: max |diff| {:e}, max |diff|/max(1,|ref|) {:e} ({})",
        reference["pinocchio"].as_str().unwrap_or("?"),
        samples.len(),
        worst.abs,
        worst.rel,
        worst.what
    );
}
