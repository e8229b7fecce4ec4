//! The paper's proxy study (SPEC §1): pairwise human judgements of which of two
//! unfolded cloths is better, fitted with a Bayesian Bradley–Terry model,
//! P(a beats b) = 1 / (1 + exp(-(θa - θb))), a tie counting 0.5 to each. The prior
//! θ ~ N(0, PRIOR_SD²) makes the strengths identifiable; the posterior is
//! summarised by its mode (Newton's method: the log-posterior is concave) and the
//! Laplace approximation around it (covariance = the inverse of the negative
//! Hessian), which gives the 95 % credible intervals. Strengths are reported as
//! ELO-like scores, 400 / ln 10 per unit of θ, centred on 1000.

use nalgebra::{DMatrix, DVector};

/// Standard deviation of the Gaussian prior on each strength.
pub const PRIOR_SD: f64 = 2.0;
/// ELO points per unit of strength: a 400-point gap is 10:1 odds.
pub const ELO_PER_UNIT: f64 = 400.0 / std::f64::consts::LN_10;
const ELO_CENTRE: f64 = 1000.0;

/// One judgement: models `a` and `b` (indices) and `a`'s score, 1 (a better), 0 (b
/// better) or 0.5 (a tie).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Judgement {
    pub a: usize,
    pub b: usize,
    pub score_a: f64,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Strength {
    /// Posterior mode of θ and its 95 % credible interval.
    pub theta: f64,
    pub theta_95: [f64; 2],
    pub elo: f64,
    pub elo_95: [f64; 2],
    pub judgements: usize,
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

/// The posterior strengths of `models` models from `judgements`; `Err` names the
/// first judgement that refers to no model or has a score outside [0, 1].
pub fn fit(models: usize, judgements: &[Judgement]) -> Result<Vec<Strength>, String> {
    for (i, j) in judgements.iter().enumerate() {
        if j.a >= models || j.b >= models || j.a == j.b {
            return Err(format!("judgement {i}: models {} and {} (expected two different models of {models})", j.a, j.b));
        }
        if !(0.0..=1.0).contains(&j.score_a) {
            return Err(format!("judgement {i}: score {} (expected 0, 0.5 or 1)", j.score_a));
        }
    }
    let precision = 1.0 / (PRIOR_SD * PRIOR_SD);
    let mut theta = DVector::<f64>::zeros(models);
    let mut hessian = DMatrix::<f64>::zeros(models, models);
    for _ in 0..100 {
        // Gradient and negative Hessian of the log-posterior.
        let mut gradient = -&theta * precision;
        hessian.fill(0.0);
        hessian.fill_diagonal(precision);
        for j in judgements {
            let p = sigmoid(theta[j.a] - theta[j.b]);
            let (g, w) = (j.score_a - p, p * (1.0 - p));
            gradient[j.a] += g;
            gradient[j.b] -= g;
            hessian[(j.a, j.a)] += w;
            hessian[(j.b, j.b)] += w;
            hessian[(j.a, j.b)] -= w;
            hessian[(j.b, j.a)] -= w;
        }
        let step = hessian.clone().cholesky().ok_or("the posterior's Hessian is not positive definite")?.solve(&gradient);
        theta += &step;
        if step.amax() < 1e-10 {
            break;
        }
    }
    let covariance = hessian.cholesky().ok_or("the posterior's Hessian is not positive definite")?.inverse();
    let mean = theta.mean();
    Ok((0..models)
        .map(|m| {
            let sd = covariance[(m, m)].sqrt();
            let interval = [theta[m] - 1.96 * sd, theta[m] + 1.96 * sd];
            let elo = |t: f64| ELO_CENTRE + ELO_PER_UNIT * (t - mean);
            Strength {
                theta: theta[m],
                theta_95: interval,
                elo: elo(theta[m]),
                elo_95: [elo(interval[0]), elo(interval[1])],
                judgements: judgements.iter().filter(|j| j.a == m || j.b == m).count(),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Judgements drawn from known strengths, ties where the two are close in a draw.
    fn synthetic(strengths: &[f64], pairs: usize, seed: u64) -> Vec<Judgement> {
        let mut rng = seeded_rng::SplitMix64::new(seed);
        (0..pairs)
            .map(|i| {
                let a = i % strengths.len();
                let b = (a + 1 + (rng.next_u64() as usize % (strengths.len() - 1))) % strengths.len();
                let u = rng.unit();
                let p = sigmoid(strengths[a] - strengths[b]);
                let score_a = if (u - p).abs() < 0.03 { 0.5 } else if u < p { 1.0 } else { 0.0 };
                Judgement { a, b, score_a }
            })
            .collect()
    }

    #[test]
    fn recovers_the_ranking_and_the_strengths_of_synthetic_judgements() {
        let truth = [-1.0, 0.0, 0.6, 1.5];
        let fitted = fit(4, &synthetic(&truth, 4000, 7)).unwrap();
        let mean_truth = truth.iter().sum::<f64>() / 4.0;
        let mean_fit = fitted.iter().map(|s| s.theta).sum::<f64>() / 4.0;
        for (s, t) in fitted.iter().zip(truth) {
            let centred = s.theta - mean_fit;
            assert!((centred - (t - mean_truth)).abs() < 0.15, "{fitted:?}");
            assert!(s.theta_95[0] < s.theta && s.theta < s.theta_95[1]);
        }
        assert!(fitted.windows(2).all(|w| w[0].elo < w[1].elo), "ranking: {fitted:?}");
        assert!((fitted.iter().map(|s| s.elo).sum::<f64>() / 4.0 - 1000.0).abs() < 1e-9);
    }

    #[test]
    fn few_judgements_give_wide_intervals_and_bad_ones_are_named() {
        let few = fit(2, &[Judgement { a: 0, b: 1, score_a: 1.0 }]).unwrap();
        assert!(few[0].theta > few[1].theta);
        assert!(few[0].elo_95[1] - few[0].elo_95[0] > 400.0, "{few:?}");
        assert!(fit(2, &[Judgement { a: 0, b: 2, score_a: 1.0 }]).unwrap_err().contains("judgement 0"));
        assert!(fit(2, &[Judgement { a: 0, b: 1, score_a: 2.0 }]).unwrap_err().contains("score 2"));
    }
}
