//! Derivative-free minimisation in a box by CMA-ES with increasing-population restarts
//! (IPOP-CMA-ES): the evolution strategy of Hansen, "The CMA Evolution Strategy: A Tutorial"
//! (arXiv:1604.00772, 2016), with its default parameters, and the restarts of Auger and Hansen,
//! "A Restart CMA Evolution Strategy With Increasing Population Size" (CEC 2005).
//!
//! The search runs in the box normalised to `[0, 1]^n`. A sample outside the box is evaluated
//! at its projection, and it ranks by that value plus a penalty on its squared distance to the
//! box, so the distribution is pulled back in. Every evaluation is inside the box, and the
//! optimum may lie on a bound.
//!
//! A generation's points are handed to the objective together, so it can evaluate them in
//! parallel. The result is deterministic for the same start, box, budget and random stream,
//! whatever the objective does with its threads.
use nalgebra::{DMatrix, DVector};

use super::optim::Minimum;
use crate::random::SplitMix64;

/// Initial step size of the first run, as a fraction of each side of the box.
pub const CMAES_SIGMA0: f64 = 0.2;

/// Where one run of the strategy stopped, and why it restarts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stop {
    /// The step in every coordinate is below `1e-4` of the box, the resolution of the
    /// Nelder-Mead search beside it.
    TolX,
    /// No improvement of the run's best for `10 + 30 n / lambda` generations, and the
    /// generation's values within `1e-12` (relative) of each other.
    Stall,
    /// The covariance's condition number passed `1e14`.
    Condition,
    /// The budget ran out.
    Budget,
}

/// The strategy's fixed parameters for dimension `n` and population `lambda` (the tutorial's
/// Table 1).
struct Parameters {
    mu: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    /// E ||N(0, I)||.
    chi_n: f64,
}

impl Parameters {
    fn new(n: usize, lambda: usize) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (0..mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Parameters {
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
        }
    }
}

/// The default population `4 + floor(3 ln n)` of dimension `n`.
pub fn default_population(n: usize) -> usize {
    4 + (3.0 * (n as f64).ln()).floor() as usize
}

/// What a whole restart sequence did: the best point, and each run's population and stop.
#[derive(Debug, Clone, PartialEq)]
pub struct CmaesReport {
    /// The best point found, in the box's coordinates.
    pub minimum: Minimum,
    /// `(population, generations, evaluations)` of each run, in order.
    pub runs: Vec<(usize, usize, usize)>,
}

/// Minimise `f` over the box `[lo, hi]` from `x0` with at most `budget` evaluations.
///
/// `f` takes a generation's points (inside the box) and returns their values; NaN counts as
/// `+inf`. The first run starts at `x0` with the step [`CMAES_SIGMA0`]; each restart doubles
/// the population and starts at a point drawn uniformly in the box from `rng`, with step
/// `0.3` (IPOP). The last generation is cut to the evaluations left. Every side of the box
/// must be positive and `x0` inside it (the callers' boxes are constants).
pub fn cmaes(
    f: &mut dyn FnMut(&[Vec<f64>]) -> Vec<f64>,
    x0: &[f64],
    lo: &[f64],
    hi: &[f64],
    budget: usize,
    rng: &mut SplitMix64,
) -> CmaesReport {
    let n = x0.len();
    let width: Vec<f64> = lo.iter().zip(hi).map(|(l, h)| h - l).collect();
    let to_box = |u: &DVector<f64>| -> Vec<f64> {
        (0..n)
            .map(|i| (lo[i] + u[i].clamp(0.0, 1.0) * width[i]).clamp(lo[i], hi[i]))
            .collect()
    };
    let mut best = Minimum {
        x: x0.to_vec(),
        f: f64::INFINITY,
        evaluations: 0,
    };
    let mut runs = Vec::new();
    let mut evals = 0usize;
    let mut lambda = default_population(n);
    let mut start = DVector::from_iterator(n, (0..n).map(|i| (x0[i] - lo[i]) / width[i]));
    let mut sigma0 = CMAES_SIGMA0;
    while evals < budget {
        let (stop, generations, used) = run(
            f,
            &start,
            sigma0,
            lambda,
            budget - evals,
            rng,
            &to_box,
            &mut best,
        );
        evals += used;
        runs.push((lambda, generations, used));
        if stop == Stop::Budget {
            break;
        }
        lambda *= 2;
        start = DVector::from_iterator(n, (0..n).map(|_| rng.uniform()));
        sigma0 = 0.3;
    }
    best.evaluations = evals;
    CmaesReport {
        minimum: best,
        runs,
    }
}

/// One run of the strategy from `mean` (normalised) with step `sigma` and population
/// `lambda`, spending at most `budget` evaluations; updates `best`. Returns why it stopped,
/// its generations and its evaluations.
#[allow(clippy::too_many_arguments)]
fn run(
    f: &mut dyn FnMut(&[Vec<f64>]) -> Vec<f64>,
    start: &DVector<f64>,
    mut sigma: f64,
    lambda: usize,
    budget: usize,
    rng: &mut SplitMix64,
    to_box: &dyn Fn(&DVector<f64>) -> Vec<f64>,
    best: &mut Minimum,
) -> (Stop, usize, usize) {
    let n = start.len();
    let p = Parameters::new(n, lambda);
    let mut mean = start.clone();
    let mut c = DMatrix::<f64>::identity(n, n);
    let mut b = DMatrix::<f64>::identity(n, n);
    let mut d = DVector::<f64>::from_element(n, 1.0);
    let mut p_sigma = DVector::<f64>::zeros(n);
    let mut p_c = DVector::<f64>::zeros(n);
    let mut used = 0usize;
    let mut generation = 0usize;
    let mut run_best = f64::INFINITY;
    let mut since_better = 0usize;
    let patience = 10 + (30.0 * n as f64 / lambda as f64).ceil() as usize;
    loop {
        let k = lambda.min(budget - used);
        if k == 0 {
            return (Stop::Budget, generation, used);
        }
        // y = B D z, x = m + sigma y
        let ys: Vec<DVector<f64>> = (0..k)
            .map(|_| {
                let z = DVector::from_iterator(n, (0..n).map(|_| rng.normal()));
                &b * d.component_mul(&z)
            })
            .collect();
        let us: Vec<DVector<f64>> = ys.iter().map(|y| &mean + sigma * y).collect();
        let points: Vec<Vec<f64>> = us.iter().map(to_box).collect();
        let values = f(&points);
        used += k;
        let values: Vec<f64> = values
            .into_iter()
            .map(|v| if v.is_nan() { f64::INFINITY } else { v })
            .collect();
        for (x, &v) in points.iter().zip(&values) {
            if v < best.f {
                best.f = v;
                best.x = x.clone();
            }
        }
        if k < lambda {
            return (Stop::Budget, generation + 1, used);
        }
        generation += 1;
        // rank by the value at the projection plus the squared distance to the box, scaled to
        // the generation's best value so that it matters only between near-equal values
        let scale = values
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .abs()
            .max(1.0);
        let fitness: Vec<f64> = us
            .iter()
            .zip(&values)
            .map(|(u, &v)| {
                let out: f64 = u.iter().map(|&ui| (ui - ui.clamp(0.0, 1.0)).powi(2)).sum();
                v + scale * out
            })
            .collect();
        let mut order: Vec<usize> = (0..lambda).collect();
        order.sort_by(|&i, &j| fitness[i].total_cmp(&fitness[j]).then(i.cmp(&j)));
        let gen_best = values.iter().copied().fold(f64::INFINITY, f64::min);
        if gen_best < run_best {
            run_best = gen_best;
            since_better = 0;
        } else {
            since_better += 1;
        }
        // recombination: m' = m + sigma y_w
        let mut y_w = DVector::<f64>::zeros(n);
        for (w, &i) in p.weights.iter().zip(&order[..p.mu]) {
            y_w += *w * &ys[i];
        }
        mean += sigma * &y_w;
        // C^(-1/2) y_w = B D^-1 B^T y_w
        let inv_sqrt_y = &b * (b.transpose() * &y_w).component_div(&d);
        p_sigma = (1.0 - p.c_sigma) * &p_sigma
            + (p.c_sigma * (2.0 - p.c_sigma) * p.mu_eff).sqrt() * inv_sqrt_y;
        let norm_ps = p_sigma.norm();
        let h_sigma = norm_ps / (1.0 - (1.0 - p.c_sigma).powi(2 * generation as i32)).sqrt()
            < (1.4 + 2.0 / (n as f64 + 1.0)) * p.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        p_c = (1.0 - p.c_c) * &p_c + h * (p.c_c * (2.0 - p.c_c) * p.mu_eff).sqrt() * &y_w;
        let mut rank_mu = DMatrix::<f64>::zeros(n, n);
        for (w, &i) in p.weights.iter().zip(&order[..p.mu]) {
            rank_mu += *w * &ys[i] * ys[i].transpose();
        }
        let delta = (1.0 - h) * p.c_c * (2.0 - p.c_c);
        c = (1.0 - p.c_1 - p.c_mu + p.c_1 * delta) * &c
            + p.c_1 * &p_c * p_c.transpose()
            + p.c_mu * rank_mu;
        sigma *= ((p.c_sigma / p.d_sigma) * (norm_ps / p.chi_n - 1.0)).exp();
        // keep C symmetric against rounding, then B D^2 B^T = C
        c = 0.5 * (&c + c.transpose());
        let eig = nalgebra::SymmetricEigen::new(c.clone());
        let max_ev = eig.eigenvalues.max();
        let min_ev = eig.eigenvalues.min();
        if min_ev.is_nan() || min_ev <= 0.0 || !max_ev.is_finite() || max_ev > 1e14 * min_ev {
            return (Stop::Condition, generation, used);
        }
        b = eig.eigenvectors;
        d = eig.eigenvalues.map(f64::sqrt);
        let step = sigma * (0..n).map(|i| c[(i, i)].sqrt()).fold(0.0, f64::max);
        if step.is_nan() || step < 1e-4 {
            return (Stop::TolX, generation, used);
        }
        let spread = values.iter().copied().fold(f64::NEG_INFINITY, f64::max) - gen_best;
        if since_better >= patience && spread <= 1e-12 * gen_best.abs().max(1e-300) {
            return (Stop::Stall, generation, used);
        }
        if since_better >= 3 * patience {
            return (Stop::Stall, generation, used);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn batch(f: impl Fn(&[f64]) -> f64) -> impl FnMut(&[Vec<f64>]) -> Vec<f64> {
        move |xs: &[Vec<f64>]| xs.iter().map(|x| f(x)).collect()
    }

    fn rosenbrock(x: &[f64]) -> f64 {
        x.windows(2)
            .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
            .sum()
    }

    fn rastrigin(x: &[f64]) -> f64 {
        10.0 * x.len() as f64
            + x.iter()
                .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
                .sum::<f64>()
    }

    #[test]
    fn finds_the_minimum_of_the_4d_rosenbrock_from_every_seed() {
        // the known optimum: (1, 1, 1, 1), f = 0
        for seed in 0..5 {
            let mut rng = SplitMix64::new(seed, 0);
            let r = cmaes(
                &mut batch(rosenbrock),
                &[-1.0; 4],
                &[-3.0; 4],
                &[4.0; 4],
                6000,
                &mut rng,
            );
            let m = &r.minimum;
            // a run stops at a step of 1e-4 of the box (7e-4 here): f ~ 1e-7 is its resolution
            assert!(m.f < 1e-5, "seed {seed}: {r:?}");
            assert!(m.x.iter().all(|v| (v - 1.0).abs() < 1e-2), "{r:?}");
            assert_eq!(m.evaluations, 6000);
        }
    }

    #[test]
    fn the_restarts_find_the_global_minimum_of_the_4d_rastrigin() {
        // many local minima on the integer lattice; the global one is 0 at the origin. A single
        // run of the default population is usually caught in a local one; the growing
        // populations of the restarts smooth the landscape out
        let mut found = 0;
        for seed in 0..5 {
            let mut rng = SplitMix64::new(seed, 1);
            let r = cmaes(
                &mut batch(rastrigin),
                &[3.0, -2.0, 4.0, 1.5],
                &[-5.12; 4],
                &[5.12; 4],
                30_000,
                &mut rng,
            );
            assert!(r.runs.len() > 1, "{r:?}");
            // the global basin (every local minimum off the origin has f >= 0.99), at the
            // resolution of the stop (1e-4 of the box)
            if r.minimum.f < 1e-3 && r.minimum.x.iter().all(|v| v.abs() < 0.5) {
                found += 1;
            }
        }
        assert_eq!(found, 5);
    }

    #[test]
    fn an_optimum_on_the_bound_is_found_and_every_point_is_inside_the_box() {
        // the unconstrained minimum (-5, -5, 2) lies outside in its first two coordinates
        let mut seen = Vec::new();
        let mut f = |xs: &[Vec<f64>]| {
            seen.extend(xs.iter().cloned());
            xs.iter()
                .map(|x| (x[0] + 5.0).powi(2) + (x[1] + 5.0).powi(2) + (x[2] - 0.2).powi(2))
                .collect()
        };
        let mut rng = SplitMix64::new(3, 0);
        let r = cmaes(&mut f, &[0.5; 3], &[0.0; 3], &[1.0; 3], 1500, &mut rng);
        assert_eq!(seen.len(), 1500);
        assert!(seen.iter().flatten().all(|v| (0.0..=1.0).contains(v)));
        let x = &r.minimum.x;
        assert!(
            x[0] < 1e-6 && x[1] < 1e-6 && (x[2] - 0.2).abs() < 1e-4,
            "{r:?}"
        );
    }

    #[test]
    fn is_deterministic_and_nan_counts_as_infinite() {
        let go = || {
            let mut rng = SplitMix64::new(9, 2);
            let mut f = |xs: &[Vec<f64>]| {
                xs.iter()
                    .map(|x| if x[0] > 0.9 { f64::NAN } else { rosenbrock(x) })
                    .collect()
            };
            cmaes(&mut f, &[0.0, 0.0], &[-2.0; 2], &[2.0; 2], 500, &mut rng)
        };
        let a = go();
        assert_eq!(a, go());
        assert!(a.minimum.f.is_finite());
        assert!(a.minimum.x[0] <= 0.9);
    }
}
