//! The one PyO3 binding module (cargo feature `python`), imported as `it2fpid._core`.
//!
//! It only converts: arguments in ([`convert`], [`arrays`] for the ufunc-style functions),
//! results out, core errors to Python exceptions in one place ([`errors`]). Defaults,
//! validation and the maths live in the core; the facts of the paper are exported from it
//! as constants.
use pyo3::prelude::*;

mod arrays;
mod control;
mod convert;
mod disturbance;
mod errors;
mod fuzzy;
mod interrupt;
mod metrics;
mod sim;
mod study;
mod threads;
mod uav;
mod uncertainty;
mod wind;

#[pymodule]
mod _core {
    use pyo3::prelude::*;
    use pyo3::types::PyDict;

    #[pymodule_export]
    use super::control::{PyFuzzyPid, PyPid, PyVelocityController};
    #[pymodule_export]
    use super::errors::FlightDivergedError;
    #[pymodule_export]
    use super::fuzzy::{
        aggressiveness, alpha_product_for_aggressiveness, contours, fuzzy_map, gradient,
        karnik_mendel, region, type_reduce, PyFuzzySystem,
    };
    #[pymodule_export]
    use super::sim::{simulate, PyVelocitySteps, PyWaypoint};
    #[pymodule_export]
    use super::study::{
        _calibrate_phase, _sweep_result, _sweep_rows, calibrate, fly, reproduce, sweep,
    };
    #[pymodule_export]
    use super::threads::{_set_par_min, get_num_threads, set_num_threads};
    #[pymodule_export]
    use super::uav::PyTricopter;
    #[pymodule_export]
    use super::uncertainty::{_montecarlo_result, _montecarlo_runs, _tune_phase, montecarlo, tune};
    #[pymodule_export]
    use super::wind::dryden_gusts;

    /// The CPU dispatch levels this machine has, narrowest first (hidden: for tests and
    /// benchmarks). `baseline` is the portable x86-64 build (SSE2), `v2` SSE4.2, `v3` AVX2,
    /// `v4` AVX-512; every level gives the same bits.
    #[pyfunction]
    fn _simd_paths() -> Vec<&'static str> {
        crate::simd::Level::available()
            .into_iter()
            .map(|l| l.name())
            .collect()
    }

    /// The level the kernels run at now.
    #[pyfunction]
    fn _simd_path() -> &'static str {
        crate::simd::selected().name()
    }

    /// Run the kernels at level `name` from now on (`None`: the best one again); a level this
    /// CPU lacks, or an unknown name, is a ValueError.
    #[pyfunction]
    #[pyo3(signature = (name))]
    fn _set_simd_path(name: Option<&str>) -> PyResult<()> {
        use crate::simd::{set_forced, Level};
        let level = match name {
            None => None,
            Some(n) => Some(Level::from_name(n).ok_or_else(|| {
                pyo3::exceptions::PyValueError::new_err(format!(
                    "unknown path {n:?}: one of {:?}",
                    Level::ALL.map(Level::name)
                ))
            })?),
        };
        set_forced(level).map_err(|l| {
            pyo3::exceptions::PyValueError::new_err(format!(
                "this CPU has no {} path (it has {:?})",
                l.name(),
                _simd_paths()
            ))
        })
    }

    /// Let `reproduce` and `sweep` fly at most `n` flights in one lockstep run from now on
    /// (`None`: the default again; 1: each flight alone): a hidden hook for benchmarks, every
    /// setting gives the same bits.
    #[pyfunction]
    #[pyo3(signature = (n))]
    fn _set_lanes(n: Option<usize>) {
        crate::sim::study::set_max_lanes(n.unwrap_or(crate::sim::study::DEFAULT_LANES));
    }

    /// The setting of `_set_lanes`.
    #[pyfunction]
    fn _lanes() -> usize {
        crate::sim::study::max_lanes()
    }

    use crate::sim::study::{
        metric_choices, sweep_values, CLAIMS, DEFAULT_GAINS, ENTRIES, PAPER_SETTINGS,
        PAPER_TABLE_II, PRESETS,
    };
    use crate::uav::Envelope;

    /// The facts of the paper and the defaults of the study, stated once in the core.
    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        let py = m.py();
        // RAYON_NUM_THREADS is read at import, as rayon reads it when its pool starts
        super::threads::init();
        // rust-numpy loads numpy's C API on first use, running Python code; a KeyboardInterrupt
        // landing there would make it panic inside a user's call (seen: Ctrl-C during the
        // first karnik_mendel of a process), so it is loaded here, at import, once
        let _ = numpy::PyArray1::<f64>::zeros(py, [0], false);
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        let settings = PyDict::new(py);
        for s in PAPER_SETTINGS {
            settings.set_item(s.name, (s.alpha, s.alpha))?;
        }
        m.add("PAPER_SETTINGS", settings)?;
        let table = PyDict::new(py);
        for (s, row) in PAPER_SETTINGS.iter().zip(PAPER_TABLE_II) {
            let r = PyDict::new(py);
            r.set_item("mse", row.mse)?;
            r.set_item("overshoot", row.overshoot)?;
            r.set_item("rise_time", row.rise_time)?;
            r.set_item("settling_time", row.settling_time)?;
            table.set_item(s.name, r)?;
        }
        m.add("PAPER_TABLE_II", table)?;
        let g = DEFAULT_GAINS;
        let gains = PyDict::new(py);
        for (k, v) in [("kp", g.kp), ("kd", g.kd), ("ka", g.ka), ("kb", g.kb)] {
            gains.set_item(k, v)?;
        }
        m.add("DEFAULT_GAINS", gains)?;
        let grid_of = |g| -> PyResult<Bound<'_, PyDict>> {
            let grid = PyDict::new(py);
            for (k, v) in ["kp", "kd", "ka", "kb"].into_iter().zip(sweep_values(g)) {
                grid.set_item(k, v)?;
            }
            Ok(grid)
        };
        m.add("DEFAULT_SWEEP", grid_of(DEFAULT_GAINS)?)?;
        let grids = PyDict::new(py);
        for p in PRESETS {
            grids.set_item(p.name, grid_of(p.gains)?)?;
        }
        m.add("SWEEP_GRIDS", grids)?;
        m.add("CLAIMS", CLAIMS.to_vec())?;
        m.add("TABLE_ENTRIES", ENTRIES.to_vec())?;
        let names: Vec<String> = metric_choices().into_iter().map(|c| c.name).collect();
        m.add("METRIC_CHOICES", names)?;
        let presets = PyDict::new(py);
        for p in PRESETS {
            let d = PyDict::new(py);
            super::study::put_gains(&d, &p.gains)?;
            super::study::put_reference(&d, p.kind)?;
            d.set_item("metric", p.metric)?;
            d.set_item(
                "definitions",
                super::metrics::metric_spec_dict(py, &p.metrics)?,
            )?;
            presets.set_item(p.name, d)?;
        }
        m.add("PRESETS", presets)?;
        let e = Envelope::default();
        let envelope = PyDict::new(py);
        envelope.set_item("max_position", e.max_position)?;
        envelope.set_item("max_velocity", e.max_velocity)?;
        envelope.set_item("max_angular_velocity", e.max_angular_velocity)?;
        m.add("ENVELOPE", envelope)?;
        // the uncertainty studies: wind levels, the sensor presets, the drag they fly with
        m.add("WIND_LEVELS", super::disturbance::WIND_LEVELS.to_vec())?;
        let noise = PyDict::new(py);
        noise.set_item(
            "consumer",
            super::disturbance::noise_dict(py, &crate::uav::Noise::CONSUMER)?,
        )?;
        m.add("NOISE_PRESETS", noise)?;
        m.add("ROTORS_ROTOR_DRAG", crate::uav::defaults::ROTORS_ROTOR_DRAG)?;
        m.add("CONTROLLERS", super::uncertainty::CONTENDER_NAMES.to_vec())?;
        m.add(
            "MONTECARLO_QUANTITIES",
            crate::sim::study::QUANTITIES.to_vec(),
        )?;
        Ok(())
    }
}
