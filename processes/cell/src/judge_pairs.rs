//! What `cell judge` asks: for every image in at least two models' sets, every pair
//! of those models, in a seeded random order, each with a seeded random side for
//! each model, so that neither the order nor the side tells a judge which model is
//! which. A pair already judged (same image, same two models, either side) is not
//! asked again.

use std::collections::{BTreeMap, BTreeSet};

use seeded_rng::SplitMix64;

use crate::judge_sources::ModelSet;

#[derive(Clone, Debug, PartialEq)]
pub struct Pair {
    pub image: String,
    /// Indices into the model sets: the one shown left is the CSV's model_a.
    pub left: usize,
    pub right: usize,
}

pub fn pairs(models: &[ModelSet], seed: u64) -> Vec<Pair> {
    let mut by_image: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (i, m) in models.iter().enumerate() {
        for image in m.grasps.keys() {
            by_image.entry(image).or_default().push(i);
        }
    }
    let mut out = Vec::new();
    for (image, having) in by_image {
        for (n, &a) in having.iter().enumerate() {
            for &b in &having[n + 1..] {
                out.push(Pair {
                    image: image.to_owned(),
                    left: a,
                    right: b,
                });
            }
        }
    }
    let mut rng = SplitMix64::new(seed);
    // Fisher–Yates, then a side per pair.
    for i in (1..out.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        out.swap(i, j);
    }
    for p in &mut out {
        if rng.next_u64() & 1 == 1 {
            std::mem::swap(&mut p.left, &mut p.right);
        }
    }
    out
}

/// A pair's identity whatever its sides.
pub fn identity(image: &str, a: &str, b: &str) -> (String, String, String) {
    let (x, y) = if a <= b { (a, b) } else { (b, a) };
    (image.to_owned(), x.to_owned(), y.to_owned())
}

/// Which of `pairs` are judged already, given the judgements recorded with their
/// image and those (from a CSV without its image log) known by their models only:
/// each of these takes the first pair of its two models not yet taken, in the
/// pairs' order.
pub fn judged(pairs: &[Pair], models: &[ModelSet], with_image: &[(String, String, String)], models_only: &[(String, String)]) -> Vec<bool> {
    let recorded: BTreeSet<(String, String, String)> = with_image.iter().map(|(i, a, b)| identity(i, a, b)).collect();
    let mut done: Vec<bool> = pairs
        .iter()
        .map(|p| recorded.contains(&identity(&p.image, &models[p.left].label, &models[p.right].label)))
        .collect();
    for (a, b) in models_only {
        let (_, a, b) = identity("", a, b);
        let next = pairs.iter().enumerate().find(|(i, p)| {
            let (_, x, y) = identity("", &models[p.left].label, &models[p.right].label);
            !done[*i] && x == a && y == b
        });
        if let Some((i, _)) = next {
            done[i] = true;
        }
    }
    done
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::judge_sources::Grasp;
    use std::path::PathBuf;

    fn model(label: &str, images: &[&str]) -> ModelSet {
        let grasp = Grasp {
            image: PathBuf::from("x.png"),
            pixel: [0.0, 0.0],
            axes: None,
            crop: None,
            from: String::new(),
        };
        ModelSet {
            label: label.to_owned(),
            dir: PathBuf::new(),
            kind: "",
            grasps: images.iter().map(|i| ((*i).to_owned(), grasp.clone())).collect(),
            skipped: Vec::new(),
        }
    }

    #[test]
    fn every_pair_of_models_on_each_shared_image_once() {
        let models = [model("a", &["s1", "s2", "s3"]), model("b", &["s1", "s2"]), model("c", &["s1", "s4"])];
        let p = pairs(&models, 7);
        // s1: ab ac bc; s2: ab; s3 and s4 are in one set only.
        assert_eq!(p.len(), 4);
        let ids: BTreeSet<_> = p.iter().map(|p| identity(&p.image, &models[p.left].label, &models[p.right].label)).collect();
        assert_eq!(ids.len(), 4);
        assert!(ids.contains(&identity("s2", "b", "a")));
        assert_eq!(p, pairs(&models, 7), "the same seed gives the same order and sides");
        assert!(pairs(&[model("a", &["s1"]), model("b", &["s2"])], 1).is_empty());
    }

    #[test]
    fn sides_and_order_vary_with_the_seed() {
        let images: Vec<String> = (0..40).map(|i| format!("s{i}")).collect();
        let refs: Vec<&str> = images.iter().map(String::as_str).collect();
        let models = [model("a", &refs), model("b", &refs)];
        let p = pairs(&models, 3);
        let left_a = p.iter().filter(|p| p.left == 0).count();
        assert!((8..=32).contains(&left_a), "a on the left {left_a} of 40");
        assert_ne!(p, pairs(&models, 4));
    }

    #[test]
    fn judged_pairs_are_found_by_image_or_by_models() {
        let models = [model("a", &["s1", "s2"]), model("b", &["s1", "s2"])];
        let p = pairs(&models, 1);
        let done = judged(&p, &models, &[("s2".into(), "b".into(), "a".into())], &[]);
        assert_eq!(done.iter().filter(|d| **d).count(), 1);
        assert!(done[p.iter().position(|p| p.image == "s2").unwrap()]);
        let done = judged(
            &p,
            &models,
            &[],
            &[("a".into(), "b".into()), ("b".into(), "a".into()), ("a".into(), "b".into())],
        );
        assert!(done.iter().all(|d| *d), "more judgements than pairs take them all");
    }
}
