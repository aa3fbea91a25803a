//! Wind and sensor noise from Python: the `wind=` and `noise=` arguments of every flight
//! (names, dicts) and their dicts in results. Below both the case study's and the
//! uncertainty studies' bindings.
use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use super::convert::{dict_arg, f64_arg};
use super::errors::{type_error, unknown_keyword};
use super::metrics::reals;
use crate::error::{Expected, ParamError};
use crate::sim::study::{FlightSpec, Waypoints};
use crate::uav::atmosphere::MIN_AIRSPEED;
use crate::uav::wind::{Dryden, Gust, Intensity};
use crate::uav::{Noise, Wind};

pub(super) fn name_of(v: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    v.extract::<String>()
        .map_err(|_| type_error(name, v, "a str"))
}

fn intensity_of(name: &str, param: &'static str) -> PyResult<Intensity> {
    Intensity::from_name(name).ok_or_else(|| {
        ParamError::formatted(
            param,
            format!("{name:?}"),
            Expected::OneOf(Intensity::NAMES),
        )
        .into()
    })
}

/// The altitude of a course's start \[m\] (the turbulence tables' altitude by default).
pub fn course_altitude(spec: &FlightSpec) -> f64 {
    match &spec.course.waypoints {
        Waypoints::Paper(_) => crate::reference::paper_waypoints(1)[0].z,
        Waypoints::Custom(w) => w.first().map_or(0.0, |p| p.z),
    }
    .max(0.0)
}

const WIND_KEYS: [&str; 5] = ["mean", "turbulence", "altitude", "airspeed", "gusts"];
const TURBULENCE_KEYS: [&str; 3] = ["intensity", "sigma", "length_scales"];
const GUST_KEYS: [&str; 5] = ["amplitude", "length", "start", "airspeed", "symmetric"];
/// The wind levels of `wind="..."`.
pub const WIND_LEVELS: [&str; 4] = ["calm", "light", "moderate", "severe"];

/// `wind=`: `None` or `"calm"`; `"light"`, `"moderate"`, `"severe"` (the standard's mean wind
/// and turbulence at the course's altitude, along +x); or a dict (see the stub).
pub fn wind_from(v: Option<&Bound<'_, PyAny>>, altitude: f64) -> PyResult<Wind> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(Wind::default());
    };
    if v.is_instance_of::<PyString>() {
        let name = name_of(v, "wind")?;
        if name == "calm" {
            return Ok(Wind::default());
        }
        let i = Intensity::from_name(&name).ok_or_else(|| {
            PyErr::from(ParamError::formatted(
                "wind",
                format!("{name:?}"),
                Expected::OneOf(&WIND_LEVELS),
            ))
        })?;
        return Ok(Wind::of_intensity(i, altitude, Vector3::x())?);
    }
    let d = dict_arg(v, "wind")?;
    for k in d.keys() {
        let k = name_of(&k, "wind key")?;
        if !WIND_KEYS.contains(&k.as_str()) {
            return Err(unknown_keyword("wind", &k, &WIND_KEYS));
        }
    }
    let get = |k: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
        Ok(d.get_item(k)?.filter(|v| !v.is_none()))
    };
    let mean = match get("mean")? {
        None => Vector3::zeros(),
        Some(m) => Vector3::from(reals::<3>(
            &m,
            "wind.mean",
            "a tuple of three real numbers",
        )?),
    };
    let altitude = match get("altitude")? {
        None => altitude,
        Some(a) => f64_arg(&a, "wind.altitude")?,
    };
    let airspeed = match get("airspeed")? {
        None => mean.norm().max(MIN_AIRSPEED),
        Some(a) => f64_arg(&a, "wind.airspeed")?,
    };
    let turbulence = match get("turbulence")? {
        None => None,
        Some(t) if t.is_instance_of::<PyString>() => {
            let i = intensity_of(&name_of(&t, "wind.turbulence")?, "wind.turbulence")?;
            Some(
                Dryden::low_altitude(airspeed, altitude, i, None, None)
                    .map_err(|e| e.prefixed("wind."))?,
            )
        }
        Some(t) => {
            let td = dict_arg(&t, "wind.turbulence")?;
            for k in td.keys() {
                let k = name_of(&k, "wind.turbulence key")?;
                if !TURBULENCE_KEYS.contains(&k.as_str()) {
                    return Err(unknown_keyword("wind.turbulence", &k, &TURBULENCE_KEYS));
                }
            }
            let tget = |k: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
                Ok(td.get_item(k)?.filter(|v| !v.is_none()))
            };
            let i = match tget("intensity")? {
                None => Intensity::Light,
                Some(n) => intensity_of(
                    &name_of(&n, "wind.turbulence.intensity")?,
                    "wind.turbulence.intensity",
                )?,
            };
            let triple = |k: &str, name: &str| -> PyResult<Option<[f64; 3]>> {
                tget(k)?
                    .map(|v| reals::<3>(&v, name, "a tuple of three real numbers"))
                    .transpose()
            };
            let sigma = triple("sigma", "wind.turbulence.sigma")?;
            let length = triple("length_scales", "wind.turbulence.length_scales")?;
            Some(
                Dryden::low_altitude(airspeed, altitude, i, sigma, length)
                    .map_err(|e| e.prefixed("wind.turbulence."))?,
            )
        }
    };
    let mut gusts = Vec::new();
    if let Some(g) = get("gusts")? {
        let list = g
            .cast::<PyList>()
            .map_err(|_| type_error("wind.gusts", &g, "a list of dicts"))?;
        if list.len() > crate::uav::atmosphere::MAX_GUSTS {
            return Err(ParamError::formatted(
                "wind.gusts",
                format!("{} gusts", list.len()),
                Expected::Custom(
                    format!(
                        "must hold at most {} gusts",
                        crate::uav::atmosphere::MAX_GUSTS
                    )
                    .into(),
                ),
            )
            .into());
        }
        for (k, item) in list.iter().enumerate() {
            let name = format!("wind.gusts[{k}]");
            let gd = dict_arg(&item, &name)?;
            for key in gd.keys() {
                let key = name_of(&key, &format!("{name} key"))?;
                if !GUST_KEYS.contains(&key.as_str()) {
                    return Err(unknown_keyword(&name, &key, &GUST_KEYS));
                }
            }
            let need = |key: &str| -> PyResult<Bound<'_, PyAny>> {
                gd.get_item(key)?.filter(|v| !v.is_none()).ok_or_else(|| {
                    pyo3::exceptions::PyTypeError::new_err(format!("{name} needs {key:?}"))
                })
            };
            let amplitude = Vector3::from(reals::<3>(
                &need("amplitude")?,
                &format!("{name}.amplitude"),
                "a tuple of three real numbers",
            )?);
            let length = f64_arg(&need("length")?, &format!("{name}.length"))?;
            let start = match gd.get_item("start")?.filter(|v| !v.is_none()) {
                None => 0.0,
                Some(s) => f64_arg(&s, &format!("{name}.start"))?,
            };
            let gust_airspeed = match gd.get_item("airspeed")?.filter(|v| !v.is_none()) {
                None => airspeed,
                Some(s) => f64_arg(&s, &format!("{name}.airspeed"))?,
            };
            let symmetric = match gd.get_item("symmetric")?.filter(|v| !v.is_none()) {
                None => false,
                Some(s) => s
                    .extract::<bool>()
                    .map_err(|_| type_error(&format!("{name}.symmetric"), &s, "a bool"))?,
            };
            gusts.push(Gust {
                amplitude,
                length,
                start,
                airspeed: gust_airspeed,
                symmetric,
            });
        }
    }
    let wind = Wind {
        mean,
        turbulence,
        gusts,
    };
    wind.validate()?;
    Ok(wind)
}

const NOISE_KEYS: [&str; 8] = [
    "position",
    "position_bias",
    "bias_time",
    "velocity",
    "attitude",
    "rate",
    "gnss_rate",
    "delay",
];

/// `noise=`: `None` or `"off"`; `"consumer"` ([`Noise::CONSUMER`]); or a dict of
/// [`NOISE_KEYS`] (omitted: off; `bias_time` 60 s, `gnss_rate` every control sample).
pub fn noise_from(v: Option<&Bound<'_, PyAny>>) -> PyResult<Noise> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(Noise::default());
    };
    if v.is_instance_of::<PyString>() {
        return match name_of(v, "noise")?.as_str() {
            "off" => Ok(Noise::default()),
            "consumer" => Ok(Noise::CONSUMER),
            other => Err(ParamError::formatted(
                "noise",
                format!("{other:?}"),
                Expected::OneOf(&["off", "consumer"]),
            )
            .into()),
        };
    }
    let d = dict_arg(v, "noise")?;
    let mut n = Noise {
        bias_time: Noise::CONSUMER.bias_time,
        ..Noise::default()
    };
    for (k, val) in d.iter() {
        let k = name_of(&k, "noise key")?;
        if !NOISE_KEYS.contains(&k.as_str()) {
            return Err(unknown_keyword("noise", &k, &NOISE_KEYS));
        }
        if val.is_none() {
            continue;
        }
        let x = f64_arg(&val, &format!("noise.{k}"))?;
        match k.as_str() {
            "position" => n.position = x,
            "position_bias" => n.position_bias = x,
            "bias_time" => n.bias_time = x,
            "velocity" => n.velocity = x,
            "attitude" => n.attitude = x,
            "rate" => n.rate = x,
            "gnss_rate" => n.gnss_rate = Some(x),
            _ => n.delay = x,
        }
    }
    n.validate()?;
    Ok(n)
}

/// A [`Noise`] as the dict [`noise_from`] reads back (the core's derive).
pub fn noise_dict<'py>(py: Python<'py>, n: &Noise) -> PyResult<Bound<'py, PyDict>> {
    n.into_pyobject(py)
}
