//! `cell judge serve <DIR | LABEL=DIR>... [--port N] [--out judgements.csv] [--seed S]`:
//! the paper's proxy evaluation, judged blind in a browser. Each DIR is one model's
//! predicted grasps (`judge_sources`); for every image in at least two models' sets,
//! every pair of those models is shown side by side, in a seeded random order and
//! with seeded random sides (`judge_pairs`), and each judgement goes at once to the
//! CSV `cell eval elo` fits (`judge_log`). The page (`judge_server`) is served on
//! 127.0.0.1 only: it has no authentication, and a judgement writes a file.

use std::path::PathBuf;
use std::process::ExitCode;

use serde_json::{json, Value};

use crate::judge_log::{Judgement, JudgementLog, Verdict};
use crate::judge_pairs::Pair;
use crate::judge_sources::{Grasp, ModelSet};

#[derive(clap::Subcommand)]
pub enum JudgeCommand {
    /// Serve the blind pairwise judging page on 127.0.0.1: the same image twice, each
    /// with one model's predicted grasp; keys Left/a, Right/l, t/Down (tie). Each
    /// judgement is appended to --out (model_a,model_b,result; model_a shown left)
    /// for `cell eval elo`; a restart skips the pairs it holds.
    Serve {
        /// Model directories, each `DIR` (named by its last component) or `LABEL=DIR`:
        /// `cell detect --json` outputs (*.json, one per image) or a `cell demo` run.
        #[arg(required = true)]
        dirs: Vec<String>,
        /// Port on 127.0.0.1; 0 picks a free one (printed).
        #[arg(long, default_value_t = 8765)]
        port: u16,
        /// The judgements CSV (appended to; created with its header when new).
        #[arg(long, default_value = "judgements.csv")]
        out: PathBuf,
        /// Seed of the pairs' order and of which model is shown on which side.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Address to listen on: 127.0.0.1 (or localhost) only; any other is refused.
        #[arg(long, default_value = "127.0.0.1")]
        bind: String,
    },
}

/// The judging session: the models, the pairs and which are done, and the file.
pub struct Session {
    pub models: Vec<ModelSet>,
    pub pairs: Vec<Pair>,
    pub done: Vec<bool>,
    pub log: JudgementLog,
}

#[derive(Debug, PartialEq)]
pub enum JudgeError {
    NoSuchPair,
    AlreadyJudged,
}

impl Session {
    pub fn judged(&self) -> usize {
        self.done.iter().filter(|d| **d).count()
    }

    fn next(&self) -> Option<usize> {
        self.done.iter().position(|d| !d)
    }

    /// The grasp shown on `side` (`left` or `right`) of pair `index`.
    pub fn grasp(&self, index: usize, side: &str) -> Option<&Grasp> {
        let p = self.pairs.get(index)?;
        let model = match side {
            "left" => p.left,
            "right" => p.right,
            _ => return None,
        };
        self.models[model].grasps.get(&p.image)
    }

    /// What the page shows: progress and the next pair. The model names ride along
    /// in the page's data attributes (the tests read the sides from them), not shown.
    pub fn state(&self) -> Value {
        let pair = self.next().map(|i| {
            let p = &self.pairs[i];
            let grasp = |model: usize| {
                let g = &self.models[model].grasps[&p.image];
                let axes = g.axes.filter(|a| a.origin[0].is_finite());
                json!({ "pixel": g.pixel, "origin": axes.map(|a| a.origin), "axes": axes.map(|a| a.ends) })
            };
            let view = view_box(&[&self.models[p.left].grasps[&p.image], &self.models[p.right].grasps[&p.image]]);
            json!({
                "index": i,
                "view": view,
                "number": self.judged() + 1,
                "image": p.image,
                "left": { "grasp": grasp(p.left), "src": format!("/image/{i}/left") },
                "right": { "grasp": grasp(p.right), "src": format!("/image/{i}/right") },
                "models": { "left": self.models[p.left].label, "right": self.models[p.right].label },
            })
        });
        json!({ "total": self.pairs.len(), "judged": self.judged(), "out": self.log.path().display().to_string(), "pair": pair })
    }

    /// `side` is `left`, `right` or `tie`, as the page says which grasp is better.
    pub fn judge(&mut self, index: usize, side: &str) -> anyhow::Result<Result<(), JudgeError>> {
        let Some(p) = self.pairs.get(index) else {
            return Ok(Err(JudgeError::NoSuchPair));
        };
        if self.done[index] {
            return Ok(Err(JudgeError::AlreadyJudged));
        }
        let result = match side {
            "left" => Verdict::A,
            "right" => Verdict::B,
            "tie" => Verdict::Tie,
            other => anyhow::bail!("result `{other}`: expected left, right or tie"),
        };
        let j = Judgement {
            image: p.image.clone(),
            model_a: self.models[p.left].label.clone(),
            model_b: self.models[p.right].label.clone(),
            result,
        };
        self.log.append(&j)?;
        self.done[index] = true;
        tracing::info!(pair = index, image = %j.image, model_a = %j.model_a, model_b = %j.model_b, result = j.result.as_str(), "judged {} of {}", self.judged(), self.pairs.len());
        if self.next().is_none() {
            println!(
                "cell judge: all {} pairs judged, in {}; fit them with `cell eval elo {}`",
                self.pairs.len(),
                self.log.path().display(),
                self.log.path().display()
            );
        }
        Ok(Ok(()))
    }
}

/// Margin kept around each grasp point in the zoomed view, pixels.
const VIEW_MARGIN_PX: f64 = 80.0;

/// The part of the image both sides show zoomed: the models' crops and both grasp
/// points, the same for both so that they compare at one scale; `None` (the whole
/// image) where neither crop is known.
fn view_box(grasps: &[&Grasp]) -> Option<[f64; 4]> {
    let mut b = grasps
        .iter()
        .filter_map(|g| g.crop)
        .reduce(|a, c| [a[0].min(c[0]), a[1].min(c[1]), a[2].max(c[2]), a[3].max(c[3])])?;
    for g in grasps {
        let [u, v] = g.pixel;
        b = [
            b[0].min(u - VIEW_MARGIN_PX),
            b[1].min(v - VIEW_MARGIN_PX),
            b[2].max(u + VIEW_MARGIN_PX),
            b[3].max(v + VIEW_MARGIN_PX),
        ];
    }
    Some(b)
}

pub fn run(command: JudgeCommand) -> anyhow::Result<ExitCode> {
    let JudgeCommand::Serve { dirs, port, out, seed, bind } = command;
    anyhow::ensure!(
        matches!(bind.as_str(), "127.0.0.1" | "localhost"),
        "--bind {bind}: refused: `cell judge` serves on 127.0.0.1 only (the page has no authentication and its judgements write {}); to judge from another machine, forward the port (ssh -L {port}:127.0.0.1:{port} ...)",
        out.display()
    );
    let mut models: Vec<ModelSet> = Vec::new();
    for spec in &dirs {
        let (label, dir) = crate::judge_sources::parse_spec(spec)?;
        if let Some(other) = models.iter().find(|m| m.label == label) {
            anyhow::bail!(
                "model `{label}` named twice ({} and {}): name them apart as LABEL=DIR",
                other.dir.display(),
                dir.display()
            );
        }
        let set = crate::judge_sources::load(&label, &dir)?;
        for s in &set.skipped {
            tracing::warn!(model = %label, "passed over: {s}");
        }
        tracing::info!(model = %label, dir = %dir.display(), kind = set.kind, images = set.grasps.len(), "model");
        models.push(set);
    }
    let pairs = crate::judge_pairs::pairs(&models, seed);
    if pairs.is_empty() {
        let sets: Vec<String> = models
            .iter()
            .map(|m| {
                format!(
                    "`{}` ({}): {}",
                    m.label,
                    m.dir.display(),
                    m.grasps.keys().take(5).cloned().collect::<Vec<_>>().join(", ")
                )
            })
            .collect();
        anyhow::bail!(
            "nothing to judge: no image is in at least two models' sets ({}; images are matched by sample name, else file name){}",
            sets.join("; "),
            if models.len() < 2 { " — give two or more model directories" } else { "" }
        );
    }
    let (log, existing) = JudgementLog::open(&out)?;
    tracing::debug!(judgements = existing.len(), seed, "resuming");
    let done = crate::judge_pairs::judged(&pairs, &models, &existing.with_image, &existing.models_only);
    let server = crate::judge_server::bind(port)?;
    let port = server.server_addr().to_ip().map(|a| a.port()).unwrap_or(port);
    let mut session = Session { models, pairs, done, log };
    let n = session.pairs.len();
    println!(
        "cell judge: http://127.0.0.1:{port}/ — {n} pair{}, writing {}",
        if n == 1 { "" } else { "s" },
        out.display()
    );
    if session.log.count() > 0 {
        let judged = session.judged();
        println!(
            "cell judge: {judged} of them judged already ({} judgements in {}), {} to go",
            session.log.count(),
            out.display(),
            session.pairs.len() - judged
        );
    }
    crate::judge_server::serve(&server, port, &mut session)?;
    Ok(ExitCode::SUCCESS)
}
