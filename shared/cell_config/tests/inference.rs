//! `[inference]` and `[trial]`: the shipped values and precise errors for bad ones.

mod common;
use common::{edited, line_of, only_error, FILE};

#[test]
fn shipped_inference_settings() {
    let c = cell_config::load_embedded_default().unwrap().config;
    let i = &c.inference;
    assert_eq!(i.execution_provider, "cpu");
    assert_eq!((i.max_candidates, i.depth_window_px, i.intra_threads), (64, 5, 1));
    assert_eq!(i.peak_threshold, None);
    assert_eq!(i.depth_range_m, [0.2, 5.0]);
}

#[test]
fn bad_values_are_named_with_their_line() {
    let text = edited("depth_window_px = 5", "depth_window_px = 4");
    let e = only_error(&text);
    assert_eq!(
        e.to_string(),
        format!("{FILE}:{}: inference.depth_window_px = 4: expected an odd number of pixels in 1..=31", line_of(&text, "depth_window_px = 4"))
    );
    let e = only_error(&edited("execution_provider = \"cpu\"", "execution_provider = \"gpu\""));
    assert_eq!(e.key, "inference.execution_provider");
    assert!(e.message.contains("\"gpu\": expected \"cpu\", \"cuda\""), "{}", e.message);
    let e = only_error(&edited("depth_range_m = [0.2, 5.0]", "depth_range_m = [5.0, 0.2]"));
    assert!(e.message.contains("0.05 <= min < max <= 20"), "{}", e.message);
    let e = only_error(&edited("# peak_threshold = 0.01", "peak_threshold = -1.0"));
    assert_eq!(e.key, "inference.peak_threshold");
    let e = only_error(&edited("max_candidates = 64", "max_candidates = 65"));
    assert_eq!(e.key, "inference.max_candidates");
    let e = only_error(&edited("dense_model = \"../models/cedirnet_atto_synthetic.onnx\"", "dense_model = \"\""));
    assert_eq!(e.key, "inference.dense_model");
}

#[test]
fn gpu_providers_are_accepted() {
    for provider in ["cuda", "cuda:1", "tensorrt:0", "trt"] {
        let text = edited("execution_provider = \"cpu\"", &format!("execution_provider = \"{provider}\""));
        cell_config::parse_str(&text, FILE, std::path::Path::new(".")).unwrap_or_else(|e| panic!("{provider}: {e}"));
    }
}

#[test]
fn trial_timeouts_are_shipped_and_checked() {
    let c = cell_config::load_embedded_default().unwrap().config;
    assert_eq!((c.trial.grasp_timeout_ms, c.trial.close_gripper_timeout_ms), (120_000, 5_000));
    let text = edited("stretch_timeout_ms = 60000", "stretch_timeout_ms = 50");
    let e = only_error(&text);
    assert_eq!(
        e.to_string(),
        format!("{FILE}:{}: trial.stretch_timeout_ms = 50: expected 100..=600000 (milliseconds)", line_of(&text, "stretch_timeout_ms = 50"))
    );
}

#[test]
fn grasp_policies_are_shipped_and_checked() {
    let c = cell_config::load_embedded_default().unwrap().config;
    assert_eq!(c.inference.policy, cell_config::GraspPolicy::Cedirnet6dof);
    assert_eq!(c.inference.point_cloud, cell_config::PointCloudPolicyConfig::default());
    for policy in cell_config::GraspPolicy::ALL {
        let text = edited("policy = \"cedirnet_6dof\"", &format!("policy = \"{}\"", policy.name()));
        let parsed = cell_config::parse_str(&text, FILE, std::path::Path::new(".")).unwrap_or_else(|e| panic!("{}: {e}", policy.name()));
        assert_eq!(parsed.config.inference.policy, policy);
        assert_eq!(policy.name().parse::<cell_config::GraspPolicy>(), Ok(policy));
    }
    let text = edited("policy = \"cedirnet_6dof\"", "policy = \"random\"");
    let e = only_error(&text);
    assert_eq!(e.key, "inference.policy");
    assert!(e.to_string().contains(&format!(":{}:", line_of(&text, "policy = \"random\""))) && e.message.contains("point_cloud_heuristic"), "{e}");
    assert!("random".parse::<cell_config::GraspPolicy>().unwrap_err().contains("expected one of cedirnet_6dof, cedirnet_3dof_baseline, point_cloud_heuristic"));
    let text = edited("edge_variation = 0.05", "edge_variation = 0.5");
    let e = only_error(&text);
    assert_eq!(
        e.to_string(),
        format!("{FILE}:{}: inference.point_cloud.edge_variation = 0.5: expected 0.001..=0.333 (surface variation)", line_of(&text, "edge_variation = 0.5"))
    );
    let e = only_error(&edited("approach = \"horizontal_normal\"", "approach = \"sideways\""));
    assert_eq!(e.key, "inference.point_cloud.approach");
    let e = only_error(&edited("1..=16.\npixel_stride = 4", "1..=16.\npixel_stride = 0"));
    assert_eq!(e.key, "inference.point_cloud.pixel_stride");
}
