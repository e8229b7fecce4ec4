//! `cell eval summary` on run directories written here with known coverages (two
//! policies, two items, one failed grasp): the means, intervals, success rates and
//! Welch's test against scipy's figures for the same numbers, the two PNG plots, and
//! the errors for an empty run directory, an unnamed policy, a coverage file
//! without coverage and an unknown policy to compare.

use std::path::{Path, PathBuf};

use cell_system_tests::run_cell;
use serde_json::{json, Value};

/// A finished `cell demo` run directory: report.json plus trial_NNN/coverage.json.
fn write_run(
    root: &Path,
    name: &str,
    policy: Option<&str>,
    trials: &[(&str, bool, Option<f64>)],
) -> PathBuf {
    let dir = root.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let mut reports = Vec::new();
    for (k, (item, grasped, coverage)) in trials.iter().enumerate() {
        let number = k + 1;
        let steps = json!([
            { "step": "setup", "ok": true },
            { "step": "grasp", "ok": true },
            { "step": "close_gripper", "ok": grasped },
        ]);
        reports.push(json!({ "trial": number, "item": item, "outcome": if *grasped { "succeeded" } else { "failed" }, "steps": steps }));
        if let Some(c) = coverage {
            let trial_dir = dir.join(format!("trial_{number:03}"));
            std::fs::create_dir_all(&trial_dir).unwrap();
            let doc = json!({ "competition": { "coverage": c }, "paper": { "coverage": c * 0.9 } });
            std::fs::write(trial_dir.join("coverage.json"), doc.to_string()).unwrap();
        }
    }
    let mut report = json!({ "trials": reports });
    if let Some(p) = policy {
        report["policy"] = json!(p);
    }
    std::fs::write(dir.join("report.json"), report.to_string()).unwrap();
    dir
}

fn close(v: &Value, expected: f64, tol: f64) -> bool {
    v.as_f64().is_some_and(|x| (x - expected).abs() <= tol)
}

#[test]
fn summary_reports_known_statistics_and_draws_the_plots() {
    let root = tempfile::tempdir().unwrap();
    let a = write_run(
        root.path(),
        "a",
        Some("cedirnet_6dof"),
        &[
            ("towel", true, Some(0.62)),
            ("towel", true, Some(0.71)),
            ("towel", true, Some(0.55)),
            ("towel", true, Some(0.68)),
            ("tshirt", true, Some(0.48)),
            ("tshirt", true, Some(0.52)),
            ("tshirt", true, Some(0.40)),
            ("tshirt", false, Some(0.30)),
        ],
    );
    let b = write_run(
        root.path(),
        "b",
        None,
        &[
            ("towel", true, Some(0.50)),
            ("towel", true, Some(0.45)),
            ("towel", true, Some(0.58)),
            ("towel", true, Some(0.41)),
            ("tshirt", true, Some(0.35)),
            ("tshirt", true, Some(0.42)),
            ("tshirt", true, Some(0.30)),
            ("tshirt", true, None),
        ],
    );
    let plots = root.path().join("plots");
    let labelled_b = format!("heuristic={}", b.display());
    let out = run_cell(&[
        "eval",
        "summary",
        a.to_str().unwrap(),
        &labelled_b,
        "--compare",
        "cedirnet_6dof",
        "heuristic",
        "--plots",
        plots.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let r: Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();

    // Reference figures: numpy/scipy 1.17.1 on the same coverages.
    let overall = &r["policies"]["cedirnet_6dof"]["overall"];
    assert_eq!(overall["trials"], 8);
    assert!(
        close(&overall["coverage"]["mean"], 0.5325, 1e-9),
        "{overall}"
    );
    assert!(
        close(&overall["coverage"]["ci95"][0], 0.416_077_2, 1e-6)
            && close(&overall["coverage"]["ci95"][1], 0.648_922_8, 1e-6),
        "{overall}"
    );
    assert_eq!(overall["grasp_success"]["successes"], 7);
    assert!(
        close(&overall["grasp_success"]["ci95"][0], 0.529_111_8, 1e-6)
            && close(&overall["grasp_success"]["ci95"][1], 0.977_582_5, 1e-6)
    );
    // The failed grasp's coverage counts in "coverage", not over successful grasps.
    assert_eq!(overall["coverage_successful_grasps"]["n"], 7);
    let towel = &r["policies"]["cedirnet_6dof"]["items"]["towel"]["coverage"];
    assert!(
        close(&towel["mean"], 0.64, 1e-9)
            && close(&towel["ci95"][0], 0.527_483_5, 1e-6)
            && close(&towel["ci95"][1], 0.752_516_5, 1e-6),
        "{towel}"
    );
    // The unmeasured trial counts for grasp success only.
    let heuristic = &r["policies"]["heuristic"]["overall"];
    assert_eq!(heuristic["trials"], 8);
    assert_eq!(heuristic["coverage"]["n"], 7);
    let welch = &r["compare"]["coverage"];
    assert!(
        close(&welch["t"], 1.695_970, 1e-5)
            && close(&welch["df"], 12.228_806, 1e-5)
            && close(&welch["p_value"], 0.115_179, 1e-5),
        "{welch}"
    );
    assert!(r["compare"]["per_item"]["towel"]["p_value"].is_number());

    for name in ["coverage_by_item.png", "coverage_by_policy.png"] {
        let image = image::open(plots.join(name)).unwrap().into_rgb8();
        assert_eq!(image.dimensions(), (1200, 700), "{name}");
        // Both policies' colours (the first two of the palette) are drawn.
        for colour in [[31u8, 119, 180], [255, 127, 14]] {
            let near = image
                .pixels()
                .filter(|p| p.0.iter().zip(colour).all(|(a, b)| a.abs_diff(b) < 40))
                .count();
            assert!(near > 50, "{name}: {near} pixels near {colour:?}");
        }
    }

    // The paper's measure reads the other coverage.
    let out = run_cell(&[
        "eval",
        "summary",
        a.to_str().unwrap(),
        "--measure",
        "paper",
        "--json",
    ]);
    let r: Value =
        serde_json::from_str(String::from_utf8_lossy(&out.stdout).lines().last().unwrap()).unwrap();
    assert!(close(
        &r["policies"]["cedirnet_6dof"]["overall"]["coverage"]["mean"],
        0.5325 * 0.9,
        1e-9
    ));

    // The table names each policy and item.
    let out = run_cell(&["eval", "summary", a.to_str().unwrap(), &labelled_b]);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        table.contains("cedirnet_6dof")
            && table.contains("heuristic")
            && table.contains("tshirt")
            && table.contains("7/8"),
        "{table}"
    );
}

#[test]
fn bad_run_directories_are_named() {
    let root = tempfile::tempdir().unwrap();
    let empty = root.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let unnamed = write_run(root.path(), "unnamed", None, &[("towel", true, Some(0.5))]);
    let a = write_run(
        root.path(),
        "a",
        Some("cedirnet_6dof"),
        &[("towel", true, Some(0.5)), ("towel", true, Some(0.6))],
    );
    let no_coverage = write_run(root.path(), "nocov", Some("x"), &[("towel", true, None)]);
    std::fs::create_dir_all(no_coverage.join("trial_001")).unwrap();
    std::fs::write(
        no_coverage.join("trial_001/coverage.json"),
        r#"{"competition": {"coverage": null}}"#,
    )
    .unwrap();
    let cases: Vec<(Vec<String>, String)> = vec![
        (
            vec![empty.display().to_string()],
            format!("{}: no report.json", empty.display()),
        ),
        (
            vec![unnamed.display().to_string()],
            "no `policy`".to_owned(),
        ),
        (
            vec![no_coverage.display().to_string()],
            "trial_001/coverage.json: no `competition.coverage`".to_owned(),
        ),
        (
            vec![
                a.display().to_string(),
                "--compare".into(),
                "cedirnet_6dof".into(),
                "other".into(),
            ],
            "no policy `other` in the runs (they have cedirnet_6dof)".to_owned(),
        ),
    ];
    for (args, expected) in cases {
        let mut argv = vec!["eval", "summary"];
        argv.extend(args.iter().map(String::as_str));
        let out = run_cell(&argv);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && stderr.contains(&expected),
            "{args:?}: {stderr}"
        );
    }
}
