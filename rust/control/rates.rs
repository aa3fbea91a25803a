//! Body-rate inner loop: a collective thrust and body rates commanded from outside, below the
//! geometric controller's attitude loop ([`super::geometric`]).
//!
//! The rate part of Lee's attitude law (T. Lee, M. Leok, N. H. McClamroch, CDC 2010, eq. (13)),
//! with the gyroscopic feed-forward and no attitude term:
//!
//! ```text
//! f = f_c                                       collective thrust [N], along the body z axis
//! M = -k_Om ∘ (Omega - Omega_d) + Omega x J Omega                    body moment [N m]
//! ```
//!
//! with `Omega` the measured body angular velocity and `Omega_d` the commanded one \[rad/s\]
//! (body axes), `J` the inertia \[kg m^2\] and `k_Om` the angular-rate gain \[N m s/rad\] per
//! body axis: that of the geometric controller's attitude loop
//! ([`super::GeometricGains::k_omega`], `2 zeta w_n J_ii`), so the rates respond as they do
//! inside that loop. With the feed-forward cancelling `Omega x J Omega` of the dynamics
//! (`J Omega' = M - Omega x J Omega`) and `Omega_d` held, the closed loop is
//! `J e' = -k_Om ∘ e` for `e = Omega - Omega_d`: each axis of a diagonal inertia is a first-order
//! response with time constant `tau_i = J_ii / k_Om,i` (31 ms in roll and pitch, 125 ms in yaw
//! for the default gains), before the motors' lag. Lee's term `-J (Omega x R^T R_d Omega_d)`,
//! which carries the desired rates into the body frame of a desired attitude, is absent: there
//! is no desired attitude, the rates are commanded in the body frame.
//!
//! The thrust and moment go through the vehicle's [`Allocator`] like the geometric
//! controller's, within the motor limits.

use nalgebra::{Matrix3, Vector3, Vector4, Vector6};

use crate::error::{Expected, ParamError};
use crate::lanes::{is_diagonal, mul_diagonal_or_full};
use crate::uav::{Allocator, State, Y6};

/// A collective thrust and body rates: the set-point of a [`RateController`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RatesCommand {
    /// Collective thrust along the body z axis \[N\], in `[0, max_thrust]`.
    pub thrust: f64,
    /// Desired angular velocity `Omega_d`, body axes \[rad/s\].
    pub rates: Vector3<f64>,
}

impl RatesCommand {
    /// Thrust \[N\] and body rates \[rad/s\].
    pub fn new(thrust: f64, rates: Vector3<f64>) -> Self {
        Self { thrust, rates }
    }
}

/// The body-rate loop of the module equations, with the internal model it needs (inertia,
/// allocation) and the thrust range it accepts.
#[derive(Clone, Debug, PartialEq)]
pub struct RateController {
    k_omega: Vector3<f64>,
    inertia: Matrix3<f64>,
    /// Whether `inertia` is diagonal ([`crate::lanes::mul_diagonal_or_full`]).
    diagonal: bool,
    allocator: Allocator,
    /// `sum_i k_f,i w_max^2` \[N\]: every rotor at full speed.
    max_thrust: f64,
    /// `m g` \[N\].
    hover_thrust: f64,
}

impl RateController {
    /// The rate loop of `vehicle` (its inertia and allocation form the model) with the
    /// angular-rate gain `k_omega` \[N m s/rad\] per body axis, finite and `> 0` (give the
    /// geometric controller's, [`super::GeometricGains::k_omega`], to respond as its attitude
    /// loop does; [`super::VelocityController::rate_loop`] does).
    pub fn new(vehicle: &Y6, k_omega: Vector3<f64>) -> Result<Self, ParamError> {
        if !k_omega.iter().all(|x| x.is_finite() && *x > 0.0) {
            return Err(ParamError::new(
                "k_omega",
                k_omega.as_slice(),
                Expected::Positive,
            ));
        }
        let p = vehicle.params();
        Ok(Self::from_model(
            k_omega,
            p.inertia,
            vehicle.allocator().clone(),
            p.mass * p.gravity,
        ))
    }

    /// From the parts of a validated model: the gain (finite, `> 0`), the inertia
    /// \[kg m^2\], the allocation and the weight `m g` \[N\].
    pub(super) fn from_model(
        k_omega: Vector3<f64>,
        inertia: Matrix3<f64>,
        allocator: Allocator,
        hover_thrust: f64,
    ) -> Self {
        let (_, w2_max) = allocator.squared_speed_limits();
        let max_thrust = allocator.matrix().row(0).sum() * w2_max;
        Self {
            k_omega,
            diagonal: is_diagonal(&inertia),
            inertia,
            allocator,
            max_thrust,
            hover_thrust,
        }
    }

    /// The angular-rate gain `k_Omega` per body axis \[N m s/rad\].
    pub fn k_omega(&self) -> &Vector3<f64> {
        &self.k_omega
    }

    /// The largest thrust accepted \[N\]: every rotor at full speed, `sum_i k_f,i w_max^2`.
    pub fn max_thrust(&self) -> f64 {
        self.max_thrust
    }

    /// The thrust that holds a level hover in calm air, the weight `m g` \[N\].
    pub fn hover_thrust(&self) -> f64 {
        self.hover_thrust
    }

    /// Time constant of the rate response per body axis, `J_ii / k_Omega,i` \[s\] (the
    /// inertia's diagonal; exact for a diagonal inertia, before the motors' lag).
    pub fn time_constants(&self) -> Vector3<f64> {
        self.inertia.diagonal().component_div(&self.k_omega)
    }

    /// Check a command: the thrust finite and in `[0, max_thrust]` (a [`ParamError`] naming
    /// `thrust`), the rates finite (naming `rates`).
    pub fn check(&self, command: &RatesCommand) -> Result<(), ParamError> {
        let f = command.thrust;
        if !(0.0..=self.max_thrust).contains(&f) {
            return Err(ParamError::custom(
                "thrust",
                f,
                format!(
                    "must be finite and in [0, max_thrust = {}] N",
                    self.max_thrust
                ),
            ));
        }
        if !command.rates.iter().all(|x| x.is_finite()) {
            return Err(ParamError::new(
                "rates",
                command.rates.as_slice(),
                Expected::Finite,
            ));
        }
        Ok(())
    }

    /// The moment `M = -k_Om ∘ (Omega - Omega_d) + Omega x J Omega` \[N m\] for the measured
    /// body rates `omega` and the desired `desired` \[rad/s\] (module equations). Finite for
    /// finite input: where the sum overflows (the gyroscopic term beyond `|Omega| ~ 1e154`,
    /// far outside any flight envelope), the damping term alone, clamped to the float range
    /// (the allocator saturates either way).
    #[inline]
    pub fn moment(&self, omega: &Vector3<f64>, desired: &Vector3<f64>) -> Vector3<f64> {
        let damping = -self.k_omega.component_mul(&(omega - desired));
        let moment =
            damping + omega.cross(&mul_diagonal_or_full(&self.inertia, self.diagonal, omega));
        if moment.iter().all(|x| x.is_finite()) {
            moment
        } else {
            damping.map(|x| x.clamp(-f64::MAX, f64::MAX))
        }
    }

    /// Rotor-speed commands \[rad/s\] for `command` at the measured `state`: the thrust and
    /// [`RateController::moment`] allocated within the motor limits.
    #[inline]
    pub fn command(&self, state: &State, command: &RatesCommand) -> Vector6<f64> {
        let m = self.moment(&state.angular_velocity, &command.rates);
        self.allocator
            .allocate(&Vector4::new(command.thrust, m[0], m[1], m[2]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{GeometricGains, VelocityController};
    use crate::uav::Y6Params;
    use proptest::prelude::*;

    fn rates() -> (RateController, Y6) {
        let y6 = Y6::new(Y6Params::default()).unwrap();
        let c = VelocityController::new(&y6, GeometricGains::default()).unwrap();
        (c.rate_loop(), y6)
    }

    #[test]
    fn the_rate_loop_of_the_geometric_controller_has_its_gain_and_the_vehicle_limits() {
        let (r, y6) = rates();
        let p = y6.params();
        assert_eq!(r.k_omega(), &GeometricGains::default().k_omega);
        assert_eq!(r, RateController::new(&y6, r.k_omega).unwrap());
        let max = p.thrust_coefficients.sum() * p.max_rotor_speed * p.max_rotor_speed;
        assert!((r.max_thrust() - max).abs() <= 1e-12 * max);
        assert_eq!(r.hover_thrust(), p.mass * p.gravity);
        // 2 zeta w_n J_ii: 1 / 32 s in roll and pitch, 1 / 8 s in yaw
        let tau = r.time_constants();
        for (t, want) in tau.iter().zip([1.0 / 32.0, 1.0 / 32.0, 1.0 / 8.0]) {
            assert!((t - want).abs() < 1e-12, "{tau:?}");
        }
        let bad = RateController::new(&y6, Vector3::new(1.0, 0.0, 1.0)).unwrap_err();
        assert!(bad.to_string().contains("k_omega"), "{bad}");
    }

    #[test]
    fn hover_thrust_and_no_rates_give_the_hover_speeds() {
        let (r, y6) = rates();
        let s = y6.hover_state(Vector3::zeros());
        let cmd = RatesCommand::new(r.hover_thrust(), Vector3::zeros());
        assert_eq!(r.command(&s, &cmd), y6.hover_rotor_speeds().unwrap());
    }

    #[test]
    fn the_moment_is_the_printed_law() {
        let (r, y6) = rates();
        let j = y6.params().inertia;
        let w = Vector3::new(0.3, -1.2, 2.0);
        let wd = Vector3::new(1.0, 0.5, -0.5);
        let want = -r.k_omega.component_mul(&(w - wd)) + w.cross(&(j * w));
        assert_eq!(r.moment(&w, &wd), want);
        // a rate below the command: a moment that speeds it up, about that axis
        let m = r.moment(&Vector3::zeros(), &Vector3::new(1.0, 0.0, 0.0));
        assert!(m[0] > 0.0 && m[1] == 0.0 && m[2] == 0.0, "{m:?}");
    }

    #[test]
    fn bad_commands_name_the_parameter() {
        let (r, _) = rates();
        let ok = RatesCommand::new(r.max_thrust(), Vector3::zeros());
        assert!(r.check(&ok).is_ok());
        assert!(r.check(&RatesCommand::new(0.0, Vector3::zeros())).is_ok());
        for f in [
            -1e-9,
            r.max_thrust() * (1.0 + 1e-12),
            f64::NAN,
            f64::INFINITY,
        ] {
            let e = r
                .check(&RatesCommand::new(f, Vector3::zeros()))
                .unwrap_err();
            assert_eq!(e.name, "thrust", "{e}");
            assert!(e.to_string().contains("max_thrust"), "{e}");
        }
        let e = r
            .check(&RatesCommand::new(10.0, Vector3::new(0.0, f64::NAN, 0.0)))
            .unwrap_err();
        assert_eq!(e.name, "rates", "{e}");
    }

    proptest! {
        // PROPTEST_CASES, when set, overrides the count (the fast tier of .ci/run lowers it)
        #![proptest_config(prop::test_runner::contextualize_config(
            ProptestConfig::with_cases(2000)
        ))]

        /// Any finite angular velocity and command (magnitudes up to the float range): rotor
        /// speeds within the limits.
        #[test]
        fn every_finite_state_gives_speeds_within_the_limits(
            w in prop::array::uniform3(-308.0..308.25f64),
            wd in prop::array::uniform3(-308.0..308.25f64),
            signs in prop::array::uniform6(prop::bool::ANY),
            thrust in 0.0..=1.0f64,
        ) {
            let (r, y6) = rates();
            let signed = |e: f64, s: bool| if s { -1.0 } else { 1.0 } * 10f64.powf(e).min(f64::MAX);
            let s = State {
                angular_velocity: Vector3::from_fn(|i, _| signed(w[i], signs[i])),
                ..State::default()
            };
            let cmd = RatesCommand::new(
                thrust * r.max_thrust(),
                Vector3::from_fn(|i, _| signed(wd[i], signs[3 + i])),
            );
            prop_assert!(r.check(&cmd).is_ok());
            let speeds = r.command(&s, &cmd);
            let max = y6.params().max_rotor_speed;
            prop_assert!(speeds.iter().all(|&x| (0.0..=max).contains(&x)), "{:?}", speeds);
        }
    }
}
