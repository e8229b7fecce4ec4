//! `cell`: runs and inspects a cloth-unfolding cell.

mod arm;
mod candidates;
mod coverage;
mod dataset;
mod demo;
mod eval_elo;
mod eval_plots;
mod eval_summary;
mod detect;
mod detection_overlay;
mod ik;
mod judge;
mod judge_log;
mod judge_pairs;
mod judge_server;
mod judge_sources;
mod down;
mod holding_arm;
mod live_view;
mod plan;
mod recorder;
mod reload;
mod runs;
mod status;
mod trial_arm_moves;
mod trial_locator;
mod trial_runner;
mod up;

use std::path::PathBuf;
use std::process::ExitCode;

use cell_contract::{ArmCommandKind, ArmId};
use cell_process::ProcessArgs;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "cell", about = "Run and inspect a dual-arm cloth-unfolding cell")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Start the cell's processes and supervise them until Ctrl-C or `cell down`.
    Up {
        #[command(flatten)]
        process: ProcessArgs,
        /// Simulated arms (the only backend of this build).
        #[arg(long)]
        sim: bool,
        /// No live view on stdout (for services and tests; logs still go to stderr).
        #[arg(long)]
        quiet: bool,
        /// Record the run for the Rerun viewer: camera, crop, fields, candidates, the
        /// chosen grasp, both arms (docs/recording.md); `rerun FILE.rrd` opens it.
        #[arg(long, value_name = "FILE.rrd")]
        record: Option<PathBuf>,
    },
    /// Run N unfolding trials on the simulated cell (the embedded default: replay camera
    /// on the shared samples, the shipped models, simulated arms), print each step and
    /// a summary, and write the run directory (record, grasps, report).
    Demo {
        #[command(flatten)]
        process: ProcessArgs,
        #[arg(long, default_value_t = 3)]
        trials: u32,
        /// Print the report as one JSON object on the last line.
        #[arg(long)]
        json: bool,
        /// Where run directories are created.
        #[arg(long, default_value = "runs")]
        runs_dir: PathBuf,
        /// The cloth item of these trials, as `cell eval summary` groups them.
        #[arg(long, default_value = "simulated_cloth")]
        item: String,
        /// Record the run for the Rerun viewer: camera, crop, fields, candidates, the
        /// chosen grasp, both arms, the trials' steps (docs/recording.md); `rerun FILE.rrd` opens it.
        #[arg(long, value_name = "FILE.rrd")]
        record: Option<PathBuf>,
    },
    /// A running cell takes its description again: validated here (an invalid value
    /// is named, the cell untouched), then every process but the torque loops restarts with it.
    Reload {
        #[command(flatten)]
        process: ProcessArgs,
    },
    /// Ask a running cell's supervisor to shut the cell down.
    Down {
        #[arg(long, default_value = cell_contract::DEFAULT_CELL_NAME)]
        name: String,
    },
    /// Show processes, services and arms of a running cell.
    Status {
        #[arg(long, default_value = cell_contract::DEFAULT_CELL_NAME)]
        name: String,
        #[arg(long)]
        json: bool,
    },
    /// Operate the arms of a running cell (state, move, stop, clear, gripper, stretch).
    Arm {
        #[command(flatten)]
        process: ProcessArgs,
        #[command(subcommand)]
        command: ArmCommand,
    },
    /// FR3 analytical IK on JSON lines (stdin → stdout): {"O_T_EE":[16, column-major],"q7":..,"q_actual":[7]}.
    Ik,
    /// Plan one arm motion to a TCP pose in the configured world and print it as JSON
    /// (waypoints, duration, limit usage) or the reason there is none.
    Plan {
        #[command(flatten)]
        process: ProcessArgs,
        /// The arm that moves (default right, the grasping arm).
        #[arg(long, value_parser = arm_name, default_value = "right")]
        arm: ArmId,
        /// Start configuration, seven comma-separated joint angles in radians
        /// (default: the arm's q_start).
        #[arg(long, allow_hyphen_values = true)]
        from: Option<String>,
        /// Goal TCP pose: {"position":[x,y,z],"euler_xyz":[r,p,y]} in the world, or
        /// {"O_T_EE":[16 numbers, column-major]} in the arm's base frame.
        #[arg(long)]
        to_pose: String,
        /// Add the benchmark scene's hanging sheet (40 x 55 cm) as the cloth.
        #[arg(long)]
        sheet: bool,
    },
    /// Publish the annotated grasps of ICRA-format samples as grasp candidates (as
    /// the inference process would), for the planner to run Algorithm 1 on.
    Candidates {
        #[arg(long, default_value = cell_contract::DEFAULT_CELL_NAME)]
        name: String,
        /// Dataset directory (sample_NNNNNN/ folders) or one sample.
        #[arg(long)]
        dataset: PathBuf,
        /// Milliseconds between two lists.
        #[arg(long, default_value_t = 300)]
        period_ms: u64,
        /// Stop after this many lists (default: until Ctrl-C).
        #[arg(long)]
        count: Option<u64>,
    },
    /// Run the grasp model offline on one sample directory or image, as the inference
    /// process does, and print the robot-aware crop and the candidates (pixel,
    /// confidence, pose in the camera and the world).
    Detect {
        #[command(flatten)]
        process: ProcessArgs,
        /// An ICRA-format sample directory, or an image (PNG/JPEG) of the configured camera.
        input: PathBuf,
        /// Depth map (float32 TIFF, metres, aligned to the image) instead of the
        /// sample's own or the synthetic plane.
        #[arg(long)]
        depth: Option<PathBuf>,
        /// Dense model (.onnx) or its card (.card.json); default `[inference].dense_model`.
        #[arg(long)]
        model: Option<PathBuf>,
        #[arg(long)]
        json: bool,
        /// Write the image with the crop and each candidate's point and axes drawn.
        #[arg(long)]
        overlay: Option<PathBuf>,
    },
    /// The cloth's area in a result observation (competition and paper definitions)
    /// and its coverage against the item's reference.
    Coverage {
        /// An observation directory (camera_intrinsics.json, depth_map.tiff).
        observation: PathBuf,
        /// Cloth mask of the left image (PNG, nonzero = cloth).
        #[arg(long)]
        mask: PathBuf,
        /// Cloth mask of the right image: the paper's area averages both.
        #[arg(long)]
        mask_right: Option<PathBuf>,
        /// Distance of the paper's pixel area, metres (default: the mask's mean depth).
        #[arg(long)]
        distance_m: Option<f64>,
        /// The `cell coverage --json` output for the item stretched by hand.
        #[arg(long, conflicts_with = "reference_area_m2")]
        reference: Option<PathBuf>,
        /// The reference area instead, square metres (both definitions).
        #[arg(long)]
        reference_area_m2: Option<f64>,
        /// Also write the result as this trial's coverage.json (a `cell demo` run's
        /// trial_NNN directory), where `cell eval summary` reads it.
        #[arg(long)]
        trial: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Evaluation of unfolding results.
    Eval {
        #[command(subcommand)]
        command: EvalCommand,
    },
    /// Blind pairwise judging of models' predicted grasps in a local web page, into
    /// the CSV `cell eval elo` fits.
    Judge {
        #[command(subcommand)]
        command: judge::JudgeCommand,
    },
    /// The records of `cell demo` runs, read back from their trials.jsonl.
    Runs {
        #[command(subcommand)]
        command: RunsCommand,
    },
    /// The benchmark set (frame hand-off, torque loop, detection, IK, planning): one
    /// line per bench, the whole report as JSON with --json (runs `cell_bench`).
    Bench {
        /// `cell_bench`'s own arguments: [--quick] [--json] [--out FILE].
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// ICRA 2024 dataset tools.
    Dataset {
        #[command(subcommand)]
        command: DatasetCommand,
    },
}

#[derive(Subcommand)]
enum ArmCommand {
    /// Print the arm's latest state as JSON.
    State { #[arg(long, value_parser = arm_name)] arm: ArmId },
    /// Move to a joint configuration (rest to rest, quintic), acting as the planner.
    Move {
        #[arg(long, value_parser = arm_name)]
        arm: ArmId,
        /// Seven joint angles, radians, comma-separated.
        #[arg(long, value_delimiter = ',', num_args = 7, allow_hyphen_values = true)]
        to: Vec<f64>,
        /// Fraction of the FR3 velocity/acceleration/jerk limits, 0 < f <= 1.
        #[arg(long, default_value_t = 0.3)]
        limit_fraction: f64,
    },
    /// Run the standard tracking test trajectory and report the tracking error.
    TestTrajectory { #[arg(long, value_parser = arm_name)] arm: ArmId },
    /// Controlled stop and hold (latched until `clear`).
    Stop { #[arg(long, value_parser = arm_name)] arm: ArmId },
    /// Clear latched faults (recovers the robot after a reflex).
    Clear { #[arg(long, value_parser = arm_name)] arm: ArmId },
    /// Close the gripper on the cloth (`--grasp`) or open it.
    Gripper {
        #[arg(long, value_parser = arm_name)]
        arm: ArmId,
        #[arg(long)]
        grasp: bool,
    },
    /// Both arms stretch the cloth held between their grippers.
    Stretch,
}

/// `cell bench`: the `cell_bench` binary built beside this one (crate cell_benches).
fn run_bench(args: &[String]) -> anyhow::Result<ExitCode> {
    let exe = std::env::current_exe()?.with_file_name("cell_bench");
    anyhow::ensure!(exe.is_file(), "{} not found: build the benches too (cargo build --bins)", exe.display());
    let status = std::process::Command::new(&exe).args(args).status().map_err(|e| anyhow::anyhow!("{}: {e}", exe.display()))?;
    Ok(if status.success() { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

fn arm_name(s: &str) -> Result<ArmId, String> {
    ArmId::from_name(s).ok_or_else(|| format!("`{s}`: expected left or right"))
}

#[derive(Subcommand)]
enum EvalCommand {
    /// Pairwise judgements (CSV: model_a,model_b,result with result a, b or tie) fitted
    /// with a Bayesian Bradley-Terry model: ELO-like scores with 95 % credible intervals.
    Elo {
        judgements: PathBuf,
        /// The models the file may name, comma-separated (default: any).
        #[arg(long, value_delimiter = ',')]
        models: Option<Vec<String>>,
        #[arg(long)]
        json: bool,
    },
    /// Grasp success and coverage of `cell demo` runs per policy and item, with 95 %
    /// intervals, Welch's t-test between two policies, and PNG plots.
    Summary {
        /// Run directories, each optionally labelled `LABEL=DIR` (default label: the
        /// run's policy).
        #[arg(required = true)]
        runs: Vec<String>,
        /// Which coverage of each trial's coverage.json to use.
        #[arg(long, value_enum, default_value = "competition")]
        measure: eval_summary::Measure,
        /// Two policies to compare with Welch's t-test.
        #[arg(long, num_args = 2, value_names = ["A", "B"])]
        compare: Option<Vec<String>>,
        /// Write coverage_by_item.png and coverage_by_policy.png here.
        #[arg(long)]
        plots: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum RunsCommand {
    /// Every run directory under DIR with its trials' outcomes.
    List {
        #[arg(long, default_value = "runs")]
        runs_dir: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// One run's trials, step by step (also a run that stopped early).
    Show {
        run_dir: PathBuf,
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum DatasetCommand {
    /// Geometry of one sample: grasp pixel, grasp pose in the camera frame, missing files.
    Inspect {
        sample_dir: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Validate every sample under a root and list each bad file with the reason.
    Check {
        root: PathBuf,
        #[arg(long)]
        json: bool,
    },
}

fn run_arm(process: &ProcessArgs, command: ArmCommand) -> anyhow::Result<ExitCode> {
    let (loaded, cell) = process.load().map_err(anyhow::Error::msg)?;
    match command {
        ArmCommand::State { arm } => arm::state(&cell, arm),
        ArmCommand::Move { arm, to, limit_fraction } => {
            let goal: [f64; 7] = to.try_into().map_err(|v: Vec<f64>| anyhow::anyhow!("--to: expected 7 joint angles, got {}", v.len()))?;
            arm::move_arm(&cell, arm, Some(goal), limit_fraction)
        }
        ArmCommand::TestTrajectory { arm } => arm::move_arm(&cell, arm, None, 0.5),
        ArmCommand::Stop { arm } => arm::command(&cell, arm, ArmCommandKind::Stop),
        ArmCommand::Clear { arm } => arm::command(&cell, arm, ArmCommandKind::ClearFaults),
        ArmCommand::Gripper { arm, grasp } => arm::gripper(&cell, arm, grasp),
        ArmCommand::Stretch => arm::stretch(&cell, &loaded.config),
    }
}

fn run_plan(process: &ProcessArgs, arm: ArmId, from: Option<String>, to_pose: String, sheet: bool) -> anyhow::Result<ExitCode> {
    let (loaded, _) = process.load().map_err(anyhow::Error::msg)?;
    let from = match from {
        Some(text) => {
            let values = text
                .split(',')
                .map(|v| v.trim().parse::<f64>().map_err(|_| anyhow::anyhow!("--from: `{v}` is not a number (expected 7 comma-separated radians)")))
                .collect::<anyhow::Result<Vec<f64>>>()?;
            Some(<[f64; 7]>::try_from(values).map_err(|v| anyhow::anyhow!("--from: expected 7 joint angles, got {}", v.len()))?)
        }
        None => None,
    };
    plan::run(&loaded.config, &plan::PlanRequest { arm, from, to_pose, sheet })
}

fn main() -> ExitCode {
    cell_process::init_logging("cell");
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Up { process, sim, quiet, record } => up::run(&process, sim, quiet, record.as_deref()),
        Command::Demo { process, trials, json, runs_dir, item, record } => demo::run(&process, trials, json, &runs_dir, &item, record.as_deref()),
        Command::Down { name } => down::run(&name),
        Command::Reload { process } => reload::run(&process),
        Command::Status { name, json } => status::run(&name, json),
        Command::Arm { process, command } => run_arm(&process, command),
        Command::Ik => ik::run(),
        Command::Candidates { name, dataset, period_ms, count } => candidates::run(&name, &dataset, std::time::Duration::from_millis(period_ms), count),
        Command::Plan { process, arm, from, to_pose, sheet } => run_plan(&process, arm, from, to_pose, sheet),
        Command::Detect { process, input, depth, model, json, overlay } => process
            .load()
            .map_err(anyhow::Error::msg)
            .and_then(|(loaded, _)| detect::run(&loaded, &detect::DetectRequest { input, depth, model, json, overlay })),
        Command::Coverage { observation, mask, mask_right, distance_m, reference, reference_area_m2, trial, json } => {
            coverage::run(&coverage::CoverageRequest { observation, mask, mask_right, distance_m, reference, reference_area_m2, trial, json })
        }
        Command::Eval { command: EvalCommand::Elo { judgements, models, json } } => eval_elo::run(&judgements, models.as_deref(), json),
        Command::Eval { command: EvalCommand::Summary { runs, measure, compare, plots, json } } => {
            eval_summary::run(&eval_summary::SummaryRequest { runs, measure, compare, plots, json })
        }
        Command::Judge { command } => judge::run(command),
        Command::Runs { command: RunsCommand::List { runs_dir, json } } => runs::list(&runs_dir, json),
        Command::Runs { command: RunsCommand::Show { run_dir, json } } => runs::show(&run_dir, json),
        Command::Bench { args } => run_bench(&args),
        Command::Dataset { command: DatasetCommand::Inspect { sample_dir, json } } => dataset::inspect(&sample_dir, json),
        Command::Dataset { command: DatasetCommand::Check { root, json } } => dataset::check(&root, json),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
