//! What the fuzzy PID and the PID share: the single-axis interface, its options and its state.
use crate::check;
use crate::error::ParamError;

/// Options common to [`super::Fpid`] and [`super::Pid`]. In Python they are the keyword
/// arguments of `FuzzyPID` and `PID`, so they convert to that dict.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
pub struct AxisOptions {
    /// Anti-windup: the integral state is clamped to `[-limit, limit]` (Fpid: the integral of phi,
    /// in seconds; Pid: the integral of the error). `None`: no clamp.
    pub integral_limit: Option<f64>,
    /// Time constant \[s\] of a first-order low-pass on the error rate. `None`: unfiltered.
    pub derivative_filter: Option<f64>,
}

/// `, integral_limit=..., derivative_filter=...` as Python prints the keywords (`None`, or
/// the number's shortest round-trip form): the end of a controller's [`std::fmt::Display`].
impl std::fmt::Display for AxisOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let py = |x: Option<f64>| x.map_or_else(|| "None".to_owned(), |v| format!("{v:?}"));
        write!(
            f,
            ", integral_limit={}, derivative_filter={}",
            py(self.integral_limit),
            py(self.derivative_filter)
        )
    }
}

impl AxisOptions {
    /// `integral_limit` finite and `>= 0`, `derivative_filter` finite and `> 0`.
    pub fn validate(&self) -> Result<(), ParamError> {
        if let Some(l) = self.integral_limit {
            check::non_negative("integral_limit", l)?;
        }
        if let Some(tau) = self.derivative_filter {
            check::positive("derivative_filter", tau)?;
        }
        Ok(())
    }
}

/// A single-axis controller stepped at a fixed sampling interval: `(e, de, dt) -> v`.
///
/// Inputs: the axis' position error `e = p* - p` \[m\] (eq. 21), its rate `de = v* - v`
/// \[m/s\] and the sampling interval `dt` \[s\]. Output: the axis' desired velocity \[m/s\]
/// for the geometric velocity controller. The whole memory is an [`AxisState`].
pub trait AxisController {
    /// One sample. `dt` must be positive and finite and `e`, `de` finite: unchecked here
    /// (the closed loop validates its rate once); see [`AxisController::try_step`].
    fn step(&mut self, e: f64, de: f64, dt: f64) -> f64;

    /// [`AxisController::step`] with its inputs checked first: a NaN or infinite error would
    /// poison the integral for good, so it is rejected and the state left untouched.
    /// An output that overflows (a huge error, rate or step driving the integral or the
    /// filter to infinity) is refused too, with the state restored.
    fn try_step(&mut self, e: f64, de: f64, dt: f64) -> Result<f64, ParamError> {
        check::positive("dt", dt)?;
        check::finite("e", e)?;
        check::finite("de", de)?;
        let before = *self.memory();
        let v = self.step(e, de, dt);
        let after = *self.memory();
        if v.is_finite() && after.validate().is_ok() {
            return Ok(v);
        }
        *self.memory() = before;
        Err(ParamError::formatted(
            "e, de, dt",
            format!("{e:e}, {de:e}, {dt:e}"),
            crate::error::Expected::Custom(
                "overflow the controller (its output or state would not be finite); state kept"
                    .into(),
            ),
        ))
    }

    /// The controller's whole memory, for the defaults below.
    fn memory(&mut self) -> &mut AxisState;

    /// Clear the integral and filter states.
    fn reset(&mut self) {
        *self.memory() = AxisState::default();
    }

    /// The controller's memory.
    fn state(&self) -> AxisState;

    /// Overwrite the memory (to restore a checkpoint). Finite values only.
    fn set_state(&mut self, state: AxisState) -> Result<(), ParamError> {
        state.validate()?;
        *self.memory() = state;
        Ok(())
    }
}

/// The memory of an axis controller: all a checkpoint needs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisState {
    /// The integral state: of phi for [`super::Fpid`] \[s\], of the error for [`super::Pid`]
    /// \[m s\].
    pub integral: f64,
    /// The low-passed error rate \[m/s\] when a derivative filter is set; `None` before the
    /// first sample (the filter then starts at the first input).
    pub rate: Option<f64>,
}

impl AxisState {
    /// Both parts finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::finite("integral", self.integral)?;
        if let Some(r) = self.rate {
            check::finite("rate", r)?;
        }
        Ok(())
    }
}

impl AxisState {
    /// Low-pass the error rate when a filter is set (backward Euler, exact for constants).
    #[inline]
    pub(super) fn filter(&mut self, de: f64, dt: f64, tau: Option<f64>) -> f64 {
        match (tau, self.rate) {
            (Some(tau), Some(prev)) => {
                let r = prev + dt / (tau + dt) * (de - prev);
                self.rate = Some(r);
                r
            }
            (Some(_), None) => {
                self.rate = Some(de);
                de
            }
            (None, _) => de,
        }
    }

    #[inline]
    pub(super) fn integrate(&mut self, x: f64, dt: f64, limit: Option<f64>) -> f64 {
        self.integral += x * dt;
        if let Some(l) = limit {
            self.integral = self.integral.clamp(-l, l);
        }
        self.integral
    }
}
