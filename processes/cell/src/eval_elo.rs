//! `cell eval elo <judgements.csv> [--models A,B,...] [--json]`: the paper's proxy
//! study, pairwise judgements of unfolded cloths fitted with the Bayesian
//! Bradley–Terry model of `unfolding_metrics::bradley_terry`. The CSV has the header
//! `model_a,model_b,result` and one judgement per line, `result` being `a`, `b` or
//! `tie`; `--models` lists the models the file may name (any other is an error).

use std::path::Path;
use std::process::ExitCode;

use serde_json::json;
use unfolding_metrics::bradley_terry::{fit, Judgement};

/// The models (in order of first appearance, or as `allowed` lists them) and the judgements.
pub fn read_judgements(path: &Path, allowed: Option<&[String]>) -> anyhow::Result<(Vec<String>, Vec<Judgement>)> {
    let text = std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let header: Vec<&str> = lines.next().map(|(_, l)| l.split(',').map(str::trim).collect()).unwrap_or_default();
    anyhow::ensure!(header == ["model_a", "model_b", "result"], "{}:1: header {header:?}: expected `model_a,model_b,result`", path.display());
    let mut models: Vec<String> = allowed.map(<[String]>::to_vec).unwrap_or_default();
    let mut judgements = Vec::new();
    for (i, line) in lines {
        let at = format!("{}:{}", path.display(), i + 1);
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        anyhow::ensure!(fields.len() == 3, "{at}: {} fields: expected model_a,model_b,result", fields.len());
        let mut index = |name: &str| -> anyhow::Result<usize> {
            anyhow::ensure!(!name.is_empty(), "{at}: an empty model name");
            if let Some(i) = models.iter().position(|m| m == name) {
                return Ok(i);
            }
            anyhow::ensure!(allowed.is_none(), "{at}: unknown model `{name}` (--models lists {})", models.join(", "));
            models.push(name.to_owned());
            Ok(models.len() - 1)
        };
        let (a, b) = (index(fields[0])?, index(fields[1])?);
        anyhow::ensure!(a != b, "{at}: `{}` judged against itself", fields[0]);
        let score_a = match fields[2] {
            "a" => 1.0,
            "b" => 0.0,
            "tie" => 0.5,
            other => anyhow::bail!("{at}: result `{other}`: expected a, b or tie"),
        };
        judgements.push(Judgement { a, b, score_a });
    }
    anyhow::ensure!(!judgements.is_empty(), "{}: no judgements", path.display());
    Ok((models, judgements))
}

pub fn run(path: &Path, allowed: Option<&[String]>, json_out: bool) -> anyhow::Result<ExitCode> {
    let (models, judgements) = read_judgements(path, allowed)?;
    let strengths = fit(models.len(), &judgements).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let mut ranked: Vec<(String, unfolding_metrics::bradley_terry::Strength)> = models.into_iter().zip(strengths).collect();
    ranked.sort_by(|x, y| y.1.elo.total_cmp(&x.1.elo));
    if json_out {
        let rows: Vec<_> = ranked.iter().map(|(m, s)| json!({ "model": m, "strength": s })).collect();
        println!("{}", json!({ "judgements": judgements.len(), "models": rows, "method": "Bradley-Terry, N(0, 2^2) prior, posterior mode + Laplace 95 % intervals, ties 0.5" }));
    } else {
        println!("{} judgements; Bradley-Terry posterior (ties count 0.5), ELO-like scores, 95 % credible intervals:", judgements.len());
        for (rank, (m, s)) in ranked.iter().enumerate() {
            println!("  {:>2}. {m:<24} {:7.1}  [{:7.1}, {:7.1}]  ({} judgements)", rank + 1, s.elo, s.elo_95[0], s.elo_95[1], s.judgements);
        }
    }
    Ok(ExitCode::SUCCESS)
}
