//! The facts of the paper and the defaults of the studies that the Python module exports as
//! constants, under the names it exports them by (the fields', in this order).
use super::RobustDesign;
use super::{
    metric_choices, sweep_values, CalibrationOptions, MonteCarlo, Named, PaperRow, SetupReport,
    CLAIMS, CONTENDER_NAMES, DEFAULT_GAINS, ENTRIES, PAPER_SETTINGS, PAPER_TABLE_II, PRESETS,
    PRESET_NAMES, QUANTITIES,
};
use crate::uav::{Envelope, Noise, WindLevel};

/// The module's constants.
#[cfg_attr(feature = "python", derive(pyo3::IntoPyObject))]
#[allow(non_snake_case)] // the Python names
pub struct Constants {
    /// `(alpha1, alpha2)` of each of the paper's settings (PS-1..3).
    pub PAPER_SETTINGS: Named<(f64, f64)>,
    /// Table II as printed.
    pub PAPER_TABLE_II: Named<PaperRow>,
    /// The paper's flight's gains.
    pub DEFAULT_GAINS: Named<f64>,
    /// The values of each gain a default sweep flies.
    pub DEFAULT_SWEEP: Named<Vec<f64>>,
    /// Each preset's sweep.
    pub SWEEP_GRIDS: Named<Named<Vec<f64>>>,
    /// The claims of the paper a flight's report checks, in order.
    pub CLAIMS: Vec<&'static str>,
    /// The entries of Table II, in order.
    pub TABLE_ENTRIES: Vec<&'static str>,
    /// The metric definitions a calibration searches.
    pub METRIC_CHOICES: Vec<String>,
    /// Each preset's gains, reference and metrics.
    pub PRESETS: Named<SetupReport>,
    /// The flight envelope beyond which a flight has diverged.
    pub ENVELOPE: Named<f64>,
    /// The names of the wind levels.
    pub WIND_LEVELS: Vec<&'static str>,
    /// The sensor-noise presets.
    pub NOISE_PRESETS: Named<Noise>,
    /// The rotor drag a windy flight's vehicle gets \[N s/m per rad/s\].
    pub ROTORS_ROTOR_DRAG: f64,
    /// The controllers an uncertainty study compares by default.
    pub CONTROLLERS: Vec<&'static str>,
    /// The quantities a Monte Carlo summarises.
    pub MONTECARLO_QUANTITIES: Vec<&'static str>,
    /// A calibration's options by default.
    pub CALIBRATE_DEFAULTS: CalibrationOptions,
    /// A Monte Carlo's runs by default.
    pub MONTECARLO_DEFAULT_RUNS: u64,
    /// The decisive study's design by default.
    pub ROBUSTNESS_DESIGN: RobustDesign,
}

impl Constants {
    /// The constants, from the core's definitions.
    pub fn new() -> Self {
        let names = PAPER_SETTINGS.map(|s| s.name);
        let gains = ["kp", "kd", "ka", "kb"];
        let g = DEFAULT_GAINS;
        let grid_of = |g| Named::of(gains, sweep_values(g));
        let e = Envelope::default();
        Constants {
            PAPER_SETTINGS: Named::of(names, PAPER_SETTINGS.map(|s| (s.alpha, s.alpha))),
            PAPER_TABLE_II: Named::of(names, PAPER_TABLE_II),
            DEFAULT_GAINS: Named::of(gains, [g.kp, g.kd, g.ka, g.kb]),
            DEFAULT_SWEEP: grid_of(DEFAULT_GAINS),
            SWEEP_GRIDS: Named::of(PRESET_NAMES, PRESETS.map(|p| grid_of(p.gains))),
            CLAIMS: CLAIMS.to_vec(),
            TABLE_ENTRIES: ENTRIES.to_vec(),
            METRIC_CHOICES: metric_choices().into_iter().map(|c| c.name).collect(),
            PRESETS: Named::of(
                PRESET_NAMES,
                PRESETS.map(|p| SetupReport::new(&p.gains, p.kind, &p.metrics)),
            ),
            ENVELOPE: Named::of(
                ["max_position", "max_velocity", "max_angular_velocity"],
                [e.max_position, e.max_velocity, e.max_angular_velocity],
            ),
            WIND_LEVELS: WindLevel::NAMES.to_vec(),
            NOISE_PRESETS: Named::of(["consumer"], [Noise::CONSUMER]),
            ROTORS_ROTOR_DRAG: crate::uav::defaults::ROTORS_ROTOR_DRAG,
            CONTROLLERS: CONTENDER_NAMES.to_vec(),
            MONTECARLO_QUANTITIES: QUANTITIES.to_vec(),
            CALIBRATE_DEFAULTS: CalibrationOptions::default(),
            MONTECARLO_DEFAULT_RUNS: MonteCarlo::DEFAULT_RUNS,
            ROBUSTNESS_DESIGN: RobustDesign::PROTOCOL,
        }
    }
}

impl Default for Constants {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_constants_are_the_core_definitions() {
        let c = Constants::new();
        assert_eq!(c.PAPER_SETTINGS.0.len(), 3);
        assert_eq!(c.PAPER_SETTINGS.0[1], (PAPER_SETTINGS[1].name, (0.5, 0.5)));
        assert_eq!(c.DEFAULT_GAINS.0[0], ("kp", DEFAULT_GAINS.kp));
        assert_eq!(c.TABLE_ENTRIES.len(), 11);
        assert_eq!(c.SWEEP_GRIDS.0.len(), PRESETS.len());
        assert_eq!(c.MONTECARLO_DEFAULT_RUNS, 100);
    }
}
