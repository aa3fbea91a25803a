//! Eqs. (15), (16) and (17) exactly as printed in the paper, with `a = alpha1 * alpha2`,
//! `x = sigma1`, `y = sigma2`. They are kept only so that tests (and `docs/closed_form_audit.md`)
//! can show where each one agrees with the definition; use [`super::closed_form`] for anything
//! else. No saturation is applied: the paper states them on [-1, 1]^2.

/// Eq. (15), `phi_{L=3}`: stated for `Omega1 u Omega2` (where `yl <= 0`).
pub fn phi_l3(x: f64, y: f64, a: f64) -> f64 {
    (x * (y + 1.0) - x * y + y * (x + 1.0)) / (a * (x + 1.0) * (y + 1.0) - x - y * (x + 1.0))
}

/// Eq. (15), `phi_{L=6}`: stated for `Omega3` (where `yl >= 0`).
pub fn phi_l6(x: f64, y: f64, a: f64) -> f64 {
    (a * y - a * x * (y - 1.0)) / ((x - 1.0) * (y - 1.0) + a * (x + y - y * x))
}

/// Eq. (15), `phi_{R=3}`: stated for `Omega1` (where `yr <= 0`).
pub fn phi_r3(x: f64, y: f64, a: f64) -> f64 {
    (a * x + a * y * (x + 1.0)) / ((x + 1.0) * (y + 1.0) - a * (x * y + x + y))
}

/// Eq. (15), `phi_{R=6}`: stated for `Omega2 u Omega3` (where `yr >= 0`).
pub fn phi_r6(x: f64, y: f64, a: f64) -> f64 {
    (x * (1.0 - y) + x * y - y * (1.0 - x)) / (a * (x - 1.0) * (y - 1.0) - x - y * (x - 1.0))
}

/// Eq. (16), `phi_1`: stated for `Omega1`.
pub fn phi_1(x: f64, y: f64, a: f64) -> f64 {
    0.5 * (a * (x * y - x - y)) / ((x - 1.0) * (y - 1.0) + a * x - a * y * (x - 1.0))
        + 0.5 * (x * y - x - y) / (x + y - x * y + a * (x - 1.0) * (y - 1.0))
}

/// Eq. (16), `phi_2`: stated for `Omega2`.
pub fn phi_2(x: f64, y: f64, a: f64) -> f64 {
    0.5 * (y * (x + 1.0) - a * x * (y - 1.0)) / (y * (x + 1.0) - a * x - a * (x + 1.0) * (y - 1.0))
        - 0.5 * (x * (y - 1.0) - a * y * (x + 1.0))
            / (x * (y - 1.0) + a * y - a * (x + 1.0) * (y - 1.0))
}

/// Eq. (16), `phi_3`: stated for `Omega3`.
pub fn phi_3(x: f64, y: f64, a: f64) -> f64 {
    0.5 * (a * (x + y - x * y)) / ((x - 1.0) * (y - 1.0) + a * x - a * y * (x - 1.0))
        - 0.5 * (x * y - x - y) / (x + y - x * y + a * (x - 1.0) * (y - 1.0))
}

/// Eq. (17), `omega12` as printed.
pub fn omega12(x: f64, a: f64) -> f64 {
    if x < 0.0 {
        -x / (x + a - a * x)
    } else {
        -a * x / (x - a * x + 1.0)
    }
}

/// Eq. (17), `omega23` as printed.
pub fn omega23(x: f64, a: f64) -> f64 {
    if x < 0.0 {
        -x / (a - x + a * x)
    } else {
        -a * x / (a * x - x + 1.0)
    }
}
