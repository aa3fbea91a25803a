//! Calibration to Table II: search the unknowns of the paper's setup (the four gains, the
//! reference type and speed, and the metric definition from a stated list) for the closest
//! match to the eleven printed numbers, then measure how fragile the match is.
//!
//! **Objective** of a setup (smaller is better): the sum over the eleven entries of Table II
//! (error, overshoot and rise time of PS-1..3, settling time of PS-2 and PS-3) of
//! `ln(ours / paper)^2`, plus [`CalibrationOptions::settle_penalty`] if PS-1 settles (the
//! paper's "-"), plus [`CalibrationOptions::claim_penalty`] for each claim of Section IV-C
//! that fails. A time never reached counts as the hover time, an overshoot below 1 mm as
//! 1 mm (so that a logarithm exists). A setup with an unstable or diverged flight scores
//! [`INFEASIBLE`]. For each flown setup the best metric definition of the list is taken
//! (the flights do not depend on it).
//!
//! **Search**: a quarter of the budget on uniform random points of the box (log scale), then
//! [`CalibrationOptions::chains`] Nelder-Mead chains with restarts ([`super::optim`]) from
//! the best random points of each reference type, sharing the rest of the budget. Random
//! points and chains run in parallel; each draws from its own seeded stream and the best is
//! chosen by (objective, index), so the result is a function of the seed, the budget and the
//! space only, whatever the number of threads.
mod objective;
mod phases;
mod problem;
mod report;
mod space;

pub use objective::{
    entries, objective, objective_over, paper_entries, relative_errors, Entry, TableRow,
    CATEGORIES, ENTRIES, INFEASIBLE,
};
pub use phases::{
    calibrate, calibrate_chain, calibrate_finish, calibrate_profile, calibrate_random,
    calibrate_starts, points_from_bytes, points_to_bytes, random_points,
};
pub use problem::{Found, Scored};
pub use report::{
    Alternative, Calibration, CalibrationReport, MatchReport, Robustness, RobustnessReport,
    ROBUSTNESS_LEVELS,
};
pub use space::{
    metric_choices, metric_name, CalibrationOptions, CalibrationSpace, MetricChoice,
    MetricDefinitions, Model, ReferenceChoice, Scales, Setup, SetupReport, MAX_BUDGET,
    PAPER_ALPHAS, PAPER_ERROR_RANGE,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::metrics::MetricSpec;
    use crate::sim::study::{Summary, PAPER_TABLE_II};

    fn paper_summaries() -> [Summary; 3] {
        PAPER_TABLE_II.map(|p| p.summary())
    }

    #[test]
    fn points_survive_bytes_bit_for_bit_and_bad_buffers_are_errors() {
        let p = |f: f64, kind, x: &[f64], metric| Scored {
            f,
            kind,
            x: x.to_vec(),
            metric,
        };
        let line = p(-0.0, ReferenceChoice::Line, &[1e-300, -2.5, f64::MAX], 3);
        let step = p(0.125, ReferenceChoice::Step, &[], 0);
        let points = [Some(&line), None, Some(&step)];
        let bytes = points_to_bytes(points);
        let back = points_from_bytes(&bytes).unwrap();
        assert_eq!(back.len(), 3);
        let same = |a: &Scored, b: &Scored| {
            a.f.to_bits() == b.f.to_bits()
                && a.kind == b.kind
                && a.metric == b.metric
                && a.x
                    .iter()
                    .map(|v| v.to_bits())
                    .eq(b.x.iter().map(|v| v.to_bits()))
        };
        assert!(same(back[0].as_ref().unwrap(), &line));
        assert!(back[1].is_none());
        assert!(same(back[2].as_ref().unwrap(), &step));
        assert!(points_from_bytes(&bytes[..bytes.len() - 1]).is_err());
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(points_from_bytes(&longer).is_err());
        assert!(points_from_bytes(&[]).is_err());
        // a count of points no buffer of this size can hold
        let mut huge = bytes[..1].to_vec();
        huge.extend_from_slice(&u64::MAX.to_le_bytes());
        assert!(points_from_bytes(&huge).is_err());
    }

    #[test]
    fn the_paper_scores_zero_and_deviations_score_their_log_ratios() {
        let o = CalibrationOptions::default();
        let p = paper_summaries();
        assert_eq!(objective(&p, 10.0, &o), 0.0);
        assert!(relative_errors(&p).iter().all(|e| e.unwrap().abs() < 1e-15));
        // PS-2 overshoot doubled: ln(2)^2, no claim breaks
        let mut q = p;
        q[1].overshoot *= 2.0;
        assert!((objective(&q, 10.0, &o) - 2f64.ln().powi(2)).abs() < 1e-12);
        // PS-1 settles at 1 s: the penalty, plus two claims that fail ("PS-1 oscillates
        // most" and "PS-2 has the lowest settling time"), plus the settling entries are kept
        let mut r = p;
        r[0].settling_time = Some(1.0);
        let expect = o.settle_penalty + 2.0 * o.claim_penalty;
        assert!((objective(&r, 10.0, &o) - expect).abs() < 1e-12);
        // an unstable flight is infeasible
        let mut u = p;
        u[2].stable = false;
        assert_eq!(objective(&u, 10.0, &o), INFEASIBLE);
    }

    #[test]
    fn the_stated_list_has_36_distinct_valid_definitions() {
        let m = metric_choices();
        assert_eq!(m.len(), 36);
        let names: std::collections::HashSet<_> = m.iter().map(|c| c.name.clone()).collect();
        assert_eq!(names.len(), 36);
        assert!(m.iter().all(|c| c.spec.validate().is_ok()));
        assert_eq!(m[0].spec, MetricSpec::default());
        assert_eq!(m[0].name, "all/mse/10-90/step");
    }

    #[test]
    fn bad_options_are_named() {
        let o = CalibrationOptions {
            budget: 3,
            ..Default::default()
        };
        assert_eq!(o.validate().unwrap_err().name, "budget");
        let s = CalibrationSpace {
            kp: (1.0, 0.5),
            ..Default::default()
        };
        assert_eq!(s.validate().unwrap_err().name, "kp");
    }
}
