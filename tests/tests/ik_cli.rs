//! `cell ik` as users call it: JSON lines in, JSON lines out, in the documented
//! order B1C1, B1C2, B2C1, B2C2, and a precise error per bad line.

use std::io::Write;
use std::process::{Command, Stdio};

use cell_system_tests::bin;

fn run_ik(input: &str) -> (bool, Vec<serde_json::Value>) {
    let mut child = Command::new(bin("cell")).arg("ik").stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().unwrap();
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    let lines = String::from_utf8(out.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    (out.status.success(), lines)
}

#[test]
fn solves_a_pose_from_forward_kinematics_and_reports_bad_lines() {
    let q = [0.3, -0.6, 0.2, -2.0, 0.4, 1.8, 0.5];
    let pose = fr3_model::tcp_pose(&q).to_homogeneous();
    let good = serde_json::json!({"O_T_EE": pose.as_slice(), "q7": q[6], "q_actual": q}).to_string();
    let input = format!("{good}\n{{\"O_T_EE\":[1,2,3],\"q7\":0.5,\"q_actual\":[0,0,0,0,0,0,0]}}\nnot json\n{good}\n");
    let (ok, lines) = run_ik(&input);
    assert!(!ok, "a bad line makes the exit status 1");
    assert_eq!(lines.len(), 4, "one answer per input line");
    for answer in [&lines[0], &lines[3]] {
        let solutions = answer["solutions"].as_array().unwrap();
        assert_eq!(solutions.len(), 4);
        let cc: Vec<f64> = answer["case_consistent"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert!(cc.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-7), "case-consistent {cc:?} vs {q:?}");
        assert!(solutions.iter().any(|s| s.as_array().is_some_and(|s| s.iter().zip(q).all(|(a, b)| (a.as_f64().unwrap() - b).abs() < 1e-7))));
        assert!(solutions.iter().all(|s| s.is_null() || s.as_array().unwrap().len() == 7));
    }
    assert_eq!(lines[1]["error"], "line 2: O_T_EE: expected 16 numbers, got 3");
    assert!(lines[2]["error"].as_str().unwrap().starts_with("line 3: not JSON"), "{}", lines[2]);
}
