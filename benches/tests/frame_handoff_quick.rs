//! The real two-process measurement in a tiny configuration. Checks structure and
//! correctness only (every frame received once, in order, validated, right content);
//! no timing thresholds, the machines are noisy.

use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use cell_benches::cases::{SizeCase, SizeName};
use cell_benches::{run_case, HandoffConfig, RunContext, Transport};

const EXE: &str = env!("CARGO_BIN_EXE_frame_handoff");

fn tiny() -> HandoffConfig {
    HandoffConfig {
        child_exe: PathBuf::from(EXE),
        messages: 5,
        warmup: 2,
        period: Duration::from_millis(20),
    }
}

#[test]
fn every_transport_delivers_every_frame_validated() {
    use cell_ipc::iceoryx2::prelude::{set_log_level, LogLevel};
    set_log_level(LogLevel::Error); // no "no config file" warning
    let ctx = RunContext::new().expect("iceoryx2 node");
    let case = SizeCase::new(SizeName::OneMb).unwrap();
    let config = tiny();
    for transport in Transport::ALL {
        let r = run_case(&ctx, &config, &case, transport)
            .unwrap_or_else(|e| panic!("{transport}: {e:#}"));
        assert_eq!(r.transport, transport);
        assert_eq!(r.report.transport, transport.name());
        assert_eq!(r.report.expected, 7);
        assert_eq!(
            r.report.sequences,
            (0..7).collect::<Vec<u64>>(),
            "{transport}: sequence incomplete"
        );
        assert_eq!(r.report.latencies_ns.len(), 7);
        assert_eq!(
            r.report.rejected, 0,
            "{transport}: {:?}",
            r.report.first_rejection
        );
        assert_eq!(r.report.content_mismatches, 0, "{transport}");
        assert_eq!(r.report.stop_reason, "complete");
        assert_eq!(r.summary.count, 5, "warm-up messages are left out");
        let s = r.summary;
        assert!(
            s.min_us <= s.median_us && s.median_us <= s.p99_us && s.p99_us <= s.max_us,
            "{s:?}"
        );
        assert_eq!(r.publisher_side.is_some(), transport != Transport::Uds);
    }
}

#[test]
fn binary_prints_table_and_a_json_last_line() {
    let out = Command::new(EXE)
        .args([
            "--json",
            "--messages",
            "5",
            "--warmup",
            "2",
            "--sizes",
            "1mb",
        ])
        .output()
        .expect("run frame_handoff");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "status {}\nstdout:\n{stdout}\nstderr:\n{stderr}",
        out.status
    );
    assert!(
        stdout.contains("uds/iox2") && stdout.contains("1003520"),
        "{stdout}"
    );

    let last = stdout.lines().last().expect("some output");
    let v: serde_json::Value = serde_json::from_str(last).expect("last line is JSON");
    assert!(
        v["machine"]["nproc"].as_u64().is_some_and(|n| n >= 1),
        "{v}"
    );
    assert!(
        v["command"].as_str().is_some_and(|c| c.contains("--json")),
        "{v}"
    );
    let results = v["results"].as_array().expect("results");
    assert_eq!(results.len(), 3);
    let mut transports: Vec<&str> = results
        .iter()
        .map(|r| r["transport"].as_str().unwrap())
        .collect();
    transports.sort_unstable();
    assert_eq!(transports, ["iceoryx2", "iceoryx2-poll", "uds"]);
    for r in results {
        assert_eq!(r["payload_bytes"], 1_003_520);
        assert_eq!(r["messages"], 5);
        for key in ["median_us", "p99_us", "max_us"] {
            assert!(r[key].as_f64().is_some_and(|x| x >= 0.0), "{key} in {r}");
        }
    }
    let ratios = v["ratios"].as_array().expect("ratios");
    assert_eq!(ratios.len(), 1);
    for key in ["uds_median_over_iceoryx2_median", "uds_median_over_iceoryx2_poll_median"] {
        assert!(ratios[0][key].as_f64().is_some_and(|x| x > 0.0), "{key} in {}", ratios[0]);
    }
}

#[test]
fn child_in_a_bad_environment_fails_with_a_message_not_a_panic() {
    let out = Command::new(EXE)
        .args([
            "handoff-child",
            "--transport",
            "uds",
            "--width",
            "64",
            "--height",
            "64",
            "--count",
            "1",
        ])
        .args(["--socket", "/nonexistent-dir/frame_handoff.sock"])
        .output()
        .expect("run frame_handoff");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("error") && stderr.contains("/nonexistent-dir/frame_handoff.sock"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}
