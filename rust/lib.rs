//! it2fpid: interval type-2 fuzzy PID controllers, after the seed paper
//! "Double-Input Interval Type-2 Fuzzy Logic Controllers: Analysis and Design".
#![forbid(unsafe_code)]

pub mod control;
pub mod fuzzy;
pub mod sim;
pub mod uav;

#[cfg(feature = "python")]
mod python;
