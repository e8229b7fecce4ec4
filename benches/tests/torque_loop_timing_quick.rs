//! The torque-loop timing bench in a one-second run: the real loop and cyclictest
//! both produce a full set of samples and a well-formed report. No timing thresholds.

use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_torque_loop_timing");

#[test]
fn one_second_run_reports_both_distributions() {
    if Command::new("cyclictest").arg("--help").output().is_err() {
        assert!(std::env::var_os("CI").is_none(), "cyclictest (rt-tests) is not installed; ./dev test installs it");
        eprintln!("SKIPPED: cyclictest not installed (apt-get install rt-tests)");
        return;
    }
    let out = Command::new(EXE).args(["--seconds", "1", "--json"]).output().expect("running the bench");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON line");
    assert_eq!(report["ticks"], 1000);
    assert_eq!(report["loop_compute"]["count"], 1000);
    assert_eq!(report["loop_lateness"]["count"], 1000);
    for key in ["median_us", "p99_us", "p999_us", "max_us"] {
        assert!(report["loop_compute"][key].as_f64().unwrap() >= 0.0, "{report}");
        assert!(report["cyclictest"][key].as_f64().is_some(), "{report}");
    }
    assert!(report["lateness_p99_over_cyclictest_p99"].as_f64().unwrap() > 0.0);
    assert!(report["trajectories_completed"].as_u64().is_some());
}
