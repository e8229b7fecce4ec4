//! `cell eval elo` on judgements drawn from known strengths (the ranking comes
//! back) and on bad files (header, result, unknown model: each named with its line).

use cell_system_tests::run_cell;
use serde_json::Value;

#[test]
fn elo_recovers_the_ranking_of_synthetic_judgements() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("judgements.csv");
    // Strengths 6dof 1.2 > 3dof 0.3 > heuristic -0.8; 600 judgements from a fixed sequence.
    let strengths: [(&str, f64); 3] = [("cedirnet_6dof", 1.2), ("cedirnet_3dof", 0.3), ("heuristic", -0.8)];
    let mut rng = 0x2545F4914F6CDD1Du64;
    let mut csv = String::from("model_a,model_b,result\n");
    for i in 0..600 {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        let u = (rng >> 11) as f64 / (1u64 << 53) as f64;
        let (a, b) = (strengths[i % 3], strengths[(i + 1 + i / 3 % 2) % 3]);
        let p: f64 = 1.0 / (1.0 + (b.1 - a.1).exp());
        let result = if (u - p).abs() < 0.03 { "tie" } else if u < p { "a" } else { "b" };
        csv.push_str(&format!("{},{},{result}\n", a.0, b.0));
    }
    std::fs::write(&path, csv).unwrap();
    let out = run_cell(&["eval", "elo", path.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: Value = serde_json::from_slice(&out.stdout).unwrap();
    let order: Vec<&str> = r["models"].as_array().unwrap().iter().map(|m| m["model"].as_str().unwrap()).collect();
    assert_eq!(order, ["cedirnet_6dof", "cedirnet_3dof", "heuristic"]);
    let best = &r["models"][0]["strength"];
    assert!(best["elo_95"][0].as_f64().unwrap() < best["elo"].as_f64().unwrap());
    assert_eq!(r["judgements"], 600);
}

#[test]
fn bad_judgement_files_are_named_with_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let cases = [
        (write("header.csv", "a,b,c\nx,y,a\n"), vec![], "header.csv:1"),
        (write("result.csv", "model_a,model_b,result\nx,y,draw\n"), vec![], "result.csv:2: result `draw`"),
        (write("unknown.csv", "model_a,model_b,result\nx,y,a\nx,z,b\n"), vec!["--models", "x,y"], "unknown.csv:3: unknown model `z`"),
        (write("empty.csv", "model_a,model_b,result\n"), vec![], "no judgements"),
    ];
    for (path, extra, expected) in cases {
        let mut args = vec!["eval", "elo", path.to_str().unwrap()];
        args.extend(extra);
        let out = run_cell(&args);
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && e.contains(expected), "{expected}: {e}");
    }
}
