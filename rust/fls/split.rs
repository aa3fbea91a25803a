//! Many points of a system over the threads of the element-wise pool
//! ([`crate::elementwise::pool`]): the points cut into spans, each span evaluated by the
//! serial loop of its system ([`super::Tsk::evaluate_into`], [`super::Mamdani::evaluate_into`])
//! on its own slice of the outputs. Every point is a pure function of its inputs, so the
//! outputs are the serial loop's, bit for bit, whatever the threads; an error is the one of the
//! first failing point, as the serial loop reports it.
use rayon::prelude::*;

use super::error::FlsError;
use super::system::{Outputs, POLL};
use crate::elementwise::pool;

/// The serial loop of a system over some points: `(xs, out, stop)`.
pub type Serial<'a> =
    dyn Fn(&[f64], Outputs<'_>, &dyn Fn() -> bool) -> Result<(), FlsError> + Sync + 'a;

/// `serial` over the `xs.len() / d` points of `xs` (row-major, `d` inputs), its `m` outputs a
/// point into `out`, split over the pool when the work (`work_per_point` units a point) calls
/// for it ([`pool::spans`]). `stop` is polled by each span's loop.
pub fn split_points(
    xs: &[f64],
    d: usize,
    m: usize,
    out: Outputs<'_>,
    work_per_point: usize,
    stop: &(dyn Fn() -> bool + Sync),
    serial: &Serial<'_>,
) -> Result<(), FlsError> {
    let n = xs.len() / d.max(1);
    if n <= 1 {
        // nothing to split: not even the pool is asked
        return serial(xs, out, stop);
    }
    let work = n.saturating_mul(work_per_point.max(1));
    // a span at most POLL points of a 16-rule TSK's work: costly points split sooner
    let step = (POLL * 16 / work_per_point.max(1)).clamp(1, POLL);
    let spans = pool::spans(work, n, n, pool::num_threads(), step);
    let pool = match (spans, pool::pool()) {
        (2.., Some(p)) => p,
        _ => return serial(xs, out, stop),
    };
    let per = n.div_ceil(spans);
    let Outputs { y_l, y_r, y } = out;
    let results: Vec<Result<(), FlsError>> = pool.install(|| {
        xs.par_chunks(per * d)
            .zip(y_l.par_chunks_mut(per * m))
            .zip(y_r.par_chunks_mut(per * m))
            .zip(y.par_chunks_mut(per * m))
            .enumerate()
            .map(|(k, (((x, l), r), c))| {
                let out = Outputs {
                    y_l: l,
                    y_r: r,
                    y: c,
                };
                serial(x, out, &|| stop()).map_err(|e| e.shifted(k * per))
            })
            .collect()
    });
    // the first span's error in point order; a stop anywhere is a stop
    if results.contains(&Err(FlsError::Interrupted)) {
        return Err(FlsError::Interrupted);
    }
    results.into_iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fls::sets::{Mf, Shape};
    use crate::fls::{Input, It2Set, Reducer, TNorm, Tsk};

    #[test]
    fn split_outputs_are_the_serial_ones_and_errors_name_the_global_point() {
        let set = |m: f64| {
            It2Set::pair(
                Mf::new(
                    "u",
                    Shape::Gauss {
                        mean: m,
                        sigma: 0.5,
                    },
                    1.0,
                )
                .unwrap(),
                Mf::new(
                    "l",
                    Shape::Gauss {
                        mean: m,
                        sigma: 0.3,
                    },
                    1.0,
                )
                .unwrap(),
            )
            .unwrap()
        };
        let sets = || vec![("N".to_owned(), set(-1.0)), ("P".to_owned(), set(1.0))];
        let t = Tsk::from_text(
            vec![
                Input {
                    name: "a".into(),
                    sets: sets(),
                },
                Input {
                    name: "b".into(),
                    sets: sets(),
                },
            ],
            &[
                "if a is N and b is P then u = 1 - a",
                "if a is P then u = [0.5, 2] b",
                "if b is N then u = -1",
            ],
            TNorm::Product,
            Reducer::Exact,
        )
        .unwrap();
        let n = 100_003;
        let xs: Vec<f64> = (0..2 * n)
            .map(|i| ((i * 7919) % 1000) as f64 / 250.0 - 2.0)
            .collect();
        type Three = (Vec<f64>, Vec<f64>, Vec<f64>);
        let run = |xs: &[f64], split: bool| -> Result<Three, FlsError> {
            let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let out = Outputs {
                y_l: &mut a,
                y_r: &mut b,
                y: &mut c,
            };
            let serial: &Serial<'_> = &|x, o, s| t.evaluate_into(x, Reducer::Km, o, s);
            if split {
                split_points(xs, 2, 1, out, 1 << 20, &|| false, serial)?;
            } else {
                serial(xs, out, &|| false)?;
            }
            Ok((a, b, c))
        };
        // (on one thread there is nothing to split: the test then checks the serial path)
        let (s, p) = (run(&xs, false).unwrap(), run(&xs, true).unwrap());
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&s.0), bits(&p.0));
        assert_eq!(bits(&s.1), bits(&p.1));
        assert_eq!(bits(&s.2), bits(&p.2));
        // a point far out fires no rule (every Gaussian underflows): the same point named
        let mut far = xs.clone();
        far[2 * 70_001] = 1e3;
        far[2 * 70_001 + 1] = 1e3;
        let e = run(&far, true).unwrap_err();
        assert_eq!(e, FlsError::NoRuleFires { point: 70_001 });
    }
}
