//! The random environment of one flight: the wind it flies through and the noise on what its
//! controllers measure, with the seed and the run index their random streams come from.
//!
//! **Streams.** Run `k` of seed `s` draws its turbulence `u, v, w` from streams `8k, 8k + 1,
//! 8k + 2` of `s` and its sensor noise from stream `8k + 3` ([`crate::random::SplitMix64`]):
//! flight `k` of a Monte Carlo is a pure function of `(s, k)` and its inputs, whatever the
//! number of flights, their order or the threads that run them; two controllers flown with
//! the same `(s, k)` meet the same gusts and the same sensor errors (paired runs).
use nalgebra::Vector3;

use crate::error::{Expected, ParamError};
use crate::uav::{Noise, Sensors, State, Wind, WindField};

/// Streams per run (room for future processes).
const STREAMS_PER_RUN: u64 = 8;

/// Largest run index (the streams of every run stay distinct).
pub const MAX_RUN: u64 = u64::MAX / STREAMS_PER_RUN - 1;

/// The rotor drag of a flight's default vehicle \[N s/m per rad/s\] where it is not the
/// calibrated vehicle's (`None`): wind acts on the vehicle only through its rotor drag, which
/// the calibrated vehicle lacks, so a flight through wind, and every flight of an uncertainty
/// study (`study`: so that its runs with and without wind compare alike), has the RotorS
/// firefly's [`crate::uav::defaults::ROTORS_ROTOR_DRAG`]. A `vehicle` that states its own
/// rotor drag keeps it.
pub fn default_rotor_drag(wind: &Wind, study: bool) -> Option<f64> {
    (study || !wind.is_calm()).then_some(crate::uav::defaults::ROTORS_ROTOR_DRAG)
}

/// Wind, sensor noise, seed and run of one flight. `Default`: calm air, exact sensors.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Disturbance {
    /// The wind.
    pub wind: Wind,
    /// The sensor noise.
    pub noise: Noise,
    /// Seed of every random stream.
    pub seed: u64,
    /// Run index (the realisation) within the seed.
    pub run: u64,
}

impl Disturbance {
    /// Calm air and exact sensors: the flight is the undisturbed one, bit for bit.
    pub fn is_none(&self) -> bool {
        self.wind.is_calm() && self.noise.is_off()
    }

    /// Every part valid (names: `wind.*`, `noise.*`, `run`).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.wind.validate()?;
        self.noise.validate()?;
        if self.run > MAX_RUN {
            return Err(ParamError::new(
                "run",
                self.run,
                Expected::IntegerIn(0, MAX_RUN),
            ));
        }
        Ok(())
    }

    /// The running wind and sensors for a loop of physics step `physics_dt` whose position
    /// controller runs every `control_every` steps and attitude loop every `attitude_every`
    /// ([`crate::sim::Ratios`]): the wind is sampled (and held) every position-control period.
    pub fn environment(
        &self,
        physics_dt: f64,
        control_every: usize,
        attitude_every: usize,
    ) -> Result<Environment, ParamError> {
        self.validate()?;
        let base = self.run * STREAMS_PER_RUN;
        let wind = if self.wind.is_calm() {
            None
        } else {
            let dt = physics_dt * control_every as f64;
            Some(self.wind.field(dt, self.seed, base)?)
        };
        let sensors = if self.noise.is_off() {
            None
        } else {
            Some(Sensors::new(
                &self.noise,
                physics_dt,
                control_every,
                attitude_every,
                self.seed,
                base + 3,
            )?)
        };
        Ok(Environment {
            wind,
            wind_every: control_every.max(1),
            sensors,
            current: Vector3::zeros(),
        })
    }
}

/// What the simulator loop asks of the world around the vehicle at physics step `k`: the
/// wind over the step and the measurement the controllers see. Generic, so that a calm
/// flight ([`Calm`]) compiles to the loop without any of it.
pub trait Surroundings {
    /// The wind \[m/s, world\] over physics step `k` (starting at time `t`); `None`: still air
    /// (the step then skips the subtraction `v - 0`, which gives the same bits).
    fn wind(&mut self, k: usize, t: f64) -> Option<Vector3<f64>>;
    /// What the controllers see at step `k` of the true state `truth`.
    fn measure<'a>(&'a mut self, k: usize, truth: &'a State) -> &'a State;
}

/// Calm air and exact sensors.
#[derive(Debug, Clone, Copy, Default)]
pub struct Calm;

impl Surroundings for Calm {
    #[inline(always)]
    fn wind(&mut self, _: usize, _: f64) -> Option<Vector3<f64>> {
        None
    }
    #[inline(always)]
    fn measure<'a>(&'a mut self, _: usize, truth: &'a State) -> &'a State {
        truth
    }
}

/// A [`Disturbance`] running inside the simulator loop (no allocation per step).
#[derive(Debug, Clone, Default)]
pub struct Environment {
    wind: Option<WindField>,
    wind_every: usize,
    sensors: Option<Sensors>,
    current: Vector3<f64>,
}

impl Environment {
    /// Calm air, exact sensors.
    pub fn none() -> Self {
        Environment {
            wind_every: 1,
            ..Environment::default()
        }
    }

    /// Neither wind nor sensor noise: [`Calm`] flies the same.
    pub fn is_calm(&self) -> bool {
        self.wind.is_none() && self.sensors.is_none()
    }
}

impl Surroundings for Environment {
    #[inline]
    fn wind(&mut self, k: usize, t: f64) -> Option<Vector3<f64>> {
        let f = self.wind.as_mut()?;
        if k.is_multiple_of(self.wind_every) {
            self.current = f.sample(t);
        }
        Some(self.current)
    }

    #[inline]
    fn measure<'a>(&'a mut self, k: usize, truth: &'a State) -> &'a State {
        match &mut self.sensors {
            Some(s) => s.measure(k, truth),
            None => truth,
        }
    }
}
