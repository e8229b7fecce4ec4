//! Statistics of a set of trials, as the paper reports its results: the mean of a
//! measure with its 95 % confidence interval (Student's t, sample standard
//! deviation), a success rate with its 95 % Wilson score interval (exact enough at
//! the 10–30 trials a cell runs per item, where the normal interval leaves [0, 1]),
//! and Welch's t-test between two policies' measures (unequal variances and sizes).

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Two-sided 95 %.
const CONFIDENCE: f64 = 0.95;
/// z of the two-sided 95 % normal interval.
const Z_95: f64 = 1.959_963_984_540_054;

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MeanSummary {
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (n - 1); 0 for one value.
    pub std_dev: f64,
    /// 95 % confidence interval of the mean; `None` below two values.
    pub ci95: Option<[f64; 2]>,
}

/// Mean, spread and 95 % interval of `values`; `None` when empty.
pub fn mean_summary(values: &[f64]) -> Option<MeanSummary> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return Some(MeanSummary {
            n,
            mean,
            std_dev: 0.0,
            ci95: None,
        });
    }
    let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let std_dev = variance.sqrt();
    let half = t_quantile(n as f64 - 1.0) * std_dev / (n as f64).sqrt();
    Some(MeanSummary {
        n,
        mean,
        std_dev,
        ci95: Some([mean - half, mean + half]),
    })
}

/// The two-sided 95 % quantile of Student's t with `df` degrees of freedom.
fn t_quantile(df: f64) -> f64 {
    // df > 0 always holds here (n >= 2, or Welch's df of two such samples).
    StudentsT::new(0.0, 1.0, df).map_or(f64::NAN, |t| t.inverse_cdf(0.5 + CONFIDENCE / 2.0))
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Proportion {
    pub successes: usize,
    pub n: usize,
    pub rate: f64,
    /// 95 % Wilson score interval.
    pub ci95: [f64; 2],
}

/// `successes` of `n` with the Wilson interval; `None` when `n` is 0.
pub fn proportion(successes: usize, n: usize) -> Option<Proportion> {
    if n == 0 || successes > n {
        return None;
    }
    let (k, nf) = (successes as f64, n as f64);
    let p = k / nf;
    let z2 = Z_95 * Z_95;
    let centre = (p + z2 / (2.0 * nf)) / (1.0 + z2 / nf);
    let half = Z_95 / (1.0 + z2 / nf) * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt();
    // At 0 or n the bound is exactly 0 or 1; the formula gives it only to rounding.
    let low = if successes == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let high = if successes == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    Some(Proportion {
        successes,
        n,
        rate: p,
        ci95: [low, high],
    })
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WelchTest {
    /// (mean a - mean b) / its standard error.
    pub t: f64,
    /// Welch–Satterthwaite degrees of freedom.
    pub df: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    pub mean_difference: f64,
    /// 95 % confidence interval of the difference of the means.
    pub difference_ci95: [f64; 2],
}

/// Welch's t-test of equal means; `None` with fewer than two values on a side or
/// when both sides have no spread (the statistic is undefined).
pub fn welch_t_test(a: &[f64], b: &[f64]) -> Option<WelchTest> {
    let (sa, sb) = (mean_summary(a)?, mean_summary(b)?);
    if sa.n < 2 || sb.n < 2 {
        return None;
    }
    let (va, vb) = (
        sa.std_dev.powi(2) / sa.n as f64,
        sb.std_dev.powi(2) / sb.n as f64,
    );
    let se = (va + vb).sqrt();
    if se == 0.0 {
        return None;
    }
    let difference = sa.mean - sb.mean;
    let t = difference / se;
    let df = (va + vb).powi(2) / (va * va / (sa.n - 1) as f64 + vb * vb / (sb.n - 1) as f64);
    let p_value =
        StudentsT::new(0.0, 1.0, df).map_or(f64::NAN, |dist| 2.0 * (1.0 - dist.cdf(t.abs())));
    let half = t_quantile(df) * se;
    Some(WelchTest {
        t,
        df,
        p_value,
        mean_difference: difference,
        difference_ci95: [difference - half, difference + half],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn the_mean_interval_uses_students_t() {
        // Ten values 1..=10: mean 5.5, s = sqrt(55/6), t(0.975, 9) = 2.262157.
        let values: Vec<f64> = (1..=10).map(f64::from).collect();
        let s = mean_summary(&values).unwrap();
        assert!(close(s.mean, 5.5, 1e-12));
        assert!(close(s.std_dev, (55.0f64 / 6.0).sqrt(), 1e-12));
        let half = 2.262_157_162_8 * s.std_dev / 10f64.sqrt();
        let ci = s.ci95.unwrap();
        assert!(
            close(ci[0], 5.5 - half, 1e-6) && close(ci[1], 5.5 + half, 1e-6),
            "{ci:?}"
        );
        assert_eq!(mean_summary(&[0.4]).unwrap().ci95, None);
        assert_eq!(mean_summary(&[]), None);
    }

    #[test]
    fn welch_matches_the_textbook_example() {
        // Reference: scipy.stats.ttest_ind(a, b, equal_var=False) (scipy 1.17.1 in the
        // training environment): t = -2.455356, df = 24.988529, p = 0.021378.
        let a = [
            27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1, 21.9, 22.6, 23.1, 19.6, 19.0, 21.7,
            21.4,
        ];
        let b = [
            27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0, 24.8, 20.2, 21.9, 22.1, 22.9, 20.5,
            24.4,
        ];
        let w = welch_t_test(&a, &b).unwrap();
        assert!(close(w.t, -2.455_356, 1e-5), "{w:?}");
        assert!(close(w.df, 24.988_529, 1e-5), "{w:?}");
        assert!(close(w.p_value, 0.021_378, 1e-5), "{w:?}");
        assert!(
            w.difference_ci95[0] < w.mean_difference
                && w.mean_difference < w.difference_ci95[1]
                && w.difference_ci95[1] < 0.0
        );
        assert_eq!(welch_t_test(&[0.5, 0.5], &[0.5, 0.5]), None);
        assert_eq!(welch_t_test(&[0.5], &[0.4, 0.6]), None);
    }

    #[test]
    fn the_wilson_interval_stays_inside_zero_one() {
        let all = proportion(10, 10).unwrap();
        assert_eq!(all.rate, 1.0);
        // Reference: scipy.stats.binomtest(k, n).proportion_ci(method="wilson").
        assert!(
            close(all.ci95[0], 0.722_467, 1e-5) && all.ci95[1] == 1.0,
            "{all:?}"
        );
        let half = proportion(5, 10).unwrap();
        assert!(
            close(half.ci95[0], 0.236_593, 1e-5) && close(half.ci95[1], 0.763_407, 1e-5),
            "{half:?}"
        );
        assert_eq!(proportion(0, 0), None);
        assert_eq!(proportion(3, 2), None);
    }
}
