//! A flight one control period at a time, its outer loop left to the caller: the plant, the
//! geometric velocity controller, the environment and the 1 kHz inner loop of
//! [`crate::sim::study::fly`], with the velocity command of each period given from outside
//! (a reinforcement-learning agent, a policy written elsewhere).
//!
//! A period is the closed loop of [`Simulator::run_in`] (its two halves,
//! `Simulator::decide` and `Simulator::advance`) over `control_dt / physics_dt` physics
//! steps with the command held: a [`crate::control::ConstantVelocity`] stands in for the
//! position controller. The loop stops after the measurement that opens the next period, so
//! the caller sees exactly what the position controller of `fly` would see there: driven by the
//! commands that controller gives, a stepper flies `fly`'s flight bit for bit.
//!
//! A period may instead hold a collective thrust and body rates ([`Stepper::step_rates`]):
//! the geometric controller gives way to its rate loop ([`crate::control::rates`]), the rest
//! of the loop (allocation, motors, dynamics, sensors, wind) is the same.
use nalgebra::Vector3;

use super::disturbance::{Disturbance, Environment, Surroundings};
use super::engine::{Carry, Simulator};
use super::error::FlightError;
use super::log::SimLog;
use crate::control::{ConstantVelocity, RateController, RatesCommand, VelocityCommand};
use crate::error::{Expected, ParamError};
use crate::reference::Reference;
use crate::uav::State;

/// Length of [`Observed::observation`]: position error (3), measured velocity (3), attitude
/// (the rotation matrix by rows, 9), measured angular velocity (3), reference velocity (3).
pub const OBSERVATION_LEN: usize = 21;

/// What a period ends with: what the controllers see at its end and the truth beside it.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct Observed {
    /// Time at the end of the period \[s\].
    pub t: f64,
    /// `p_ref(t) - p` (3) \[m\], `v` (3) \[m/s\], `R` by rows (9), `omega` (3) \[rad/s\],
    /// `v_ref(t)` (3) \[m/s\]: the measured state (through the sensors, and the navigation
    /// filter if one is flown), as the position controller of eq. (21) sees it.
    #[cfg_attr(feature = "python", pyo3(into_py_with = crate::pyfield::column))]
    pub observation: Vec<f64>,
    /// True position, world \[m\].
    #[cfg_attr(feature = "python", pyo3(into_py_with = crate::pyfield::column))]
    pub position: Vec<f64>,
    /// True velocity, world \[m/s\].
    #[cfg_attr(feature = "python", pyo3(into_py_with = crate::pyfield::column))]
    pub velocity: Vec<f64>,
    /// Reference position at `t` \[m\].
    #[cfg_attr(feature = "python", pyo3(into_py_with = crate::pyfield::column))]
    pub reference: Vec<f64>,
    /// Whether `t` is the episode's end (its duration): no further period.
    pub last: bool,
}

/// The plant, its controller and environment of one flight, stepped one control period at a
/// time ([`Stepper::step`]) from [`Stepper::reset`].
#[derive(Clone, Debug)]
pub struct Stepper {
    sim: Simulator,
    /// The rate part of the geometric controller, for [`Stepper::step_rates`].
    rates: RateController,
    reference: Reference,
    disturbance: Disturbance,
    gravity: f64,
    initial: State,
    duration: f64,
    environment: Environment,
    state: State,
    /// The measurement that opens the current period.
    seen: State,
    carry: Carry,
    log: SimLog,
    /// Whether the last period failed: no further one until a reset.
    failed: bool,
}

impl Stepper {
    /// `sim` flying from `initial` along `reference` through `disturbance` (its accelerometer
    /// feels `gravity` \[m/s^2\]) for `duration` seconds, rounded up to whole control periods.
    /// Reset with the disturbance's own seed and run.
    pub fn new(
        sim: Simulator,
        reference: Reference,
        disturbance: Disturbance,
        gravity: f64,
        initial: State,
        duration: f64,
    ) -> Result<Self, FlightError> {
        sim.vehicle().validate_state(&initial)?;
        crate::check::positive("duration", duration)?;
        let steps = sim.config().steps(duration)?;
        let every = sim.ratios().control;
        let n_steps = steps.div_ceil(every) * every;
        let duration = n_steps as f64 * sim.config().physics_dt;
        let (seed, run) = (disturbance.seed, disturbance.run);
        let mut stepper = Stepper {
            carry: Carry::start(n_steps, sim.vehicle(), &initial),
            state: initial.clone(),
            seen: initial.clone(),
            environment: Environment::none(),
            log: SimLog::default(),
            rates: sim.controller().rate_loop(),
            sim,
            reference,
            disturbance,
            gravity,
            initial,
            duration,
            failed: false,
        };
        stepper.reset(seed, run)?;
        Ok(stepper)
    }

    /// Back to the start with the random streams of `seed` and `run` (the wind's turbulence
    /// and the sensor noise, as [`Disturbance`] draws them): the observation at `t = 0`.
    pub fn reset(&mut self, seed: u64, run: u64) -> Result<Observed, FlightError> {
        self.disturbance.seed = seed;
        self.disturbance.run = run;
        let ratios = self.sim.ratios();
        self.environment = self.disturbance.environment_with_gravity(
            self.sim.config().physics_dt,
            ratios.control,
            ratios.attitude,
            self.gravity,
        )?;
        let n_steps = self.carry.n_steps;
        self.log.clear_and_reserve_with(
            self.sim.log_len(self.duration)?,
            self.environment.navigates(),
        )?;
        self.state.clone_from(&self.initial);
        self.carry = Carry::start(n_steps, self.sim.vehicle(), &self.state);
        self.failed = false;
        let seen = self.environment.measure(0, &self.state)?;
        self.seen.clone_from(seen);
        Ok(self.observed())
    }

    /// One control period with `command` held: the velocity (world, \[m/s\]) and yaw \[rad\]
    /// the geometric controller tracks. A non-finite command is a [`ParamError`] naming
    /// `action`, before anything moves; so is a step past the episode's end or after a failed
    /// period. A divergence ends the episode (reset to fly again).
    pub fn step(&mut self, command: &VelocityCommand) -> Result<Observed, FlightError> {
        self.check_open()?;
        if !command.is_finite() {
            let v = command.velocity;
            return Err(ParamError::new(
                "action",
                &[v.x, v.y, v.z, command.yaw][..],
                Expected::Finite,
            )
            .into());
        }
        self.period(Held::Velocity(ConstantVelocity(*command)))
    }

    /// One control period with a collective thrust \[N\] and body rates \[rad/s\] held, in
    /// place of the geometric controller: its rate loop ([`RateController`], the same
    /// `k_Omega`) turns them into rotor commands at the controller's rate, the allocation,
    /// motors, dynamics, sensors and wind are those of [`Stepper::step`]. A thrust outside
    /// `[0, max_thrust]` or not finite is a [`ParamError`] naming `thrust`, non-finite rates
    /// one naming `rates`, before anything moves; the end of the episode and a failed period
    /// as for [`Stepper::step`]. Such a period logs no velocity command: the log's desired
    /// velocity and yaw are the last velocity command's (zero if none), its rotor commands
    /// those of the rate loop.
    pub fn step_rates(&mut self, command: &RatesCommand) -> Result<Observed, FlightError> {
        self.check_open()?;
        self.rates.check(command)?;
        self.period(Held::Rates(*command))
    }

    /// An error unless a period can be flown.
    fn check_open(&self) -> Result<(), ParamError> {
        if self.is_over() {
            return Err(ParamError::custom(
                "t",
                self.time(),
                "the episode is over: reset it before the next step",
            ));
        }
        Ok(())
    }

    /// One control period with `command` held ([`Stepper::step`] or [`Stepper::step_rates`]).
    pub fn fly(&mut self, command: Command) -> Result<Observed, FlightError> {
        match command {
            Command::Velocity([vx, vy, vz, yaw]) => {
                self.step(&VelocityCommand::new(Vector3::new(vx, vy, vz), yaw))
            }
            Command::Rates([f, p, q, r]) => {
                self.step_rates(&RatesCommand::new(f, Vector3::new(p, q, r)))
            }
        }
    }

    /// The checks [`Stepper::fly`] makes of `command` before anything moves, the command's
    /// first, then the end of the episode.
    fn check(&self, command: Command) -> Result<(), ParamError> {
        match command {
            Command::Velocity(c) if !c.iter().all(|x| x.is_finite()) => {
                return Err(ParamError::new("action", &c[..], Expected::Finite));
            }
            Command::Velocity(_) => {}
            Command::Rates([f, p, q, r]) => {
                self.rates
                    .check(&RatesCommand::new(f, Vector3::new(p, q, r)))?;
            }
        }
        self.check_open()
    }

    /// One control period with `held`, checked: every physics step of it the decision
    /// ([`Simulator::decide`] or `Simulator::decide_rates`) and `Simulator::advance`, then the
    /// measurement that opens the next period.
    fn period(&mut self, mut held: Held) -> Result<Observed, FlightError> {
        let k0 = self.carry.k;
        self.failed = true;
        let fixed = self.sim.fixed();
        let never = || false;
        let every = self.sim.ratios().control;
        for k in k0..k0 + every {
            // the period's first step: the controllers see the measurement already taken
            let seen = if k == k0 {
                &self.seen
            } else {
                self.environment.measure(k, &self.state)?
            };
            match &mut held {
                Held::Velocity(source) => {
                    self.sim.decide(&fixed, k, seen, source, &mut self.carry)?
                }
                Held::Rates(command) => {
                    self.sim
                        .decide_rates(&fixed, seen, &self.rates, command, &mut self.carry)
                }
            }
            self.sim.advance(
                &fixed,
                k,
                &mut self.state,
                &mut self.log,
                &mut self.carry,
                &never,
                &mut self.environment,
            )?;
        }
        let seen = self.environment.measure(k0 + every, &self.state)?;
        self.seen.clone_from(seen);
        self.failed = false;
        Ok(self.observed())
    }

    /// The observation and the truth at the top of the current period (after a failed
    /// period: its last measurement and the offending state).
    pub fn observed(&self) -> Observed {
        let t = self.time();
        let (p_ref, v_ref) = self.reference.sample(t);
        let s = &self.seen;
        let e = p_ref - s.position;
        let mut observation = Vec::with_capacity(OBSERVATION_LEN);
        observation.extend_from_slice(e.as_slice());
        observation.extend_from_slice(s.velocity.as_slice());
        for i in 0..3 {
            observation.extend((0..3).map(|j| s.rotation[(i, j)]));
        }
        observation.extend_from_slice(s.angular_velocity.as_slice());
        observation.extend_from_slice(v_ref.as_slice());
        let vec = |v: &Vector3<f64>| v.as_slice().to_vec();
        Observed {
            t,
            observation,
            position: vec(&self.state.position),
            velocity: vec(&self.state.velocity),
            reference: vec(&p_ref),
            last: self.carry.k >= self.carry.n_steps,
        }
    }

    /// Whether no further period can be flown before a reset: the episode reached its end, or
    /// its last period failed.
    pub fn is_over(&self) -> bool {
        self.failed || self.carry.k >= self.carry.n_steps
    }

    /// Time at the top of the current period \[s\].
    pub fn time(&self) -> f64 {
        self.carry.k as f64 * self.sim.config().physics_dt
    }

    /// The episode's length \[s\] (whole control periods).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The true state now (the offending one after a divergence).
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The reference flown.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The wind and noise flown, with the seed and run of the last reset.
    pub fn disturbance(&self) -> &Disturbance {
        &self.disturbance
    }

    /// The rate loop of [`Stepper::step_rates`].
    pub fn rate_loop(&self) -> &RateController {
        &self.rates
    }

    /// The simulator (vehicle, controller, rates).
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// The flight so far, sampled at the start of every period flown: `fly`'s log of the same
    /// flight, but for its sample at the end of a course of whole periods (which opens no
    /// period).
    pub fn log(&self) -> &SimLog {
        &self.log
    }
}

/// A command held for one period, as its four numbers: a velocity command of
/// [`Stepper::step`] or a thrust and body rates of [`Stepper::step_rates`]. A replay
/// records them; a fleet takes one per vehicle ([`step_all`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// `[vx, vy, vz, yaw]` \[m/s, rad\].
    Velocity([f64; 4]),
    /// `[thrust, p, q, r]` \[N, rad/s\].
    Rates([f64; 4]),
}

impl Command {
    /// The kind of a velocity command, as a replay's record spells it.
    pub const VELOCITY: &'static str = "velocity";
    /// The kind of a thrust and rates command, as a replay's record spells it.
    pub const RATES: &'static str = "thrust_rates";

    /// `(kind, numbers)`, the command's record.
    pub fn to_record(self) -> (&'static str, [f64; 4]) {
        match self {
            Command::Velocity(c) => (Self::VELOCITY, c),
            Command::Rates(c) => (Self::RATES, c),
        }
    }

    /// The command of a record; an unknown kind is an error naming `name`.
    pub fn from_record(name: &'static str, kind: &str, c: [f64; 4]) -> Result<Self, ParamError> {
        match kind {
            Self::VELOCITY => Ok(Command::Velocity(c)),
            Self::RATES => Ok(Command::Rates(c)),
            _ => Err(ParamError::custom(
                name,
                kind,
                format!(
                    "a command's kind must be {:?} or {:?}",
                    Self::VELOCITY,
                    Self::RATES
                ),
            )),
        }
    }
}

/// Vehicles [`step_all`] steps between two polls of its `interrupted` (some milliseconds of
/// work).
pub const POLL_EVERY: usize = 1024;

/// What one period of many steppers ends with ([`step_all`]): entry `i` (row `i` of each
/// array) is vehicle `i`'s.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct Steps {
    /// Time at the end of the period \[s\], `(n,)`.
    #[cfg_attr(feature = "python", pyo3(into_py_with = crate::pyfield::column))]
    pub t: Vec<f64>,
    /// The observations, `(n, 21)`.
    #[cfg_attr(feature = "python", pyo3(into_py_with = crate::pyfield::observations))]
    pub observation: Vec<f64>,
    /// True positions, `(n, 3)` \[m\].
    #[cfg_attr(feature = "python", pyo3(into_py_with = crate::pyfield::rows3))]
    pub position: Vec<f64>,
    /// True velocities, `(n, 3)` \[m/s\].
    #[cfg_attr(feature = "python", pyo3(into_py_with = crate::pyfield::rows3))]
    pub velocity: Vec<f64>,
    /// Reference positions, `(n, 3)` \[m\].
    #[cfg_attr(feature = "python", pyo3(into_py_with = crate::pyfield::rows3))]
    pub reference: Vec<f64>,
    /// Whether each vehicle's episode ends at `t`.
    pub last: Vec<bool>,
    /// Why a vehicle's period failed (a divergence), else None.
    pub error: Vec<Option<String>>,
}

/// One period of each stepper with its command (`None`: left as it is, its observation
/// repeated), as a vectorised environment steps. Every command is checked before any vehicle
/// moves, its parameter named for the vehicle (`action[3]`, `t[0]`), so that a bad one leaves
/// all where they were; a vehicle whose period fails (a divergence) reports it in
/// [`Steps::error`] and the others fly on. `interrupted` is polled every [`POLL_EVERY`]
/// vehicles: a stopped call leaves the vehicles stepped so far stepped.
pub fn step_all(
    steppers: &mut [Stepper],
    commands: &[Option<Command>],
    interrupted: &dyn Fn() -> bool,
) -> Result<Steps, FlightError> {
    for (i, (s, c)) in steppers.iter().zip(commands).enumerate() {
        if let Some(c) = c {
            s.check(*c).map_err(|e| ParamError {
                name: format!("{}[{i}]", e.name).into(),
                ..e
            })?;
        }
    }
    let n = steppers.len();
    let mut out = Steps {
        t: Vec::with_capacity(n),
        observation: Vec::with_capacity(n * OBSERVATION_LEN),
        position: Vec::with_capacity(3 * n),
        velocity: Vec::with_capacity(3 * n),
        reference: Vec::with_capacity(3 * n),
        last: Vec::with_capacity(n),
        error: Vec::with_capacity(n),
    };
    for (i, (s, c)) in steppers.iter_mut().zip(commands).enumerate() {
        if i % POLL_EVERY == POLL_EVERY - 1 && interrupted() {
            return Err(FlightError::Interrupted { t: s.time() });
        }
        let (o, error) = match c.map(|c| s.fly(c)) {
            Some(Ok(o)) => (o, None),
            Some(Err(e)) => (s.observed(), Some(e.to_string())),
            None => (s.observed(), None),
        };
        out.t.push(o.t);
        out.observation.extend_from_slice(&o.observation);
        out.position.extend_from_slice(&o.position);
        out.velocity.extend_from_slice(&o.velocity);
        out.reference.extend_from_slice(&o.reference);
        out.last.push(o.last);
        out.error.push(error);
    }
    Ok(out)
}

/// What a period holds.
enum Held {
    /// A velocity command, through the geometric controller.
    Velocity(ConstantVelocity),
    /// A thrust and body rates, through the rate loop.
    Rates(RatesCommand),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{AxisController, Fpid};
    use crate::sim::study::{fly, stepper, FlightSpec, PAPER_SETTINGS};
    use crate::uav::Noise;

    /// The position controller of `fly` on a stepper's observations: the stepper's log is
    /// `fly`'s, bit for bit, but for the last sample (the end of the course opens no period).
    fn same_as_fly(spec: &FlightSpec) {
        let flown = fly(spec).unwrap();
        let mut s = stepper(spec, None).unwrap();
        let axis = Fpid::new(spec.gains, spec.fou, spec.options).unwrap();
        let mut axes = [axis.clone(), axis.clone(), axis];
        let dt = spec.config.control_dt;
        let mut out = s
            .reset(spec.disturbance.seed, spec.disturbance.run)
            .unwrap();
        while !out.last {
            let o = &out.observation;
            let mut v = Vector3::zeros();
            for (i, a) in axes.iter_mut().enumerate() {
                v[i] = a.step(o[i], o[18 + i] - o[3 + i], dt);
            }
            out = s.step(&VelocityCommand::new(v, 0.0)).unwrap();
        }
        let (a, b) = (s.log(), &flown.log);
        // a course of whole periods: fly logs its end too; else the stepper flies on to the
        // end of the period that holds the course's end, which fly does not log
        let whole = (s.duration() - b.t[b.len() - 1]).abs() < 1e-9;
        assert_eq!(a.len() + usize::from(whole), b.len());
        for ((name, x), (_, y)) in a.series().into_iter().zip(b.series()) {
            let n = x.len().min(y.len());
            assert!(n > 0, "{name}");
            let same = x
                .iter()
                .zip(&y[..n])
                .all(|(p, q)| p.to_bits() == q.to_bits());
            assert!(same, "{name}");
        }
        if whole {
            let last = b.position.len() - 3;
            assert_eq!(out.position, b.position[last..].to_vec());
        }
    }

    #[test]
    fn a_stepper_driven_by_the_position_controller_flies_fly() {
        let mut spec = FlightSpec::paper(PAPER_SETTINGS[1]);
        spec.course.waypoints = crate::sim::study::Waypoints::Paper(3);
        same_as_fly(&spec);
        spec.disturbance.noise = Noise::CONSUMER;
        spec.disturbance.seed = 7;
        same_as_fly(&spec);
    }

    /// A one-waypoint course (hover at the start) of `duration` seconds, periods of
    /// `control_dt`, with the motors' time constants scaled by `motor_lag`.
    fn hovering(duration: f64, control_dt: f64, motor_lag: f64) -> Stepper {
        let mut spec = FlightSpec::paper(PAPER_SETTINGS[1]);
        spec.course.waypoints = crate::sim::study::Waypoints::Paper(1);
        spec.config = crate::sim::SimConfig::with_rates(1e-3, control_dt);
        spec.vehicle.motor_time_constant_up *= motor_lag;
        spec.vehicle.motor_time_constant_down *= motor_lag;
        stepper(&spec, Some(duration)).unwrap()
    }

    #[test]
    fn the_hover_thrust_without_rates_holds_the_hover() {
        let mut s = hovering(5.0, 0.01, 1.0);
        let start = s.reset(0, 0).unwrap();
        let hover = RatesCommand::new(s.rate_loop().hover_thrust(), Vector3::zeros());
        let mut out = start.clone();
        while !out.last {
            out = s.step_rates(&hover).unwrap();
        }
        assert_eq!(out.t, 5.0);
        let moved = out
            .position
            .iter()
            .zip(&start.position)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(moved < 1e-9, "moved {moved} m: {:?}", out.position);
        assert!(out.velocity.iter().all(|v| v.abs() < 1e-9), "{out:?}");
        let st = s.state();
        assert!(st.angular_velocity.amax() < 1e-12, "{st:?}");
        assert!((st.rotation - nalgebra::Matrix3::identity()).amax() < 1e-12);
    }

    /// After a step of the roll-rate command from hover to `rate` \[rad/s\]: the time \[s\]
    /// at which the roll rate first reaches `1 - 1/e` of `rate`, the largest pitch or yaw
    /// rate on the way and the body rates at the end of `duration`.
    fn roll_rate_step(motor_lag: f64, rate: f64, duration: f64) -> (f64, f64, Vector3<f64>) {
        let mut s = hovering(duration, 1e-3, motor_lag);
        s.reset(0, 0).unwrap();
        let cmd = RatesCommand::new(s.rate_loop().hover_thrust(), Vector3::new(rate, 0.0, 0.0));
        let target = rate * (1.0 - (-1.0f64).exp());
        let (mut before, mut t_before, mut rise, mut cross) = (0.0, 0.0, None, 0.0f64);
        let mut out = s.observed();
        while !out.last {
            out = s.step_rates(&cmd).unwrap();
            let w = s.state().angular_velocity;
            cross = cross.max(w.y.abs()).max(w.z.abs());
            if rise.is_none() && rate * (w.x - target) >= 0.0 {
                // linear between the two samples around the crossing
                rise = Some(t_before + (out.t - t_before) * (target - before) / (w.x - before));
            }
            (before, t_before) = (w.x, out.t);
        }
        (rise.unwrap(), cross, s.state().angular_velocity)
    }

    #[test]
    fn a_commanded_roll_rate_is_reached_with_the_rate_loops_time_constant() {
        let s = hovering(1.0, 0.01, 1.0);
        let tau = s.rate_loop().time_constants();
        assert!((tau.x - 1.0 / 32.0).abs() < 1e-12, "{tau:?}");
        // near-instant motors: the first-order response J w' = -k_Omega (w - w_d) of the
        // module equations, about the roll axis alone (diagonal inertia, exact allocation);
        // after 0.3 s = 9.6 tau the error is exp(-9.6) = 7e-5 of the step
        let (rise, cross, end) = roll_rate_step(1e-3, 1.0, 0.3);
        assert!(
            (rise - tau.x).abs() < 0.03 * tau.x,
            "{rise} s against {} s",
            tau.x
        );
        assert!(cross < 1e-9, "{cross}");
        assert!((end.x - 1.0).abs() < 1e-4, "{end:?}");
        // the default motors (12.5 ms up, 25 ms down) slow it, by less than the slower
        // time constant; their asymmetry (the rotors speeding up lead those slowing down)
        // disturbs pitch and thrust on the way, which the loop takes out again
        let (rise, _, end) = roll_rate_step(1.0, 1.0, 0.3);
        assert!(
            rise > tau.x && rise < tau.x + 0.025,
            "{rise} s against {} s",
            tau.x
        );
        assert!((end - Vector3::x()).amax() < 1e-2, "{end:?}");
        // the other way round
        let (rise, _, end) = roll_rate_step(1.0, -1.0, 0.3);
        assert!(
            rise > tau.x && rise < tau.x + 0.025,
            "{rise} s against {} s",
            tau.x
        );
        assert!((end + Vector3::x()).amax() < 1e-2, "{end:?}");
    }

    #[test]
    fn bad_thrust_and_rates_are_refused_before_anything_moves() {
        let mut s = hovering(1.0, 0.01, 1.0);
        s.reset(0, 0).unwrap();
        let max = s.rate_loop().max_thrust();
        for (f, w, name) in [
            (-1.0, 0.0, "thrust"),
            (max * 1.01, 0.0, "thrust"),
            (f64::NAN, 0.0, "thrust"),
            (10.0, f64::INFINITY, "rates"),
        ] {
            let e = s
                .step_rates(&RatesCommand::new(f, Vector3::new(0.0, w, 0.0)))
                .unwrap_err();
            match e {
                FlightError::Param(p) => assert_eq!(p.name, name),
                other => panic!("{other}"),
            }
            assert_eq!(s.time(), 0.0);
        }
        // and the episode goes on
        assert!(s
            .step_rates(&RatesCommand::new(max, Vector3::zeros()))
            .is_ok());
    }

    #[test]
    fn velocity_and_rate_periods_mix_and_replay_identically() {
        let mut s = hovering(1.0, 0.01, 1.0);
        let fly_it = |s: &mut Stepper| {
            s.reset(3, 1).unwrap();
            let f = s.rate_loop().hover_thrust() * 1.1;
            let mut outs = vec![];
            for i in 0..20 {
                outs.push(
                    if i % 3 == 0 {
                        s.step(&VelocityCommand::new(Vector3::new(0.5, 0.0, 0.2), 0.3))
                    } else {
                        s.step_rates(&RatesCommand::new(f, Vector3::new(0.2, -0.1, 0.3)))
                    }
                    .unwrap(),
                );
            }
            outs
        };
        let a = fly_it(&mut s);
        let b = fly_it(&mut s);
        assert_eq!(a, b);
    }

    #[test]
    fn bad_commands_and_the_end_of_an_episode() {
        let spec = FlightSpec::paper(PAPER_SETTINGS[1]);
        let mut s = stepper(&spec, Some(0.025)).unwrap();
        assert_eq!(s.duration(), 0.03);
        let nan = VelocityCommand::new(Vector3::new(f64::NAN, 0.0, 0.0), 0.0);
        let e = s.step(&nan).unwrap_err().to_string();
        assert!(e.contains("action"), "{e}");
        assert_eq!(s.time(), 0.0);
        let hover = VelocityCommand::default();
        assert!(!s.step(&hover).unwrap().last);
        assert!(!s.step(&hover).unwrap().last);
        assert!(s.step(&hover).unwrap().last);
        assert!(s.step(&hover).is_err());
        let first = s.reset(0, 0).unwrap();
        assert_eq!(first.t, 0.0);
        assert_eq!(s.log().len(), 0);
        let again = s.step(&hover).unwrap();
        s.reset(0, 0).unwrap();
        assert_eq!(s.step(&hover).unwrap(), again);
    }

    #[test]
    fn a_fleet_checks_every_command_before_any_vehicle_moves() {
        let spec = FlightSpec::paper(PAPER_SETTINGS[1]);
        let one = stepper(&spec, Some(0.02)).unwrap();
        let mut fleet = vec![one.clone(), one.clone(), one];
        let never = || false;
        let hover = Some(Command::Velocity([0.0; 4]));
        let bad = Some(Command::Velocity([0.0, f64::NAN, 0.0, 0.0]));
        let e = step_all(&mut fleet, &[hover, None, bad], &never).unwrap_err();
        assert!(e.to_string().contains("action[2]"), "{e}");
        assert!(fleet.iter().all(|s| s.time() == 0.0));
        let out = step_all(&mut fleet, &[hover, None, hover], &never).unwrap();
        assert_eq!(out.t, [0.01, 0.0, 0.01]);
        assert_eq!(out.observation.len(), 3 * OBSERVATION_LEN);
        assert_eq!(out.error, [None, None, None]);
        let rates = Some(Command::Rates([-1.0, 0.0, 0.0, 0.0]));
        let e = step_all(&mut fleet, &[None, rates, None], &never).unwrap_err();
        assert!(e.to_string().contains("thrust[1]"), "{e}");
        step_all(&mut fleet, &[hover, None, None], &never).unwrap();
        let e = step_all(&mut fleet, &[hover, None, None], &never).unwrap_err();
        assert!(e.to_string().contains("t[0]"), "{e}");
        let replayed = Command::from_record("state", "thrust_rates", [1.0; 4]).unwrap();
        assert_eq!(replayed.to_record(), (Command::RATES, [1.0; 4]));
        assert!(Command::from_record("state", "yaw", [0.0; 4]).is_err());
    }
}
