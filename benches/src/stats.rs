//! Latency summary: nearest-rank percentiles over the measured (post-warm-up) samples.

use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    pub count: usize,
    pub min_us: f64,
    pub median_us: f64,
    pub p99_us: f64,
    pub p999_us: f64,
    pub max_us: f64,
}

impl Summary {
    /// `None` for an empty set.
    pub fn from_ns(samples_ns: &[u64]) -> Option<Self> {
        if samples_ns.is_empty() {
            return None;
        }
        let mut sorted = samples_ns.to_vec();
        sorted.sort_unstable();
        let us = |ns: u64| ns as f64 / 1000.0;
        Some(Self {
            count: sorted.len(),
            min_us: us(sorted[0]),
            median_us: us(nearest_rank(&sorted, 0.50)),
            p99_us: us(nearest_rank(&sorted, 0.99)),
            p999_us: us(nearest_rank(&sorted, 0.999)),
            max_us: us(sorted[sorted.len() - 1]),
        })
    }
}

/// The smallest sample with at least `q` of the samples at or below it.
fn nearest_rank(sorted: &[u64], q: f64) -> u64 {
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_one_to_two_hundred() {
        let samples: Vec<u64> = (1..=200).rev().map(|v| v * 1000).collect();
        let s = Summary::from_ns(&samples).unwrap();
        assert_eq!(s.count, 200);
        assert_eq!(s.min_us, 1.0);
        assert_eq!(s.median_us, 100.0);
        assert_eq!(s.p99_us, 198.0);
        assert_eq!(s.max_us, 200.0);
    }

    #[test]
    fn single_sample_and_empty() {
        let s = Summary::from_ns(&[1500]).unwrap();
        assert_eq!((s.median_us, s.p99_us, s.max_us), (1.5, 1.5, 1.5));
        assert!(Summary::from_ns(&[]).is_none());
    }
}
