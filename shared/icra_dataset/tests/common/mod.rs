//! Helpers shared by the integration tests; every test reads the real
//! samples in `shared/data/icra2024` and never writes there.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

pub fn data_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/icra2024")
}

pub fn sample_dir(index: usize) -> PathBuf {
    data_root().join(format!("sample_{index:06}"))
}

pub fn all_sample_dirs() -> Vec<PathBuf> {
    (0..10).map(sample_dir).collect()
}

/// Copies a real sample into `dest_root/<name>` so a test can break it.
/// `skip` lists file names not to copy (to keep debug-build tests fast).
pub fn copy_sample_into(index: usize, dest_root: &Path, skip: &[&str]) -> PathBuf {
    let src = sample_dir(index);
    let dest = dest_root.join(src.file_name().unwrap());
    copy_tree(&src, &dest, skip);
    dest
}

/// A fresh temp directory holding a copy of one sample.
pub fn copy_sample(index: usize, skip: &[&str]) -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = copy_sample_into(index, tmp.path(), skip);
    (tmp, dir)
}

fn copy_tree(src: &Path, dest: &Path, skip: &[&str]) {
    std::fs::create_dir_all(dest).unwrap();
    for entry in std::fs::read_dir(src).unwrap() {
        let entry = entry.unwrap();
        let name = entry.file_name();
        if skip.iter().any(|s| name == *s) {
            continue;
        }
        let from = entry.path();
        let to = dest.join(&name);
        if from.is_dir() {
            copy_tree(&from, &to, skip);
        } else {
            std::fs::copy(&from, &to).unwrap();
            // The shared data is read-only and fs::copy keeps the mode; tests
            // must be able to rewrite their copy even when not run as root.
            let mut perms = std::fs::metadata(&to).unwrap().permissions();
            #[allow(clippy::permissions_set_readonly_false)]
            perms.set_readonly(false);
            std::fs::set_permissions(&to, perms).unwrap();
        }
    }
}

/// Big files that tests not about images leave out of their copies.
pub const IMAGES: &[&str] = &[
    "image_left.png",
    "image_right.png",
    "frontal_image_grasp.jpg",
    "topdown_image_grasp.jpg",
    "depth_image.jpg",
];

pub fn assert_contains(haystack: &str, needles: &[&str]) {
    for n in needles {
        assert!(haystack.contains(n), "expected {n:?} in:\n{haystack}");
    }
}
