//! A conventional PID, the baseline of the fuzzy PID, with the same interface and options.
use super::axis::{AxisController, AxisOptions, AxisState};
use crate::check;
use crate::error::ParamError;

/// A conventional PID, `v = kp e + ki int(e) dt + kd de`, with the same interface and options.
#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    kp: f64,
    ki: f64,
    kd: f64,
    options: AxisOptions,
    state: AxisState,
}

impl Pid {
    /// `(kp, ki, kd)`.
    pub fn gains(&self) -> (f64, f64, f64) {
        (self.kp, self.ki, self.kd)
    }

    /// The options.
    pub fn options(&self) -> AxisOptions {
        self.options
    }

    /// Every gain finite and `>= 0`; the options are validated.
    pub fn new(kp: f64, ki: f64, kd: f64, options: AxisOptions) -> Result<Self, ParamError> {
        options.validate()?;
        Ok(Pid {
            kp: check::non_negative("kp", kp)?,
            ki: check::non_negative("ki", ki)?,
            kd: check::non_negative("kd", kd)?,
            options,
            state: AxisState::default(),
        })
    }
}

/// The Python constructor call that makes this PID: `PID(kp=1.0, ki=0.0, kd=0.5, ...)`.
impl std::fmt::Display for Pid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (kp, ki, kd, o) = (self.kp, self.ki, self.kd, self.options);
        write!(f, "PID(kp={kp:?}, ki={ki:?}, kd={kd:?}{o})")
    }
}

impl AxisController for Pid {
    #[inline]
    fn step(&mut self, e: f64, de: f64, dt: f64) -> f64 {
        let de = self.state.filter(de, dt, self.options.derivative_filter);
        let integral = self.state.integrate(e, dt, self.options.integral_limit);
        self.kp * e + self.ki * integral + self.kd * de
    }

    fn memory(&mut self) -> &mut AxisState {
        &mut self.state
    }

    fn state(&self) -> AxisState {
        self.state
    }
}
