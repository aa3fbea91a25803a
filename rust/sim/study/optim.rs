//! Derivative-free minimisation in a box: Nelder-Mead (Nelder and Mead, Computer Journal 7,
//! 1965) with the adaptive coefficients of Gao and Han (Comput. Optim. Appl. 51, 2012), and
//! restarts when the simplex collapses. Points outside the box are projected onto it before
//! they are evaluated, so every evaluation is inside. Deterministic: the same start, box and
//! budget give the same sequence of evaluations.
use crate::random::SplitMix64;

/// Best point found and how many evaluations it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum {
    /// The point.
    pub x: Vec<f64>,
    /// Its value.
    pub f: f64,
    /// Evaluations spent.
    pub evaluations: usize,
}

fn project(x: &mut [f64], lo: &[f64], hi: &[f64]) {
    for ((v, &l), &h) in x.iter_mut().zip(lo).zip(hi) {
        *v = v.clamp(l, h);
    }
}

/// Minimise `f` over the box `[lo, hi]` from `x0` with at most `budget` evaluations.
/// `scale` is the initial simplex edge as a fraction of each side of the box; the simplex is
/// rebuilt around the best point (restart, edge from `rng` in `[0.5, 1] scale`) whenever it
/// has shrunk below `1e-4` of the box in every coordinate or stalled for `10 n` iterations.
/// `f` returning NaN counts as `+inf`.
pub fn nelder_mead(
    f: &mut dyn FnMut(&[f64]) -> f64,
    x0: &[f64],
    lo: &[f64],
    hi: &[f64],
    scale: f64,
    budget: usize,
    rng: &mut SplitMix64,
) -> Minimum {
    let n = x0.len();
    let nf = n as f64;
    // Gao-Han: reflection 1, expansion 1 + 2/n, contraction 0.75 - 1/(2n), shrink 1 - 1/n
    let (alpha, gamma, rho, sigma) = (1.0, 1.0 + 2.0 / nf, 0.75 - 0.5 / nf, 1.0 - 1.0 / nf);
    let mut evals = 0usize;
    let mut eval = |x: &mut Vec<f64>, evals: &mut usize| -> f64 {
        project(x, lo, hi);
        *evals += 1;
        let v = f(x);
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    };
    let mut best = Minimum {
        x: x0.to_vec(),
        f: f64::INFINITY,
        evaluations: 0,
    };
    let mut centre = x0.to_vec();
    let mut edge = scale;
    while evals < budget {
        // a simplex around `centre`: each vertex steps inward from the box edge if needed
        let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
        let mut x = centre.clone();
        let fx = eval(&mut x, &mut evals);
        simplex.push((x, fx));
        for i in 0..n {
            if evals >= budget {
                break;
            }
            let mut v = centre.clone();
            let step = edge * (hi[i] - lo[i]);
            v[i] = if v[i] + step <= hi[i] {
                v[i] + step
            } else {
                v[i] - step
            };
            let fv = eval(&mut v, &mut evals);
            simplex.push((v, fv));
        }
        let mut stall = 0usize;
        let mut last_best = f64::INFINITY;
        while evals < budget && simplex.len() == n + 1 {
            simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
            if simplex[0].1 < last_best {
                last_best = simplex[0].1;
                stall = 0;
            } else {
                stall += 1;
            }
            let size = (0..n)
                .map(|i| {
                    let (a, b) = simplex
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |m, v| {
                            (m.0.min(v.0[i]), m.1.max(v.0[i]))
                        });
                    (b - a) / (hi[i] - lo[i])
                })
                .fold(0.0, f64::max);
            if size < 1e-4 || stall > 10 * n {
                break;
            }
            let worst = simplex[n].clone();
            let mut c = vec![0.0; n];
            for (v, _) in &simplex[..n] {
                for (ci, vi) in c.iter_mut().zip(v) {
                    *ci += vi / nf;
                }
            }
            let along = |t: f64| -> Vec<f64> {
                c.iter()
                    .zip(&worst.0)
                    .map(|(ci, wi)| ci + t * (ci - wi))
                    .collect()
            };
            let mut r = along(alpha);
            let fr = eval(&mut r, &mut evals);
            if fr < simplex[0].1 {
                let mut e = along(alpha * gamma);
                let fe = if evals < budget {
                    eval(&mut e, &mut evals)
                } else {
                    f64::INFINITY
                };
                simplex[n] = if fe < fr { (e, fe) } else { (r, fr) };
            } else if fr < simplex[n - 1].1 {
                simplex[n] = (r, fr);
            } else {
                // outside contraction if the reflection improved on the worst, else inside
                let t = if fr < worst.1 { alpha * rho } else { -rho };
                let mut k = along(t);
                if evals >= budget {
                    break;
                }
                let fk = eval(&mut k, &mut evals);
                if fk < fr.min(worst.1) {
                    simplex[n] = (k, fk);
                } else {
                    let b = simplex[0].0.clone();
                    for v in simplex.iter_mut().skip(1) {
                        if evals >= budget {
                            break;
                        }
                        let mut s: Vec<f64> = b
                            .iter()
                            .zip(&v.0)
                            .map(|(bi, vi)| bi + sigma * (vi - bi))
                            .collect();
                        let fs = eval(&mut s, &mut evals);
                        *v = (s, fs);
                    }
                }
            }
        }
        for (x, fx) in &simplex {
            if *fx < best.f {
                best.f = *fx;
                best.x = x.clone();
            }
        }
        centre = best.x.clone();
        edge = scale * (0.5 + 0.5 * rng.uniform());
    }
    best.evaluations = evals;
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_shifted_rosenbrock_in_a_box() {
        let mut f = |x: &[f64]| {
            let (a, b) = (x[0] - 1.0, x[1] - 1.0);
            100.0 * (b - a * a).powi(2) + (1.0 - a).powi(2)
        };
        let mut rng = SplitMix64::new(0, 0);
        let m = nelder_mead(
            &mut f,
            &[0.0, 0.0],
            &[-3.0, -3.0],
            &[5.0, 5.0],
            0.1,
            2000,
            &mut rng,
        );
        // the simplex stops shrinking at 1e-4 of the box (8e-4 here): f ~ 1e-8 is its resolution
        assert!(m.f < 1e-6, "{m:?}");
        assert!((m.x[0] - 2.0).abs() < 1e-3 && (m.x[1] - 2.0).abs() < 1e-3);
        assert!(m.evaluations <= 2000);
    }

    #[test]
    fn respects_the_box_and_the_budget_and_is_deterministic() {
        // the unconstrained minimum (-5, -5) lies outside: the box corner is found
        let run = || {
            let mut seen = Vec::new();
            let mut f = |x: &[f64]| {
                seen.push(x.to_vec());
                (x[0] + 5.0).powi(2) + (x[1] + 5.0).powi(2)
            };
            let mut rng = SplitMix64::new(1, 0);
            let m = nelder_mead(
                &mut f,
                &[0.5, 0.5],
                &[0.0, 0.0],
                &[1.0, 1.0],
                0.2,
                100,
                &mut rng,
            );
            (m, seen)
        };
        let (m, seen) = run();
        assert_eq!(seen.len(), 100);
        assert!(seen.iter().flatten().all(|v| (0.0..=1.0).contains(v)));
        assert!(m.x[0] < 1e-6 && m.x[1] < 1e-6);
        assert_eq!(run().1, seen);
    }
}
