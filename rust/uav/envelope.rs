//! The sane flight envelope and the divergence it reports.

use std::fmt;

use super::state::State;

/// Sane flight envelope; leaving it stops a simulation with a [`Diverged`].
///
/// The defaults are far outside anything a 1.5 kg multirotor can do (top speeds
/// ~20-30 m/s, body rates < 20 rad/s), so they only ever trigger on numerical blow-up or
/// grossly wrong parameters, never on an aggressive but physical flight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Envelope {
    /// Maximum `|p|` \[m\]. Default [`Envelope::DEFAULT_MAX_POSITION`].
    pub max_position: f64,
    /// Maximum `|v|` \[m/s\]. Default [`Envelope::DEFAULT_MAX_VELOCITY`].
    pub max_velocity: f64,
    /// Maximum `|Omega|` \[rad/s\]. Default [`Envelope::DEFAULT_MAX_ANGULAR_VELOCITY`].
    pub max_angular_velocity: f64,
}

impl Envelope {
    /// Default `max_position` \[m\].
    pub const DEFAULT_MAX_POSITION: f64 = 1e4;
    /// Default `max_velocity` \[m/s\].
    pub const DEFAULT_MAX_VELOCITY: f64 = 500.0;
    /// Default `max_angular_velocity` \[rad/s\].
    pub const DEFAULT_MAX_ANGULAR_VELOCITY: f64 = 1000.0;
}

impl Default for Envelope {
    fn default() -> Self {
        Self {
            max_position: Self::DEFAULT_MAX_POSITION,
            max_velocity: Self::DEFAULT_MAX_VELOCITY,
            max_angular_velocity: Self::DEFAULT_MAX_ANGULAR_VELOCITY,
        }
    }
}

impl fmt::Display for Envelope {
    /// `|position| > 1e4 m, |velocity| > 500 m/s or |angular_velocity| > 1000 rad/s`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "|position| > {:e} m, |velocity| > {} m/s or |angular_velocity| > {} rad/s",
            self.max_position, self.max_velocity, self.max_angular_velocity
        )
    }
}

/// Which envelope limit a state violated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DivergenceReason {
    /// Some component is NaN or infinite.
    NonFinite,
    /// `|position|` above [`Envelope::max_position`].
    Position,
    /// `|velocity|` above [`Envelope::max_velocity`].
    Velocity,
    /// `|angular_velocity|` above [`Envelope::max_angular_velocity`].
    AngularVelocity,
}

impl fmt::Display for DivergenceReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            DivergenceReason::NonFinite => "non-finite state",
            DivergenceReason::Position => "|position| above envelope",
            DivergenceReason::Velocity => "|velocity| above envelope",
            DivergenceReason::AngularVelocity => "|angular_velocity| above envelope",
        })
    }
}

/// The state became non-finite or left the [`Envelope`].
#[derive(Clone, Debug, PartialEq)]
pub struct Diverged {
    /// Simulation time of the first offending state \[s\].
    pub t: f64,
    /// Which envelope limit was violated.
    pub reason: DivergenceReason,
    /// Position at that time \[m\] (world).
    pub position: [f64; 3],
    /// Velocity at that time \[m/s\] (world).
    pub velocity: [f64; 3],
    /// Angular velocity at that time \[rad/s\] (body).
    pub angular_velocity: [f64; 3],
}

impl fmt::Display for Diverged {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "flight diverged at t = {} s ({}): position = {:?} m, velocity = {:?} m/s, \
             angular_velocity = {:?} rad/s",
            self.t, self.reason, self.position, self.velocity, self.angular_velocity
        )
    }
}

impl std::error::Error for Diverged {}

impl Envelope {
    /// `Ok` if `state` is finite and inside the envelope, else a [`Diverged`] at `t`.
    #[inline]
    pub fn check(&self, t: f64, state: &State) -> Result<(), Diverged> {
        let reason = if !state.is_finite() {
            DivergenceReason::NonFinite
        } else if state.position.norm_squared() > self.max_position.powi(2) {
            DivergenceReason::Position
        } else if state.velocity.norm_squared() > self.max_velocity.powi(2) {
            DivergenceReason::Velocity
        } else if state.angular_velocity.norm_squared() > self.max_angular_velocity.powi(2) {
            DivergenceReason::AngularVelocity
        } else {
            return Ok(());
        };
        Err(Diverged {
            t,
            reason,
            position: state.position.into(),
            velocity: state.velocity.into(),
            angular_velocity: state.angular_velocity.into(),
        })
    }
}
