//! A general interval type-2 fuzzy-systems toolkit: IT2 sets of the usual shapes
//! ([`sets`]), rules in text or built ([`rules`]), TSK systems of any number of inputs and
//! outputs ([`system`]), Mamdani systems with IT2 output sets ([`mamdani`]) and the type
//! reducers of the literature under one contract for the
//! degenerate cases ([`reducers`]).
//!
//! The seed paper's controller is a special case: its triangular partitions are
//! [`sets::It2Set::scaled`] triangles with `lower = alpha * upper`, Table I is nine rules with
//! singleton consequents, and the `exact` reducer is the fuzzy core's Karnik-Mendel
//! ([`crate::fuzzy::type_reduction::km_sorted`]), so that [`Tsk`] gives the bits of
//! [`crate::fuzzy::FuzzySystem`] (tested).
pub mod any;
pub mod error;
pub mod exp;
pub mod files;
pub mod mamdani;
pub mod reducers;
pub mod rules;
pub mod sets;
pub mod split;
pub mod system;

pub use any::AnySystem;
pub use error::FlsError;
pub use mamdani::{Mamdani, Method, Output};
pub use reducers::{reduce, Reduced, Reducer, REDUCER_NAMES};
pub use sets::{It2Set, Mf, Shape};
pub use system::{Input, TNorm, Tsk, Workspace};
