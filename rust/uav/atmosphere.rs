//! The air the vehicle flies through: a steady mean wind, Dryden turbulence
//! ([`super::wind`]) and discrete "1 - cosine" gusts, summed in the world frame; the wind acts on
//! the vehicle through its drag on the air-relative velocity ([`super::dynamics`]).
//!
//! **Axes of the turbulence.** The Dryden components are along the mean wind: `u` along its
//! horizontal direction (world `+x` in a calm or vertical mean wind), `v` horizontal and to the
//! left of `u` (`z x u`), `w` up. The field is frozen and carried past the vehicle at
//! `airspeed` (Taylor's hypothesis): for a hovering vehicle the mean wind speed, at least
//! [`MIN_AIRSPEED`].
//!
//! **Sampling.** A [`WindField`] is sampled at a fixed period (the position-control period in
//! the flights) and held between samples: the turbulence samples are the exact process values
//! at the sample times (exact discretisation), the gusts are evaluated at the sample times.
//!
//! **Mean wind of an intensity** ([`mean_wind_speed`]): the wind-shear profile of MIL-F-8785C,
//! `u(h) = W20 ln(h / z0) / ln(20 / z0)` with `h`, `z0` in feet and `z0 = 0.15 ft` (flight phase
//! Category C, near the ground), `h` clamped to the low-altitude range's 10 ft floor.
use nalgebra::{Matrix3, Vector3};

use super::wind::{ComponentProcess, Dryden, Gust, Intensity, MAX_SIGMA};
use crate::check;
use crate::error::{Expected, ParamError};

/// Least airspeed through the frozen turbulence \[m/s\] when the mean wind is weaker (a
/// hovering vehicle in calm air still moves through it at its own speed, of this order).
pub const MIN_AIRSPEED: f64 = 1.0;

/// Most gusts a wind may hold (each is evaluated at every wind sample).
pub const MAX_GUSTS: usize = 1000;

/// Feet per metre.
const PER_FT: f64 = 1.0 / 0.3048;
/// Surface roughness of the wind-shear model, Category C \[ft\].
const Z0_FT: f64 = 0.15;

/// The mean wind speed \[m/s\] at `altitude` \[m\] for `intensity` (its `W20`), by the
/// MIL-F-8785C wind-shear profile (module documentation).
pub fn mean_wind_speed(altitude: f64, intensity: Intensity) -> f64 {
    let h = (altitude * PER_FT).max(10.0);
    intensity.w20() * (h / Z0_FT).ln() / (20.0 / Z0_FT).ln()
}

/// A wind: mean + turbulence + gusts. `Default` is calm air.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Wind {
    /// Steady mean wind, world \[m/s\].
    pub mean: Vector3<f64>,
    /// Dryden turbulence (its `airspeed`, intensities and length scales), along the axes of the
    /// module documentation; `None`: none.
    pub turbulence: Option<Dryden>,
    /// Discrete gusts, world.
    pub gusts: Vec<Gust>,
    /// Turn the whole wind (mean, turbulence axes, gusts) about the vertical by an angle drawn
    /// uniformly in `[0, 2 pi)` for each run, from stream `stream + 5` of the run's seed
    /// ([`Wind::field`]): the wind's direction is one more random variable of a Monte Carlo.
    pub random_direction: bool,
}

/// Offset of the stream of [`Wind::random_direction`] from a run's first stream (its
/// turbulence takes the first three, the sensors the next two).
pub const DIRECTION_STREAM: u64 = 5;

/// A wind named by its level: calm air, or the standard's wind of an intensity
/// ([`Wind::of_intensity`], along +x).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WindLevel {
    /// No wind.
    Calm,
    /// The standard's mean wind and turbulence of this intensity.
    Standard(Intensity),
}

impl WindLevel {
    /// The levels' names, calmest first.
    pub const NAMES: [&'static str; 4] = ["calm", "light", "moderate", "severe"];

    /// The wind of this level at `altitude` \[m\].
    pub fn wind(self, altitude: f64) -> Result<Wind, ParamError> {
        match self {
            WindLevel::Calm => Ok(Wind::default()),
            WindLevel::Standard(i) => Wind::of_intensity(i, altitude, Vector3::x()),
        }
    }
}

impl std::str::FromStr for WindLevel {
    type Err = crate::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "calm" => Ok(WindLevel::Calm),
            _ => Intensity::from_name(s)
                .map(WindLevel::Standard)
                .ok_or_else(|| crate::error::UnknownName::one_of(s, &Self::NAMES)),
        }
    }
}

impl Wind {
    /// The standard's wind of `intensity` at `altitude` \[m\]: a mean wind of
    /// [`mean_wind_speed`] along `direction` (world, normalised; horizontal in practice) and the
    /// low-altitude Dryden field of that intensity carried at the mean wind speed.
    pub fn of_intensity(
        intensity: Intensity,
        altitude: f64,
        direction: Vector3<f64>,
    ) -> Result<Wind, ParamError> {
        check::non_negative("altitude", altitude)?;
        check::all_finite("direction", direction.as_slice())?;
        let n = direction.norm();
        if !(n > 0.0 && n.is_finite()) {
            return Err(ParamError::new(
                "direction",
                direction.as_slice(),
                Expected::Custom("must be a non-zero vector".into()),
            ));
        }
        let speed = mean_wind_speed(altitude, intensity);
        let turbulence =
            Dryden::low_altitude(speed.max(MIN_AIRSPEED), altitude, intensity, None, None)?;
        Ok(Wind {
            mean: direction / n * speed,
            turbulence: Some(turbulence),
            gusts: Vec::new(),
            random_direction: false,
        })
    }

    /// This wind turned about the vertical by `angle` \[rad\] (counter-clockwise seen from
    /// above): its mean and its gusts turn, and the turbulence, whose axes follow the mean.
    pub fn turned(&self, angle: f64) -> Wind {
        let r = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), angle);
        Wind {
            mean: r * self.mean,
            turbulence: self.turbulence,
            gusts: self
                .gusts
                .iter()
                .map(|g| Gust {
                    amplitude: r * g.amplitude,
                    ..*g
                })
                .collect(),
            random_direction: self.random_direction,
        }
    }

    /// No wind at all.
    pub fn is_calm(&self) -> bool {
        self.mean == Vector3::zeros() && self.turbulence.is_none() && self.gusts.is_empty()
    }

    /// Every part valid; parameters are named `wind.mean`, `wind.turbulence...`,
    /// `wind.gusts[k]...`.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::all_finite("wind.mean", self.mean.as_slice())?;
        if let Some(a) = self.mean.iter().find(|a| a.abs() > MAX_SIGMA) {
            return Err(ParamError::new(
                "wind.mean",
                *a,
                Expected::Custom(format!("must be at most {MAX_SIGMA:e} m/s").into()),
            ));
        }
        if let Some(t) = &self.turbulence {
            t.validate().map_err(|e| e.prefixed("wind.turbulence."))?;
        }
        if self.gusts.len() > MAX_GUSTS {
            return Err(ParamError::formatted(
                "wind.gusts",
                format!("{} gusts", self.gusts.len()),
                Expected::Custom(format!("must hold at most {MAX_GUSTS} gusts").into()),
            ));
        }
        for (k, g) in self.gusts.iter().enumerate() {
            g.validate(&format!("wind.gusts[{k}]"))?;
        }
        Ok(())
    }

    /// The turbulence axes `u, v, w` as the columns of a rotation (module documentation).
    pub fn turbulence_axes(&self) -> Matrix3<f64> {
        let h = Vector3::new(self.mean.x, self.mean.y, 0.0);
        let n = h.norm();
        let u = if n > 0.0 && n.is_finite() {
            h / n
        } else {
            Vector3::x()
        };
        let w = Vector3::z();
        Matrix3::from_columns(&[u, w.cross(&u), w])
    }

    /// The running field, sampled every `dt` \[s\], its turbulence drawn from streams
    /// `stream, stream + 1, stream + 2` of `seed` (u, v, w). Allocates (the gusts) here, never
    /// per sample.
    pub fn field(&self, dt: f64, seed: u64, stream: u64) -> Result<WindField, ParamError> {
        check::positive("dt", dt)?;
        self.validate()?;
        if self.random_direction {
            let angle = crate::random::SplitMix64::new(seed, stream + DIRECTION_STREAM).uniform()
                * std::f64::consts::TAU;
            let turned = Wind {
                random_direction: false,
                ..self.turned(angle)
            };
            return turned.field(dt, seed, stream);
        }
        let turbulence = match &self.turbulence {
            None => None,
            Some(d) => Some([
                ComponentProcess::new(0, d, dt, seed, stream)?,
                ComponentProcess::new(1, d, dt, seed, stream + 1)?,
                ComponentProcess::new(2, d, dt, seed, stream + 2)?,
            ]),
        };
        Ok(WindField {
            mean: self.mean,
            axes: self.turbulence_axes(),
            turbulence,
            gusts: self.gusts.clone(),
        })
    }
}

/// A [`Wind`] running: call [`WindField::sample`] at `0, dt, 2 dt, ...`.
#[derive(Debug, Clone)]
pub struct WindField {
    mean: Vector3<f64>,
    axes: Matrix3<f64>,
    turbulence: Option<[ComponentProcess; 3]>,
    gusts: Vec<Gust>,
}

impl WindField {
    /// The wind at the next sample time `t` \[s\] (world, m/s); the turbulence moves on by one
    /// period.
    #[inline]
    pub fn sample(&mut self, t: f64) -> Vector3<f64> {
        let mut w = self.mean;
        if let Some([u, v, z]) = &mut self.turbulence {
            w += self.axes * Vector3::new(u.next_sample(), v.next_sample(), z.next_sample());
        }
        for g in &self.gusts {
            w += g.at(t);
        }
        w
    }
}

/// A wind in Python: the dict of `wind=` that reads back as this wind (the turbulence as its
/// intensities and length scales, with the airspeed it is carried at).
#[cfg(feature = "python")]
mod py {
    use pyo3::prelude::*;
    use pyo3::IntoPyObject;

    use super::Wind;
    use crate::uav::wind::Gust;

    type Triple = (f64, f64, f64);

    #[derive(IntoPyObject)]
    struct Scales {
        sigma: Triple,
        length_scales: Triple,
    }

    /// A turbulent wind has its `airspeed`; a steady one has `turbulence` None and none.
    #[derive(IntoPyObject)]
    enum Echo {
        Turbulent {
            mean: Triple,
            turbulence: Scales,
            airspeed: f64,
            gusts: Vec<Gust>,
            direction: Option<&'static str>,
        },
        Steady {
            mean: Triple,
            turbulence: Option<Scales>,
            gusts: Vec<Gust>,
            direction: Option<&'static str>,
        },
    }

    impl<'py> IntoPyObject<'py> for &Wind {
        type Target = PyAny;
        type Output = Bound<'py, PyAny>;
        type Error = PyErr;

        fn into_pyobject(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            let mean = (self.mean.x, self.mean.y, self.mean.z);
            let gusts = self.gusts.clone();
            let direction = self.random_direction.then_some("random");
            let echo = match &self.turbulence {
                Some(t) => Echo::Turbulent {
                    mean,
                    turbulence: Scales {
                        sigma: t.sigma.into(),
                        length_scales: t.length.into(),
                    },
                    airspeed: t.airspeed,
                    gusts,
                    direction,
                },
                None => Echo::Steady {
                    mean,
                    turbulence: None,
                    gusts,
                    direction,
                },
            };
            echo.into_pyobject(py)
        }
    }

    impl<'py> IntoPyObject<'py> for Wind {
        type Target = PyAny;
        type Output = Bound<'py, PyAny>;
        type Error = PyErr;

        fn into_pyobject(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            (&self).into_pyobject(py)
        }
    }
}

/// A wind as a caller states it (the `wind=` dict of the Python API): every part optional,
/// the defaults filled in one place, [`WindSpec::wind`]. Parameters are named as in
/// [`Wind::validate`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WindSpec {
    /// Steady mean wind, world \[m/s\]; `None`: none.
    pub mean: Option<Vector3<f64>>,
    /// Its direction; `None`: the mean as stated.
    pub direction: Option<WindDirection>,
    /// Dryden turbulence; `None`: none.
    pub turbulence: Option<TurbulenceSpec>,
    /// Altitude of the turbulence's intensities and scales \[m\]; `None`: the course's.
    pub altitude: Option<f64>,
    /// Airspeed through the frozen turbulence and of the gusts \[m/s\]; `None`: the mean
    /// wind's speed, at least [`MIN_AIRSPEED`].
    pub airspeed: Option<f64>,
    /// Discrete gusts.
    pub gusts: Vec<GustSpec>,
}

/// Where a [`WindSpec`] blows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindDirection {
    /// The whole wind turned about the vertical by this angle \[deg\].
    Degrees(f64),
    /// A direction drawn for each run ([`Wind::random_direction`]).
    Random,
}

impl std::str::FromStr for WindDirection {
    type Err = crate::error::UnknownName;

    /// The one direction with a name, `"random"` (an angle is a number).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "random" => Ok(WindDirection::Random),
            _ => Err(crate::error::UnknownName {
                value: s.to_owned(),
                expected: Expected::Custom("must be an angle in degrees or \"random\"".into()),
            }),
        }
    }
}

/// The turbulence of a [`WindSpec`]: the standard's of an intensity, or stated in parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TurbulenceSpec {
    /// The low-altitude Dryden model of this intensity (its parameters named `wind.*`).
    Level(Intensity),
    /// The model with these parts (named `wind.turbulence.*`); `None`: light, and the
    /// intensity's tables.
    Stated {
        /// Intensity of the tables; `None`: light.
        intensity: Option<Intensity>,
        /// Standard deviations `u, v, w` \[m/s\]; `None`: the intensity's.
        sigma: Option<[f64; 3]>,
        /// Length scales `u, v, w` \[m\]; `None`: the altitude's.
        length_scales: Option<[f64; 3]>,
    },
}

/// A "1 - cosine" gust of a [`WindSpec`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GustSpec {
    /// Peak velocity, world \[m/s\].
    pub amplitude: Vector3<f64>,
    /// Gust length \[m\].
    pub length: f64,
    /// Time it starts \[s\]; `None`: 0.
    pub start: Option<f64>,
    /// Airspeed it is met at \[m/s\]; `None`: the wind's.
    pub airspeed: Option<f64>,
    /// Rise and fall (`true`) or rise and hold; `None`: `false`.
    pub symmetric: Option<bool>,
}

impl WindSpec {
    /// The wind, its missing parts filled in, met at `altitude` \[m\] unless it states its
    /// own; validated.
    pub fn wind(&self, altitude: f64) -> Result<Wind, ParamError> {
        let mean = self.mean.unwrap_or_else(Vector3::zeros);
        let altitude = self.altitude.unwrap_or(altitude);
        let airspeed = self
            .airspeed
            .unwrap_or_else(|| mean.norm().max(MIN_AIRSPEED));
        let turbulence = match self.turbulence {
            None => None,
            Some(TurbulenceSpec::Level(i)) => Some(
                Dryden::low_altitude(airspeed, altitude, i, None, None)
                    .map_err(|e| e.prefixed("wind."))?,
            ),
            Some(TurbulenceSpec::Stated {
                intensity,
                sigma,
                length_scales,
            }) => {
                let i = intensity.unwrap_or(Intensity::Light);
                Some(
                    Dryden::low_altitude(airspeed, altitude, i, sigma, length_scales)
                        .map_err(|e| e.prefixed("wind.turbulence."))?,
                )
            }
        };
        let gusts = self
            .gusts
            .iter()
            .map(|g| Gust {
                amplitude: g.amplitude,
                length: g.length,
                start: g.start.unwrap_or(0.0),
                airspeed: g.airspeed.unwrap_or(airspeed),
                symmetric: g.symmetric.unwrap_or(false),
            })
            .collect();
        let mut wind = Wind {
            mean,
            turbulence,
            gusts,
            random_direction: false,
        };
        match self.direction {
            None => {}
            Some(WindDirection::Random) => wind.random_direction = true,
            Some(WindDirection::Degrees(deg)) => {
                let deg = check::finite("wind.direction", deg)?;
                wind = wind.turned(deg.to_radians());
            }
        }
        wind.validate()?;
        Ok(wind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uav::wind::dryden_gusts;

    #[test]
    fn a_wind_level_and_a_direction_read_from_their_names() {
        assert_eq!(
            "calm".parse::<WindLevel>().unwrap().wind(5.0).unwrap(),
            Wind::default()
        );
        let light = "light".parse::<WindLevel>().unwrap();
        assert_eq!(light, WindLevel::Standard(Intensity::Light));
        let wind = Wind::of_intensity(Intensity::Light, 5.0, Vector3::x()).unwrap();
        assert_eq!(light.wind(5.0).unwrap(), wind);
        assert!(light.wind(-1.0).is_err());
        let e = "gale"
            .parse::<WindLevel>()
            .unwrap_err()
            .named("wind")
            .to_string();
        assert!(e.contains("\"calm\", \"light\""), "{e}");
        assert_eq!("random".parse::<WindDirection>(), Ok(WindDirection::Random));
        assert!("north".parse::<WindDirection>().is_err());
    }

    /// A random direction turns the whole wind by an angle of the run's own stream: the
    /// speed is kept, the direction differs between runs, and a run repeats itself.
    #[test]
    fn a_random_direction_turns_each_run_alike_and_repeats() {
        let wind = Wind {
            mean: Vector3::new(5.0, 0.0, 0.5),
            random_direction: true,
            ..Wind::default()
        };
        let first = |run: u64| wind.field(0.01, 3, 8 * run).unwrap().sample(0.0);
        let (a, b) = (first(0), first(1));
        for w in [a, b] {
            assert!((w.xy().norm() - 5.0).abs() < 1e-12 && w.z == 0.5, "{w:?}");
        }
        assert!((a - b).norm() > 1e-3);
        assert_eq!(first(1), b);
        let turned = Wind::default().turned(1.0);
        assert!(turned.is_calm());
        let quarter = Wind {
            mean: Vector3::new(2.0, 0.0, 0.0),
            ..Wind::default()
        }
        .turned(std::f64::consts::FRAC_PI_2);
        assert!((quarter.mean - Vector3::new(0.0, 2.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn the_field_is_the_generator_in_the_mean_wind_axes() {
        let d = Dryden::low_altitude(5.0, 30.0, Intensity::Moderate, None, None).unwrap();
        let mean = Vector3::new(0.0, 3.0, 0.0);
        let wind = Wind {
            mean,
            turbulence: Some(d),
            gusts: vec![],
            random_direction: false,
        };
        let (dt, n, seed) = (0.01, 500, 42);
        let uvw = dryden_gusts(n, dt, &d, seed, &|| false).unwrap().unwrap();
        let mut f = wind.field(dt, seed, 0).unwrap();
        for k in 0..n {
            let w = f.sample(k as f64 * dt);
            // u along +y (the mean), v along z x y = -x, w up
            let (u, v, z) = (uvw[3 * k], uvw[3 * k + 1], uvw[3 * k + 2]);
            assert_eq!(w, Vector3::new(-v, 3.0 + u, z), "{k}");
        }
    }

    #[test]
    fn gusts_add_and_bad_parts_are_named() {
        let g = Gust {
            amplitude: Vector3::new(2.0, 0.0, 0.0),
            length: 10.0,
            start: 1.0,
            airspeed: 5.0,
            symmetric: false,
        };
        let wind = Wind {
            mean: Vector3::new(1.0, 0.0, 0.0),
            turbulence: None,
            gusts: vec![g],
            random_direction: false,
        };
        let mut f = wind.field(0.5, 0, 0).unwrap();
        let w: Vec<f64> = (0..8).map(|k| f.sample(k as f64 * 0.5).x).collect();
        assert_eq!(w[0], 1.0);
        assert_eq!(w[7], 3.0);
        let bad = Wind {
            gusts: vec![Gust { length: -1.0, ..g }],
            ..Wind::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("wind.gusts[0].length"));
        let bad = Wind {
            mean: Vector3::new(f64::NAN, 0.0, 0.0),
            ..Wind::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("wind.mean"));
    }

    #[test]
    fn the_shear_profile_gives_w20_at_20_ft() {
        let w = mean_wind_speed(20.0 / PER_FT, Intensity::Light);
        assert!((w - Intensity::Light.w20()).abs() < 1e-12);
        // below 10 ft: the 10 ft value, less than W20
        assert_eq!(
            mean_wind_speed(0.5, Intensity::Severe),
            mean_wind_speed(3.048, Intensity::Severe)
        );
        assert!(mean_wind_speed(1.0, Intensity::Severe) < Intensity::Severe.w20());
        let w = Wind::of_intensity(Intensity::Light, 1.0, Vector3::new(2.0, 0.0, 0.0)).unwrap();
        assert!((w.mean.norm() - mean_wind_speed(1.0, Intensity::Light)).abs() < 1e-12);
    }

    #[test]
    fn a_wind_spec_fills_its_defaults_in_one_place() {
        let calm = WindSpec::default().wind(10.0).unwrap();
        assert_eq!(calm, Wind::default());
        let spec = WindSpec {
            mean: Some(Vector3::new(3.0, 0.0, 0.0)),
            direction: Some(WindDirection::Degrees(90.0)),
            turbulence: Some(TurbulenceSpec::Stated {
                intensity: None,
                sigma: None,
                length_scales: None,
            }),
            gusts: vec![GustSpec {
                amplitude: Vector3::new(1.0, 0.0, 0.0),
                length: 20.0,
                start: None,
                airspeed: None,
                symmetric: None,
            }],
            ..WindSpec::default()
        };
        let w = spec.wind(10.0).unwrap();
        // the airspeed of a hovering vehicle: the mean wind's speed
        let light = Dryden::low_altitude(3.0, 10.0, Intensity::Light, None, None).unwrap();
        assert_eq!(w.turbulence, Some(light));
        assert_eq!((w.gusts[0].start, w.gusts[0].airspeed), (0.0, 3.0));
        assert!(!w.gusts[0].symmetric);
        // turned by 90 degrees: along +y
        assert!((w.mean - Vector3::new(0.0, 3.0, 0.0)).norm() < 1e-12);
        assert!((w.gusts[0].amplitude - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
        let random = WindSpec {
            direction: Some(WindDirection::Random),
            ..WindSpec::default()
        };
        assert!(random.wind(10.0).unwrap().random_direction);
    }

    #[test]
    fn a_wind_spec_names_its_bad_parts() {
        let name = |s: WindSpec| s.wind(10.0).unwrap_err().name.into_owned();
        let level = |airspeed| WindSpec {
            airspeed: Some(airspeed),
            turbulence: Some(TurbulenceSpec::Level(Intensity::Light)),
            ..WindSpec::default()
        };
        assert_eq!(name(level(-1.0)), "wind.airspeed");
        let stated = WindSpec {
            airspeed: Some(-1.0),
            turbulence: Some(TurbulenceSpec::Stated {
                intensity: None,
                sigma: None,
                length_scales: None,
            }),
            ..WindSpec::default()
        };
        assert_eq!(name(stated), "wind.turbulence.airspeed");
        let turned = WindSpec {
            direction: Some(WindDirection::Degrees(f64::NAN)),
            ..WindSpec::default()
        };
        assert_eq!(name(turned), "wind.direction");
    }
}
