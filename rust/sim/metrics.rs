//! Response metrics of Table II, defined once here and tested on signals with known answers.
//!
//! For every reference step (a segment whose target differs from its start on some axis, by
//! `delta = target - start`), on that axis, over the samples from the step time `t0` to the
//! next step (or the end of the flight):
//! * **overshoot** \[m\]: `max((y - target) sign(delta))` over the segment, or 0 if never past;
//! * **rise time** (10-90 %) \[s\]: time from the first crossing of `start + 0.1 delta` to the
//!   first crossing of `start + 0.9 delta`, crossings located by linear interpolation between
//!   samples; `None` if 90 % is never reached within the segment;
//! * **settling time** (5 % band) \[s\]: from `t0` to the moment after which `|y - target|`
//!   stays within `0.05 |delta|` until the segment ends (interpolated); `None` if the last
//!   sample of the segment is outside the band: it never settled.
//!
//! Aggregated over every step event of every axis: the mean overshoot, and the mean rise and
//! settling times, which are `None` (reported as "never") if any one event never got there.
//! The **mean squared error** \[m^2\] is the mean over all samples of `|p*(t) - p(t)|^2`.
//! (Table II prints its MSE in "m"; a squared error has unit m^2.)

/// Metrics of one step on one axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMetrics {
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// Time of the step \[s\].
    pub t0: f64,
    /// `target - start` \[m\].
    pub delta: f64,
    /// Overshoot past the target \[m\] (0 if never past).
    pub overshoot: f64,
    /// 10-90 % rise time \[s\]; `None`: never reached 90 %.
    pub rise_time: Option<f64>,
    /// 5 % settling time from the step \[s\]; `None`: never settled.
    pub settling_time: Option<f64>,
}

/// Table II for one flight.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightMetrics {
    /// Mean over all samples of `|p* - p|^2` \[m^2\].
    pub mse: f64,
    /// Mean overshoot over the step events \[m\].
    pub overshoot: f64,
    /// Mean rise time \[s\]; `None` if any event never rose.
    pub rise_time: Option<f64>,
    /// Mean settling time \[s\]; `None` if any event never settled.
    pub settling_time: Option<f64>,
    /// Every step event.
    pub steps: Vec<StepMetrics>,
}

/// Time at which the segment `(t[i-1], y[i-1]) -> (t[i], y[i])` reaches `level`.
fn cross(t: &[f64], y: &[f64], i: usize, level: f64) -> f64 {
    if i == 0 || y[i] == y[i - 1] {
        return t[i];
    }
    let f = (level - y[i - 1]) / (y[i] - y[i - 1]);
    t[i - 1] + f.clamp(0.0, 1.0) * (t[i] - t[i - 1])
}

/// Metrics of one step response: samples `(t, y)` from the step time on (the first sample is
/// taken as the step time `t0`), from `start` to `target`.
pub fn step_response(
    t: &[f64],
    y: &[f64],
    start: f64,
    target: f64,
) -> (f64, Option<f64>, Option<f64>) {
    let delta = target - start;
    if t.is_empty() || delta == 0.0 {
        return (0.0, None, None);
    }
    let sign = delta.signum();
    let t0 = t[0];
    // progress in units of the step: 0 at start, 1 at target
    let g = |v: f64| (v - start) / delta;
    // NaN samples make every figure NaN / None instead of being skipped by `max`
    if y.iter().any(|v| v.is_nan()) {
        return (f64::NAN, None, None);
    }
    let overshoot = y
        .iter()
        .map(|&v| (v - target) * sign)
        .fold(0.0f64, f64::max);
    let first = |frac: f64| {
        y.iter()
            .position(|&v| g(v) >= frac)
            .map(|i| cross(t, y, i, start + frac * delta))
    };
    let rise_time = match (first(0.1), first(0.9)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let band = 0.05 * delta.abs();
    let outside = |v: f64| (v - target).abs() > band;
    let settling_time = match y.iter().rposition(|&v| outside(v)) {
        None => Some(0.0),
        Some(j) if j + 1 == y.len() => None,
        Some(j) => {
            // the band edge crossed between samples j and j + 1
            let edge = if y[j] > target {
                target + band
            } else {
                target - band
            };
            Some(cross(t, y, j + 1, edge) - t0)
        }
    };
    (overshoot, rise_time, settling_time)
}

/// Table II metrics of a flight: log times `t`, positions `p` (row-major n x 3), reference
/// positions `r` (n x 3), and the step times with their start and target positions.
pub fn flight_metrics(
    t: &[f64],
    p: &[f64],
    r: &[f64],
    steps: &[(f64, [f64; 3], [f64; 3])],
) -> FlightMetrics {
    let n = t.len();
    let mse = if n == 0 {
        f64::NAN
    } else {
        (0..n)
            .map(|k| {
                (0..3)
                    .map(|i| (r[3 * k + i] - p[3 * k + i]).powi(2))
                    .sum::<f64>()
            })
            .sum::<f64>()
            / n as f64
    };
    let mut events = Vec::new();
    for (s, &(t0, from, to)) in steps.iter().enumerate() {
        let t_end = steps.get(s + 1).map_or(f64::INFINITY, |x| x.0);
        let lo = t.partition_point(|&x| x < t0);
        let hi = t.partition_point(|&x| x < t_end);
        if lo >= hi {
            continue;
        }
        for axis in 0..3 {
            if from[axis] == to[axis] {
                continue;
            }
            let y: Vec<f64> = (lo..hi).map(|k| p[3 * k + axis]).collect();
            let (overshoot, rise_time, settling_time) =
                step_response(&t[lo..hi], &y, from[axis], to[axis]);
            events.push(StepMetrics {
                axis,
                t0,
                delta: to[axis] - from[axis],
                overshoot,
                rise_time,
                settling_time,
            });
        }
    }
    let mean = |v: Vec<f64>| {
        if v.is_empty() {
            0.0
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let mean_opt = |f: fn(&StepMetrics) -> Option<f64>| -> Option<f64> {
        let v: Option<Vec<f64>> = events.iter().map(f).collect();
        v.filter(|v| !v.is_empty()).map(mean)
    };
    FlightMetrics {
        mse,
        overshoot: mean(events.iter().map(|e| e.overshoot).collect()),
        rise_time: mean_opt(|e| e.rise_time),
        settling_time: mean_opt(|e| e.settling_time),
        steps: events,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, dt: f64) -> Vec<f64> {
        (0..n).map(|k| k as f64 * dt).collect()
    }

    #[test]
    fn first_order_response_has_the_textbook_figures() {
        // y = 1 - exp(-t / tau): rise 10-90 % = tau ln 9, 5 % settling = tau ln 20, no overshoot
        let tau = 0.7;
        let t = grid(20001, 0.001);
        let y: Vec<f64> = t
            .iter()
            .map(|&s| 2.0 + 3.0 * (1.0 - (-s / tau).exp()))
            .collect();
        let (os, rise, settle) = step_response(&t, &y, 2.0, 5.0);
        assert_eq!(os, 0.0);
        assert!((rise.unwrap() - tau * 9f64.ln()).abs() < 1e-6);
        assert!((settle.unwrap() - tau * 20f64.ln()).abs() < 1e-6);
    }

    #[test]
    fn second_order_overshoot_matches_the_damping_ratio() {
        // unit step of a standard second-order system: overshoot exp(-zeta pi / sqrt(1 - zeta^2))
        let (zeta, wn) = (0.3f64, 2.0f64);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let t = grid(30001, 0.001);
        let y: Vec<f64> = t
            .iter()
            .map(|&s| {
                1.0 - (-zeta * wn * s).exp()
                    * ((wd * s).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * s).sin())
            })
            .collect();
        // a downward step of -10 m scaled from it: the sign convention must hold too
        let down: Vec<f64> = y.iter().map(|v| 10.0 - 10.0 * v).collect();
        let (os, _, settle) = step_response(&t, &down, 10.0, 0.0);
        let expect = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp() * 10.0;
        assert!((os - expect).abs() < 1e-4, "{os} vs {expect}");
        // settles: the envelope exp(-zeta wn t)/sqrt(1-zeta^2) drops under 5 % by ~ 5.05 s
        let s = settle.unwrap();
        assert!(s > 3.0 && s < 5.2, "{s}");
    }

    #[test]
    fn nan_samples_are_not_skipped() {
        let t = grid(10, 0.1);
        let mut y = vec![1.0; 10];
        y[4] = f64::NAN;
        let (os, rise, settle) = step_response(&t, &y, 0.0, 1.0);
        assert!(os.is_nan() && rise.is_none() && settle.is_none());
    }

    #[test]
    fn never_settling_and_never_rising_are_none() {
        let t = grid(1000, 0.01);
        let osc: Vec<f64> = t.iter().map(|&s| 1.0 + 0.5 * (5.0 * s).sin()).collect();
        assert_eq!(step_response(&t, &osc, 0.0, 1.0).2, None);
        let slow: Vec<f64> = t.iter().map(|&s| 0.05 * s).collect();
        let (_, rise, settle) = step_response(&t, &slow, 0.0, 1.0);
        assert_eq!((rise, settle), (None, None));
    }

    #[test]
    fn flight_metrics_aggregate_per_axis_events() {
        // two steps: x 0 -> 1 at t = 0 (perfect tracking), y 0 -> 10 at t = 1 (first order)
        let t = grid(2001, 0.001);
        let mut p = vec![0.0; 3 * t.len()];
        let mut r = vec![0.0; 3 * t.len()];
        for (k, &s) in t.iter().enumerate() {
            p[3 * k] = 1.0;
            r[3 * k] = 1.0;
            if s >= 1.0 {
                r[3 * k + 1] = 10.0;
                p[3 * k + 1] = 10.0 * (1.0 - (-(s - 1.0) / 0.1).exp());
            }
        }
        let steps = [
            (0.0, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            (1.0, [1.0, 0.0, 0.0], [1.0, 10.0, 0.0]),
        ];
        let m = flight_metrics(&t, &p, &r, &steps);
        assert_eq!(m.steps.len(), 2);
        assert_eq!(m.steps[0].settling_time, Some(0.0));
        assert!((m.steps[1].rise_time.unwrap() - 0.1 * 9f64.ln()).abs() < 1e-6);
        assert!((m.rise_time.unwrap() - m.steps[1].rise_time.unwrap() / 2.0).abs() < 1e-6);
        // mse = mean of (10 exp(-(t-1)/0.1))^2 over the samples after t = 1 (about 5 = 100 * 0.05)
        let exact: f64 = t
            .iter()
            .filter(|&&s| s >= 1.0)
            .map(|&s| 100.0 * (-2.0 * (s - 1.0) / 0.1).exp())
            .sum::<f64>()
            / t.len() as f64;
        assert!((m.mse - exact).abs() < 1e-9);
    }
}
