//! The fuzzy map `phi(sigma1, sigma2)` of a fuzzy PID (Fig. 2) taken from any two-input
//! interval type-2 system of [`crate::fls`] (TSK or Mamdani), in place of the paper's Table I.
//!
//! The FPID's structure is kept: the scaled inputs `sigma1 = sat(kp e)` and
//! `sigma2 = sat(kd de)` on [-1, 1] are the system's first and second inputs (in the order
//! the system lists them), the system's one output is `phi`, reduced by the system's own
//! reducer, and `v = ka phi + kb int(phi) dt` as in [`super::fpid`]. The seed paper's
//! DI-IT2-FPID is the special case of its Table I with triangular sets `lower = alpha *
//! upper` (eqs. 5-12).

use crate::error::{Expected, ParamError};
use crate::fls::mamdani::Workspace as MamdaniWorkspace;
use crate::fls::{AnySystem, FlsError, Workspace};

/// Points per side of the grid on [-1, 1]^2 where [`SystemMap::new`] requires the system to
/// give a finite output (a gap in its rule base there would stop a flight mid-way).
pub const CHECK_GRID: usize = 41;

/// The system of a [`SystemMap`]: a TSK or a Mamdani system of [`crate::fls`].
pub type MapSystem = AnySystem;

/// The buffers of either kind of system.
#[derive(Debug, Clone)]
enum Buffers {
    Tsk(Workspace),
    Mamdani(MamdaniWorkspace),
}

impl MapSystem {
    fn sizes(&self) -> (usize, usize) {
        (self.inputs().len(), self.output_names().len())
    }

    fn buffers(&self) -> Buffers {
        match self {
            MapSystem::Tsk(t) => Buffers::Tsk(t.workspace()),
            MapSystem::Mamdani(m) => Buffers::Mamdani(m.workspace()),
        }
    }

    /// Output 0 at `(s1, s2)` with the system's own reducer.
    fn phi(&self, s1: f64, s2: f64, ws: &mut Buffers) -> Result<f64, FlsError> {
        match (self, ws) {
            (MapSystem::Tsk(t), Buffers::Tsk(ws)) => Ok(t.output_at(&[s1, s2], 0, ws)?.2),
            (MapSystem::Mamdani(m), Buffers::Mamdani(ws)) => Ok(m.output_at(&[s1, s2], 0, ws)?.2),
            // a map's buffers are made from its own system
            _ => Ok(f64::NAN),
        }
    }
}

/// A two-input, one-output system of [`crate::fls`] as the fuzzy map of a fuzzy PID, with
/// the buffers of its evaluation (one per controller: a step allocates nothing).
#[derive(Debug, Clone)]
pub struct SystemMap {
    system: MapSystem,
    ws: Buffers,
}

impl PartialEq for SystemMap {
    /// The same system (the buffers are scratch).
    fn eq(&self, other: &Self) -> bool {
        self.system == other.system
    }
}

impl SystemMap {
    /// The map of `system`: exactly two inputs and one output, and a finite output at every
    /// point of a [`CHECK_GRID`]-point grid on each input's [-1, 1]; else an error naming
    /// `system`.
    pub fn new(system: impl Into<MapSystem>) -> Result<Self, ParamError> {
        let system = system.into();
        let shape =
            |what: String| {
                ParamError::formatted("system", what, Expected::Custom(
                "must have exactly two inputs (sigma1 = sat(kp e), sigma2 = sat(kd de)) and \
                 one output (phi) to be a fuzzy PID's map"
                    .into(),
            ))
            };
        let (n_in, n_out) = system.sizes();
        if n_in != 2 || n_out != 1 {
            return Err(shape(format!(
                "a system of {n_in} inputs and {n_out} outputs"
            )));
        }
        let mut ws = system.buffers();
        let at = |k: usize| -1.0 + 2.0 * k as f64 / (CHECK_GRID - 1) as f64;
        for i in 0..CHECK_GRID {
            for j in 0..CHECK_GRID {
                let (s1, s2) = (at(i), at(j));
                let why = match system.phi(s1, s2, &mut ws) {
                    Ok(y) if y.is_finite() => continue,
                    Ok(y) => format!("it is {y}"),
                    Err(e) => e.to_string(),
                };
                return Err(ParamError::formatted(
                    "system",
                    format!("its output at (sigma1, sigma2) = ({s1}, {s2})"),
                    Expected::Custom(
                        format!(
                            "must be defined and finite on the whole square [-1, 1]^2 (some \
                             rule must fire everywhere): {why}"
                        )
                        .into(),
                    ),
                ));
            }
        }
        Ok(SystemMap { system, ws })
    }

    /// The system.
    pub fn system(&self) -> &MapSystem {
        &self.system
    }

    /// `phi(sigma1, sigma2)`: the system's output (the midpoint of its type-reduced interval,
    /// eq. 11). NaN where it is undefined (no rule fires): the closed loop then stops with
    /// its non-finite-command error naming the time.
    #[inline]
    pub fn phi(&mut self, s1: f64, s2: f64) -> f64 {
        self.system.phi(s1, s2, &mut self.ws).unwrap_or(f64::NAN)
    }

    /// [`SystemMap::phi`] without the controller's buffers (allocating its own).
    pub fn phi_alone(&self, s1: f64, s2: f64) -> f64 {
        let mut ws = self.system.buffers();
        self.system.phi(s1, s2, &mut ws).unwrap_or(f64::NAN)
    }
}
