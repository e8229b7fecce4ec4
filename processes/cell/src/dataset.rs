use std::path::Path;
use std::process::ExitCode;

pub fn inspect(dir: &Path, json: bool) -> anyhow::Result<ExitCode> {
    let report = icra_dataset::inspect(dir)?;
    if json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!("sample        {}", report.sample);
        println!("image size    {} x {}", report.image_size[0], report.image_size[1]);
        match report.grasp_pixel {
            Some([u, v]) => println!("grasp pixel   ({u:.2}, {v:.2})"),
            None => println!("grasp pixel   (no grasp annotation)"),
        }
        if let Some(pose) = &report.grasp_pose_camera {
            let [x, y, z] = pose.position;
            let [r, p, w] = pose.euler_xyz;
            println!("grasp camera  position ({x:.4}, {y:.4}, {z:.4}) m, euler xyz ({r:.4}, {p:.4}, {w:.4}) rad");
        }
        let [x0, y0, x1, y1] = report.crop;
        println!("crop          x {x0}..{x1}, y {y0}..{y1} (robot-aware model input)");
        println!("missing       {}", if report.missing_files.is_empty() { "none".to_owned() } else { report.missing_files.join(", ") });
    }
    Ok(ExitCode::SUCCESS)
}

/// Exit code 1 when any problem was found, so scripts can gate on it.
pub fn check(root: &Path, json: bool) -> anyhow::Result<ExitCode> {
    let report = icra_dataset::check_dataset(root)?;
    if json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        for problem in &report.problems {
            println!("{}: {}", problem.file, problem.reason);
        }
        println!("{} of {} samples ok, {} problems", report.samples_ok, report.samples, report.problems.len());
    }
    Ok(if report.problems.is_empty() { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}
