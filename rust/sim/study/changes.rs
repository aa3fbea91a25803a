//! A flight's settings as a caller states them over a base [`FlightSpec`] (the paper's, a
//! preset's, a study's model), each `None` where not stated. [`FlightChanges::apply`] holds
//! the rules of how they combine, so that every front end (Python's keywords, the gymnasium
//! stepper, a calibration's fixed part) states them once: the preset first, then the rest;
//! a line's speed kept unless given; the attitude loop at the physics rate and the log at
//! the position-control rate; a windy flight's vehicle with the RotorS rotor drag unless it
//! states its own ([`default_rotor_drag`]).
//!
//! The settings a caller reads over the base's own value (the metric definitions, the
//! vehicle, the velocity-controller gains) and the wind, whose profile starts at the course's
//! altitude, are functions `apply` runs when that value is known: the metrics over the
//! preset's, the vehicle, the wind at the course's start, then the gains over those of the
//! vehicle as flown. Their error type `E` is the caller's (a Python exception, say).
use super::spec::{ControllerKind, FlightSpec, Waypoints};
use super::{Preset, DEFAULT_PID_GAINS};
use crate::control::{GeometricGains, Law};
use crate::error::ParamError;
use crate::reference::ReferenceShape;
use crate::sim::disturbance::default_rotor_drag;
use crate::sim::engine::SimConfig;
use crate::sim::metrics::MetricSpec;
use crate::uav::{Estimator, Noise, Wind, Y6Params};

/// A setting read over the base's value of it.
pub type Over<'a, T, E> = Box<dyn FnOnce(T) -> Result<T, E> + 'a>;

/// The wind, given the altitude \[m\] the course starts at.
pub type WindAt<'a, E> = Box<dyn FnOnce(f64) -> Result<Wind, E> + 'a>;

/// The settings a caller states over a [`FlightSpec`] (units as in the spec's fields).
pub struct FlightChanges<'a, E> {
    /// A preset's gains, reference and metrics, before everything else.
    pub preset: Option<Preset>,
    /// The metric definitions, over the base's (or the preset's).
    pub metrics: Option<Over<'a, MetricSpec, E>>,
    /// The FPID gains.
    pub kp: Option<f64>,
    /// See `kp`.
    pub kd: Option<f64>,
    /// See `kp`.
    pub ka: Option<f64>,
    /// See `kp`.
    pub kb: Option<f64>,
    /// The output law of the fuzzy PID.
    pub law: Option<Law>,
    /// The axis controller (the FPID by default).
    pub controller: Option<ControllerKind>,
    /// `(kp, ki, kd)` of a PID axis ([`DEFAULT_PID_GAINS`] by default).
    pub pid_gains: Option<(f64, f64, f64)>,
    /// Step or line; with `speed` \[m/s\], resolved over the base's reference.
    pub reference: Option<ReferenceShape>,
    /// A line's speed \[m/s\].
    pub speed: Option<f64>,
    /// The waypoints.
    pub waypoints: Option<Waypoints>,
    /// The hover at each waypoint \[s\].
    pub hover_time: Option<f64>,
    /// The altitude of the course \[m\].
    pub altitude: Option<f64>,
    /// What the controllers see through.
    pub estimator: Option<Estimator>,
    /// The axis controllers' anti-windup limit.
    pub integral_limit: Option<f64>,
    /// The axis controllers' derivative filter \[s\].
    pub derivative_filter: Option<f64>,
    /// The physics (and attitude-loop) step \[s\].
    pub physics_dt: Option<f64>,
    /// The position-control (and log) step \[s\].
    pub control_dt: Option<f64>,
    /// The vehicle over the base's, and whether it states its own rotor drag.
    pub vehicle: Option<(Over<'a, Y6Params, E>, bool)>,
    /// The velocity-controller gains over those of the vehicle as flown.
    pub velocity_gains: Option<Over<'a, GeometricGains, E>>,
    /// The wind, given the altitude \[m\] the course starts at.
    pub wind: Option<WindAt<'a, E>>,
    /// The sensor noise.
    pub noise: Option<Noise>,
    /// The seed of every random stream.
    pub seed: Option<u64>,
    /// The run (the realisation) within the seed.
    pub run: Option<u64>,
}

impl<E> Default for FlightChanges<'_, E> {
    fn default() -> Self {
        FlightChanges {
            preset: None,
            metrics: None,
            kp: None,
            kd: None,
            ka: None,
            kb: None,
            law: None,
            controller: None,
            pid_gains: None,
            reference: None,
            speed: None,
            waypoints: None,
            hover_time: None,
            altitude: None,
            estimator: None,
            integral_limit: None,
            derivative_filter: None,
            physics_dt: None,
            control_dt: None,
            vehicle: None,
            velocity_gains: None,
            wind: None,
            noise: None,
            seed: None,
            run: None,
        }
    }
}

impl<E: From<ParamError>> FlightChanges<'_, E> {
    /// `spec` with these settings (not validated: [`FlightSpec::validate`] does it).
    pub fn apply(self, mut spec: FlightSpec) -> Result<FlightSpec, E> {
        if let Some(p) = self.preset {
            spec.gains = p.gains;
            spec.course.kind = p.kind;
            spec.metrics = p.metrics;
        }
        if let Some(over) = self.metrics {
            spec.metrics = over(spec.metrics)?;
        }
        let g = &mut spec.gains;
        let gains = [
            (&mut g.kp, self.kp),
            (&mut g.kd, self.kd),
            (&mut g.ka, self.ka),
            (&mut g.kb, self.kb),
        ];
        for (gain, v) in gains {
            *gain = v.unwrap_or(*gain);
        }
        spec.law = self.law.unwrap_or(spec.law);
        let course = &mut spec.course;
        if let Some(w) = self.waypoints {
            course.waypoints = w;
        }
        course.hover_time = self.hover_time.unwrap_or(course.hover_time);
        course.altitude = self.altitude.or(course.altitude);
        course.kind = course.kind.resolve(self.reference, self.speed);
        let o = &mut spec.options;
        o.integral_limit = self.integral_limit.or(o.integral_limit);
        o.derivative_filter = self.derivative_filter.or(o.derivative_filter);
        let c = &spec.config;
        spec.config = SimConfig::with_rates(
            self.physics_dt.unwrap_or(c.physics_dt),
            self.control_dt.unwrap_or(c.control_dt),
        );
        let pid_gains = self.pid_gains.unwrap_or(DEFAULT_PID_GAINS);
        spec.axis = self.controller.unwrap_or_default().axis(pid_gains);
        let d = &mut spec.disturbance;
        d.estimator = self.estimator.unwrap_or(d.estimator);
        d.seed = self.seed.unwrap_or(d.seed);
        d.run = self.run.unwrap_or(d.run);
        let mut stated = false;
        if let Some((over, states_drag)) = self.vehicle {
            // keys the caller leaves out keep the base's vehicle (the paper's, a study's)
            spec.vehicle = over(spec.vehicle)?;
            stated = states_drag;
        }
        if let Some(wind) = self.wind {
            spec.disturbance.wind = wind(spec.course.start_altitude())?;
            match default_rotor_drag(&spec.disturbance.wind, false) {
                Some(drag) if !stated => spec.vehicle.rotor_drag = drag,
                _ => {}
            }
        }
        if let Some(n) = self.noise {
            spec.disturbance.noise = n;
        }
        if let Some(over) = self.velocity_gains {
            spec.velocity_gains = Some(over(spec.velocity_controller_gains())?);
        }
        Ok(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::ReferenceKind;
    use crate::sim::study::PRESETS;
    use crate::uav::{defaults::ROTORS_ROTOR_DRAG, WindLevel};

    type Changes<'a> = FlightChanges<'a, ParamError>;

    fn windy<'a>() -> Option<WindAt<'a, ParamError>> {
        Some(Box::new(|z| {
            "moderate".parse::<WindLevel>().unwrap().wind(z)
        }))
    }

    #[test]
    fn nothing_stated_is_the_base() {
        let base = FlightSpec::default();
        let out = Changes::default().apply(base.clone()).unwrap();
        assert_eq!(format!("{out:?}"), format!("{base:?}"));
    }

    #[test]
    fn the_preset_comes_first_and_a_gain_over_it() {
        let p = PRESETS[2];
        let c = Changes {
            preset: Some(p),
            kb: Some(0.125),
            ..Default::default()
        };
        let out = c.apply(FlightSpec::default()).unwrap();
        assert_eq!((out.gains.kp, out.gains.kb), (p.gains.kp, 0.125));
        assert_eq!(out.course.kind, p.kind);
    }

    #[test]
    fn a_speed_alone_changes_a_line_and_the_rates_follow_the_two_steps() {
        let base = FlightSpec::default();
        let c = Changes {
            reference: Some(ReferenceShape::Line),
            speed: Some(0.75),
            physics_dt: Some(0.002),
            ..Default::default()
        };
        let out = c.apply(base.clone()).unwrap();
        assert_eq!(out.course.kind, ReferenceKind::Line { speed: 0.75 });
        assert_eq!(out.config.attitude_dt, 0.002);
        assert_eq!(out.config.log_dt, base.config.control_dt);
    }

    #[test]
    fn a_windy_flight_gets_rotor_drag_unless_its_vehicle_states_its_own() {
        let base = FlightSpec::default();
        assert_ne!(base.vehicle.rotor_drag, ROTORS_ROTOR_DRAG);
        let windy_flight = |vehicle| {
            let c = Changes {
                wind: windy(),
                vehicle,
                ..Default::default()
            };
            c.apply(base.clone()).unwrap().vehicle.rotor_drag
        };
        assert_eq!(windy_flight(None), ROTORS_ROTOR_DRAG);
        let own = |stated| -> Option<(Over<'_, Y6Params, ParamError>, bool)> {
            Some((
                Box::new(|mut p: Y6Params| {
                    p.rotor_drag = 1e-4;
                    Ok(p)
                }),
                stated,
            ))
        };
        assert_eq!(windy_flight(own(true)), 1e-4);
        // a vehicle dict without rotor_drag: the rule applies over it
        assert_eq!(windy_flight(own(false)), ROTORS_ROTOR_DRAG);
        // calm air: the vehicle keeps its drag
        let calm = Changes::default().apply(base.clone()).unwrap();
        assert_eq!(calm.vehicle.rotor_drag, base.vehicle.rotor_drag);
    }
}
