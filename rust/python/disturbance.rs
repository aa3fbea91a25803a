//! Wind and sensor noise from Python: the `wind=` and `noise=` arguments of every flight
//! (names, dicts) and their dicts in results. Below both the case study's and the
//! uncertainty studies' bindings.
use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyInt, PyList, PyString};

use super::convert::{f64_arg, keywords, opt_f64_arg, triple_arg};
use super::errors::{type_error, Wrap};
use crate::error::{Expected, ParamError};
use crate::uav::atmosphere::MAX_GUSTS;
use crate::uav::{GustSpec, Noise, TurbulenceSpec, Wind, WindDirection, WindLevel, WindSpec};

pub(super) fn name_of(v: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    v.extract::<String>()
        .map_err(|_| type_error(name, v, "a str"))
}

keywords! {
    /// `wind=` as a dict.
    WindDict { mean, direction, turbulence, altitude, airspeed, gusts }
}

keywords! {
    /// `wind={"turbulence": {...}}`.
    TurbulenceDict { intensity, sigma, length_scales }
}

keywords! {
    /// An item of `wind={"gusts": [...]}`.
    GustDict { amplitude, length, start, airspeed, symmetric }
}

/// `wind=`: `None` or `"calm"`; `"light"`, `"moderate"`, `"severe"` (the standard's mean wind
/// and turbulence at the course's altitude, along +x); or a dict (see the stub).
pub fn wind_from(v: Option<&Bound<'_, PyAny>>, altitude: f64) -> PyResult<Wind> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(Wind::default());
    };
    if v.is_instance_of::<PyString>() {
        return Ok(Wrap::<WindLevel>::arg(v, "wind")?.wind(altitude)?);
    }
    let d = WindDict::read(v, "wind")?;
    let mut spec = WindSpec {
        // a speed alone blows along +x (before `direction` turns it)
        mean: match &d.mean {
            None => None,
            Some(m) if m.is_instance_of::<PyFloat>() || m.is_instance_of::<PyInt>() => {
                Some(Vector3::new(f64_arg(m, "wind.mean")?, 0.0, 0.0))
            }
            Some(m) => Some(Vector3::from(triple_arg(m, "wind.mean")?)),
        },
        altitude: opt_f64_arg(&d.altitude, "wind.altitude")?,
        airspeed: opt_f64_arg(&d.airspeed, "wind.airspeed")?,
        ..WindSpec::default()
    };
    spec.turbulence = match &d.turbulence {
        None => None,
        Some(t) if t.is_instance_of::<PyString>() => {
            Some(TurbulenceSpec::Level(Wrap::arg(t, "wind.turbulence")?))
        }
        Some(t) => {
            let td = TurbulenceDict::read(t, "wind.turbulence")?;
            let triple_of = |v: &Option<Bound<'_, PyAny>>, name: &str| {
                v.as_ref().map(|v| triple_arg(v, name)).transpose()
            };
            Some(TurbulenceSpec::Stated {
                intensity: td
                    .intensity
                    .as_ref()
                    .map(|n| Wrap::arg(n, "wind.turbulence.intensity"))
                    .transpose()?,
                sigma: triple_of(&td.sigma, "wind.turbulence.sigma")?,
                length_scales: triple_of(&td.length_scales, "wind.turbulence.length_scales")?,
            })
        }
    };
    if let Some(g) = &d.gusts {
        let list = g
            .cast::<PyList>()
            .map_err(|_| type_error("wind.gusts", g, "a list of dicts"))?;
        if list.len() > MAX_GUSTS {
            return Err(ParamError::formatted(
                "wind.gusts",
                format!("{} gusts", list.len()),
                Expected::Custom(format!("must hold at most {MAX_GUSTS} gusts").into()),
            )
            .into());
        }
        for (k, item) in list.iter().enumerate() {
            let name = format!("wind.gusts[{k}]");
            let gd = GustDict::read(&item, &name)?;
            let need =
                |key: &str| pyo3::exceptions::PyTypeError::new_err(format!("{name} needs {key:?}"));
            let amplitude = gd.amplitude.as_ref().ok_or_else(|| need("amplitude"))?;
            let length = gd.length.as_ref().ok_or_else(|| need("length"))?;
            spec.gusts.push(GustSpec {
                amplitude: Vector3::from(triple_arg(amplitude, &format!("{name}.amplitude"))?),
                length: f64_arg(length, &format!("{name}.length"))?,
                start: opt_f64_arg(&gd.start, &format!("{name}.start"))?,
                airspeed: opt_f64_arg(&gd.airspeed, &format!("{name}.airspeed"))?,
                symmetric: gd
                    .symmetric
                    .as_ref()
                    .map(|s| {
                        s.extract::<bool>()
                            .map_err(|_| type_error(&format!("{name}.symmetric"), s, "a bool"))
                    })
                    .transpose()?,
            });
        }
    }
    spec.direction = match &d.direction {
        None => None,
        Some(v) if v.is_instance_of::<PyString>() => Some(Wrap::arg(v, "wind.direction")?),
        Some(v) => Some(WindDirection::Degrees(f64_arg(v, "wind.direction")?)),
    };
    Ok(spec.wind(altitude)?)
}

keywords! {
    /// `noise=` as a dict.
    NoiseDict {
        position, position_bias, bias_time, velocity, attitude, rate, gnss_rate, delay,
        accelerometer, accelerometer_bias, accelerometer_walk, barometer, barometer_drift
    }
}

/// `noise=`: `None` or `"off"`; `"consumer"` ([`Noise::CONSUMER`]); or a dict of
/// `NoiseDict::KEYS` (omitted: off; `bias_time` 60 s, `gnss_rate` every control sample).
pub fn noise_from(v: Option<&Bound<'_, PyAny>>) -> PyResult<Noise> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(Noise::default());
    };
    if v.is_instance_of::<PyString>() {
        return Wrap::arg(v, "noise");
    }
    let d = NoiseDict::read(v, "noise")?;
    let mut n = Noise {
        bias_time: Noise::CONSUMER.bias_time,
        ..Noise::default()
    };
    // each key given sets its field, named `noise.<key>`
    macro_rules! read {
        ($($key:ident),*) => {
            $(if let Some(v) = &d.$key {
                n.$key = f64_arg(v, concat!("noise.", stringify!($key)))?;
            })*
        };
    }
    read!(
        position,
        position_bias,
        bias_time,
        velocity,
        attitude,
        rate,
        delay,
        accelerometer,
        accelerometer_bias,
        accelerometer_walk,
        barometer,
        barometer_drift
    );
    if let Some(v) = &d.gnss_rate {
        n.gnss_rate = Some(f64_arg(v, "noise.gnss_rate")?);
    }
    n.validate()?;
    Ok(n)
}
