//! Sections II and III of the paper: the double-input interval type-2 fuzzy logic controller
//! (DI-IT2-FLC).
//!
//! The *definition* of the controller is the rule base ([`rules`]) over IT2 triangular sets
//! ([`sets`]), product t-norm firing intervals (eq. 5) and exact Karnik-Mendel centre-of-sets type
//! reduction ([`type_reduction`], eq. 12), assembled in [`system`]. The closed form of the paper
//! (eqs. 13-18) is in [`closed_form`], corrected where the printed text is wrong; the formulas as
//! printed are kept verbatim in [`printed`] so that tests can show where each one holds, and the
//! closed form the authors' ROS node codes is in [`authors`].
pub mod authors;
mod batch;
pub mod closed_form;
#[cfg(test)]
mod dispatch_tests;
pub mod error;
pub mod printed;
pub mod rules;
pub mod sets;
pub mod system;
pub mod type_reduction;

pub use closed_form::Region;
pub use error::FuzzyError;
pub use rules::RuleBase;
pub use sets::{Fou, Partition};
pub use system::FuzzySystem;
pub use type_reduction::{karnik_mendel, karnik_mendel_until, Firing, KM_POLL};
