//! Where `cell judge` keeps the judgements: `OUT`, the CSV `cell eval elo` reads
//! (`model_a,model_b,result`, model_a the model shown left), and beside it
//! `OUT.pairs.jsonl`, each judgement again with its image, which the CSV has no
//! column for and a resumed session needs to know which pairs are done. Each
//! judgement is appended to the image log, then to the CSV, each line fsynced as
//! written: a crash loses at most the judgement being written, and one that falls
//! between the two files is completed from the image log at the next start.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};

use serde_json::json;
use trial_sequencer::RunLog;

pub const HEADER: &str = "model_a,model_b,result";

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// model_a (shown left) is better.
    A,
    B,
    Tie,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::A => "a",
            Verdict::B => "b",
            Verdict::Tie => "tie",
        }
    }

    pub fn parse(s: &str) -> Option<Verdict> {
        match s {
            "a" => Some(Verdict::A),
            "b" => Some(Verdict::B),
            "tie" => Some(Verdict::Tie),
            _ => None,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Judgement {
    pub image: String,
    pub model_a: String,
    pub model_b: String,
    pub result: Verdict,
}

/// What the files held when opened.
#[derive(Default)]
pub struct Existing {
    /// (image, model_a, model_b) of each judgement whose image is known.
    pub with_image: Vec<(String, String, String)>,
    /// (model_a, model_b) of CSV lines the image log does not have (a CSV written
    /// by something else, or whose image log was removed).
    pub models_only: Vec<(String, String)>,
}

impl Existing {
    pub fn len(&self) -> usize {
        self.with_image.len() + self.models_only.len()
    }
}

pub struct JudgementLog {
    csv_path: PathBuf,
    csv: File,
    images: RunLog,
    count: usize,
}

pub fn images_path(csv: &Path) -> PathBuf {
    let mut name = csv.as_os_str().to_owned();
    name.push(".pairs.jsonl");
    PathBuf::from(name)
}

impl JudgementLog {
    /// Opens `csv` (created with its header when new) and its image log for
    /// appending, and reads back what they hold.
    pub fn open(csv_path: &Path) -> anyhow::Result<(JudgementLog, Existing)> {
        anyhow::ensure!(
            !csv_path.is_dir(),
            "--out {}: is a directory: expected the judgements CSV file to write (e.g. judgements.csv)",
            csv_path.display()
        );
        let images_path = images_path(csv_path);
        let unwritable = |path: &Path, e: std::io::Error| {
            anyhow::anyhow!(
                "--out {}: cannot write {} here: {e} (expected a writable file path, its directory existing)",
                csv_path.display(),
                path.display()
            )
        };
        let created = !csv_path.exists();
        let mut csv = OpenOptions::new()
            .create(true)
            .append(true)
            .read(true)
            .open(csv_path)
            .map_err(|e| unwritable(csv_path, e))?;
        // Two sessions appending to one file would interleave the CSV and its image log.
        // SAFETY: flock on a descriptor this File owns.
        anyhow::ensure!(
            unsafe { libc::flock(csv.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0,
            "--out {}: another `cell judge` is writing it (locked)",
            csv_path.display()
        );
        let csv_lines = read_csv(csv_path)?;
        let recorded = read_images(&images_path)?;
        let images = RunLog::open(&images_path).map_err(|e| unwritable(&images_path, e))?;
        if csv.metadata()?.len() == 0 {
            csv.write_all(format!("{HEADER}\n").as_bytes())?;
            csv.sync_all()?;
        }
        if created {
            sync_parent(csv_path);
        }
        let mut log = JudgementLog {
            csv_path: csv_path.to_path_buf(),
            csv,
            images,
            count: csv_lines.len(),
        };

        let mut existing = Existing::default();
        for (i, (line, j)) in csv_lines.iter().zip(&recorded).enumerate() {
            anyhow::ensure!(
                (line.0.as_str(), line.1.as_str(), line.2) == (j.model_a.as_str(), j.model_b.as_str(), j.result),
                "{}: judgement {} ({},{},{}) is not the one {} recorded ({},{},{} on {}): the two files do not belong together (move one away)",
                csv_path.display(),
                i + 1,
                line.0,
                line.1,
                line.2.as_str(),
                images_path.display(),
                j.model_a,
                j.model_b,
                j.result.as_str(),
                j.image
            );
            existing.with_image.push((j.image.clone(), j.model_a.clone(), j.model_b.clone()));
        }
        match recorded.len().checked_sub(csv_lines.len()) {
            Some(0) | None => {
                for (a, b, _) in &csv_lines[recorded.len()..] {
                    existing.models_only.push((a.clone(), b.clone()));
                }
                if !existing.models_only.is_empty() {
                    tracing::warn!(
                        csv = %csv_path.display(),
                        "{} judgement(s) without their image in {}: each counts as done the first pair of its two models",
                        existing.models_only.len(),
                        images_path.display()
                    );
                }
            }
            Some(1) => {
                // The last session stopped between the image log's line and the CSV's.
                let j = recorded.last().expect("one more recorded");
                tracing::warn!(csv = %csv_path.display(), image = %j.image, "completing the last judgement, which reached only {}", images_path.display());
                log.append_csv(j)?;
                existing.with_image.push((j.image.clone(), j.model_a.clone(), j.model_b.clone()));
            }
            Some(more) => anyhow::bail!(
                "{} holds {more} judgements more than {} ({} against {}): the CSV was cut or edited; move one of them away",
                images_path.display(),
                csv_path.display(),
                recorded.len(),
                csv_lines.len()
            ),
        }
        Ok((log, existing))
    }

    pub fn path(&self) -> &Path {
        &self.csv_path
    }

    /// Judgements in the CSV, this session's and before.
    pub fn count(&self) -> usize {
        self.count
    }

    pub fn append(&mut self, j: &Judgement) -> anyhow::Result<()> {
        self.images
            .append(&json!({ "image": j.image, "model_a": j.model_a, "model_b": j.model_b, "result": j.result.as_str() }))
            .map_err(|e| anyhow::anyhow!("{}: {e}", self.images.path().display()))?;
        self.append_csv(j)
    }

    fn append_csv(&mut self, j: &Judgement) -> anyhow::Result<()> {
        let line = format!("{},{},{}\n", j.model_a, j.model_b, j.result.as_str());
        self.csv
            .write_all(line.as_bytes())
            .and_then(|()| self.csv.sync_all())
            .map_err(|e| anyhow::anyhow!("{}: {e}", self.csv_path.display()))?;
        self.count += 1;
        Ok(())
    }
}

/// A file's contents without a torn last line (a crash mid-write), which is cut off
/// the file so that the next line starts on its own.
fn read_whole_lines(path: &Path) -> anyhow::Result<String> {
    if !path.exists() {
        return Ok(String::new());
    }
    let text = std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    if text.is_empty() || text.ends_with('\n') {
        return Ok(text);
    }
    let keep = text.rfind('\n').map_or(0, |i| i + 1);
    tracing::warn!(file = %path.display(), torn = %&text[keep..], "cutting a torn last line");
    OpenOptions::new()
        .write(true)
        .open(path)
        .and_then(|f| f.set_len(keep as u64).and_then(|()| f.sync_all()))
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(text[..keep].to_owned())
}

fn read_csv(path: &Path) -> anyhow::Result<Vec<(String, String, Verdict)>> {
    let text = read_whole_lines(path)?;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else { return Ok(Vec::new()) };
    anyhow::ensure!(
        header.trim() == HEADER,
        "{}:1: header `{header}`: expected `{HEADER}` (a judgements CSV, as `cell eval elo` reads it)",
        path.display()
    );
    lines
        .map(|(i, line)| {
            let f: Vec<&str> = line.split(',').map(str::trim).collect();
            match f[..] {
                [a, b, r] if !a.is_empty() && !b.is_empty() => {
                    let r = Verdict::parse(r).ok_or_else(|| anyhow::anyhow!("{}:{}: result `{r}`: expected a, b or tie", path.display(), i + 1))?;
                    Ok((a.to_owned(), b.to_owned(), r))
                }
                _ => anyhow::bail!("{}:{}: `{line}`: expected model_a,model_b,result", path.display(), i + 1),
            }
        })
        .collect()
}

fn read_images(path: &Path) -> anyhow::Result<Vec<Judgement>> {
    read_whole_lines(path)?;
    if !path.exists() {
        return Ok(Vec::new());
    }
    let records = RunLog::read(path).map_err(anyhow::Error::msg)?;
    records
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let field = |k: &str| {
                r[k].as_str()
                    .map(str::to_owned)
                    .ok_or_else(|| anyhow::anyhow!("{}: record {}: no `{k}`", path.display(), i + 1))
            };
            let result = field("result")?;
            Ok(Judgement {
                image: field("image")?,
                model_a: field("model_a")?,
                model_b: field("model_b")?,
                result: Verdict::parse(&result)
                    .ok_or_else(|| anyhow::anyhow!("{}: record {}: result `{result}`: expected a, b or tie", path.display(), i + 1))?,
            })
        })
        .collect()
}

/// A new file's directory entry, synced so that the file survives a crash too.
fn sync_parent(path: &Path) {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if let Err(e) = File::open(dir).and_then(|d| d.sync_all()) {
        tracing::warn!(dir = %dir.display(), "syncing the directory: {e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn j(image: &str, a: &str, b: &str, result: Verdict) -> Judgement {
        Judgement {
            image: image.into(),
            model_a: a.into(),
            model_b: b.into(),
            result,
        }
    }

    #[test]
    fn judgements_survive_a_restart_and_a_torn_line() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("j.csv");
        {
            let (mut log, existing) = JudgementLog::open(&csv).unwrap();
            assert_eq!(existing.len(), 0);
            log.append(&j("s1", "x", "y", Verdict::A)).unwrap();
            log.append(&j("s2", "y", "x", Verdict::Tie)).unwrap();
        }
        assert_eq!(std::fs::read_to_string(&csv).unwrap(), "model_a,model_b,result\nx,y,a\ny,x,tie\n");
        // A crash after the image log's line, midway through the CSV's.
        let mut images = RunLog::open(&images_path(&csv)).unwrap();
        images.append(&json!({ "image": "s3", "model_a": "x", "model_b": "y", "result": "b" })).unwrap();
        OpenOptions::new().append(true).open(&csv).unwrap().write_all(b"x,y").unwrap();
        let (log, existing) = JudgementLog::open(&csv).unwrap();
        assert_eq!(log.count(), 3);
        assert_eq!(existing.with_image.last().unwrap(), &("s3".to_owned(), "x".to_owned(), "y".to_owned()));
        assert_eq!(std::fs::read_to_string(&csv).unwrap(), "model_a,model_b,result\nx,y,a\ny,x,tie\nx,y,b\n");
    }

    #[test]
    fn a_csv_without_its_image_log_counts_by_models_and_a_foreign_one_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("j.csv");
        std::fs::write(&csv, "model_a,model_b,result\nx,y,a\n").unwrap();
        let (_, existing) = JudgementLog::open(&csv).unwrap();
        assert_eq!(existing.models_only, vec![("x".to_owned(), "y".to_owned())]);
        let other = dir.path().join("o.csv");
        std::fs::write(&other, "a,b,c\n").unwrap();
        assert!(JudgementLog::open(&other)
            .err()
            .unwrap()
            .to_string()
            .contains("expected `model_a,model_b,result`"));
    }
}
