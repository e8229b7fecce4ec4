//! A run's record: one JSON object per line, appended, flushed and fsynced per
//! record, so a crash of any process (this one included) loses nothing written.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Sees every record as it is appended (`cell demo --record`'s recorder); it runs on
/// the appending thread, so it must not block.
pub type RecordObserver = Box<dyn FnMut(&serde_json::Value) + Send>;

pub struct RunLog {
    path: PathBuf,
    file: File,
    observer: Option<RecordObserver>,
}

impl RunLog {
    /// Opens (creating) `path` for appending.
    pub fn open(path: &Path) -> std::io::Result<RunLog> {
        let file = OpenOptions::new().create(true).append(true).open(path)?;
        Ok(RunLog { path: path.to_path_buf(), file, observer: None })
    }

    /// Hands each record, once written, to `observer` too.
    pub fn observe(&mut self, observer: RecordObserver) {
        self.observer = Some(observer);
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends `record` (with a wall-clock time) as one line and syncs it to disk.
    pub fn append(&mut self, record: &serde_json::Value) -> std::io::Result<()> {
        let mut record = record.clone();
        if let Some(map) = record.as_object_mut() {
            let unix_ms = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64);
            map.insert("unix_ms".into(), unix_ms.into());
        }
        let mut line = serde_json::to_vec(&record)?;
        line.push(b'\n');
        self.file.write_all(&line)?;
        self.file.sync_data()?;
        if let Some(observer) = self.observer.as_mut() {
            observer(&record);
        }
        Ok(())
    }

    /// Every record of a run log, in order; a torn last line (a crash mid-write) is
    /// reported as the error it is, naming the line.
    pub fn read(path: &Path) -> Result<Vec<serde_json::Value>, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        text.lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(i, l)| serde_json::from_str(l).map_err(|e| format!("{}:{}: not a JSON record: {e}", path.display(), i + 1)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_observer_sees_each_record_as_written() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trials.jsonl");
        let mut log = RunLog::open(&path).unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        log.observe(Box::new(move |r| tx.send(r.clone()).unwrap()));
        log.append(&serde_json::json!({ "event": "step_start", "step": "grasp" })).unwrap();
        let seen = rx.try_recv().unwrap();
        assert_eq!(seen["step"], "grasp");
        assert!(seen["unix_ms"].as_u64().is_some());
        assert_eq!(RunLog::read(&path).unwrap(), vec![seen]);
    }
}
