//! `cell ik`: the analytical FR3 IK as a filter. One JSON object per input line,
//! `{"O_T_EE":[16 numbers, column-major],"q7":…,"q_actual":[7]}`, one JSON line out
//! per input: `{"solutions":[B1C1, B1C2, B2C1, B2C2 — each [7] or null],
//! "case_consistent":[7] or null}`, or `{"error":"line N: …"}` for a bad line (the
//! exit status is then 1; the other lines are still answered).

use std::io::{BufRead, Write};
use std::process::ExitCode;

use nalgebra::Matrix4;
use serde_json::{json, Value};

pub fn run() -> anyhow::Result<ExitCode> {
    let stdin = std::io::stdin().lock();
    let mut out = std::io::stdout().lock();
    let mut failed = false;
    for (index, line) in stdin.lines().enumerate() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let answer = match solve_line(&line) {
            Ok(v) => v,
            Err(e) => {
                failed = true;
                json!({ "error": format!("line {}: {e}", index + 1) })
            }
        };
        writeln!(out, "{answer}")?;
    }
    Ok(if failed { ExitCode::FAILURE } else { ExitCode::SUCCESS })
}

fn numbers<const N: usize>(v: &Value, field: &str) -> Result<[f64; N], String> {
    let items = v.get(field).and_then(Value::as_array).ok_or_else(|| format!("{field}: missing or not an array (expected {N} numbers)"))?;
    if items.len() != N {
        return Err(format!("{field}: expected {N} numbers, got {}", items.len()));
    }
    let mut out = [0.0; N];
    for (i, item) in items.iter().enumerate() {
        out[i] = item.as_f64().filter(|x| x.is_finite()).ok_or_else(|| format!("{field}[{i}] = {item}: expected a finite number"))?;
    }
    Ok(out)
}

fn solve_line(line: &str) -> Result<Value, String> {
    let v: Value = serde_json::from_str(line).map_err(|e| format!("not JSON: {e}"))?;
    let o_t_ee = Matrix4::from_column_slice(&numbers::<16>(&v, "O_T_EE")?);
    let q7 = v.get("q7").and_then(Value::as_f64).filter(|x| x.is_finite()).ok_or("q7: missing or not a finite number")?;
    let q_actual = numbers::<7>(&v, "q_actual")?;
    let solutions: Vec<Value> = fr3_model::ik_solutions(&o_t_ee, q7, &q_actual).iter().map(|s| json!(s)).collect();
    let case_consistent = fr3_model::ik_case_consistent(&o_t_ee, q7, &q_actual);
    Ok(json!({ "solutions": solutions, "case_consistent": case_consistent }))
}
