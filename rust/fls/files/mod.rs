//! File formats of fuzzy systems: MATLAB's Fuzzy Logic Toolbox `.fis` (type-1 Sugeno, and
//! type-1 Mamdani: [`mamdani`]) and the `.t2fis` of Taskin and Kumbasar's IT2-FLS toolbox for
//! MATLAB (interval type-2 Sugeno: an upper and a lower MF per set, each with its height as
//! last parameter; interval consequents).
//!
//! [`read()`] parses a file into a [`FileSystem`], [`write()`] writes a [`Tsk`] and
//! [`mamdani::write`] a [`Mamdani`]; a file that does not read is a
//! [`FlsError::File`] naming the line and the field, a system that the format cannot hold
//! exactly is a [`FlsError::Unwritable`]. Numbers are written in Rust's shortest exact
//! form and read back exactly, so that a system written and read gives the same outputs, bit
//! for bit.
//!
//! Sizes are checked before anything is built: at most [`MAX_BYTES`] bytes, [`MAX_INPUTS`]
//! inputs, [`MAX_OUTPUTS`] outputs, [`MAX_MFS`] MFs per variable, [`MAX_SETS`] sets in all
//! ([`MAX_GRID_SETS`] of them of curved MFs checked on a grid) and [`MAX_RULES`] rules; nothing is allocated from a count the file declares, only from what it
//! holds.
pub mod mamdani;
mod read;
mod syntax;
mod write;

use std::str::FromStr;

use super::reducers::Reducer;
use super::rules::is_name;
use super::system::Input;
use super::{FlsError, Mamdani, Tsk};

/// The system a file holds.
#[derive(Debug, Clone, PartialEq)]
pub enum FileSystem {
    /// A Sugeno system (`.t2fis`, a Sugeno `.fis`).
    Tsk(Tsk),
    /// A type-1 Mamdani system (a Mamdani `.fis`).
    Mamdani(Mamdani),
}

impl FileSystem {
    /// The inputs.
    pub fn inputs(&self) -> &[Input] {
        match self {
            FileSystem::Tsk(t) => t.inputs(),
            FileSystem::Mamdani(m) => m.inputs(),
        }
    }

    /// `(y_l, y_r, y)` of each output at the point `x`.
    pub fn evaluate(&self, x: &[f64], reducer: Reducer) -> Result<Vec<(f64, f64, f64)>, FlsError> {
        match self {
            FileSystem::Tsk(t) => t.evaluate(x, reducer),
            FileSystem::Mamdani(m) => m.evaluate(x, reducer),
        }
    }

    /// The file's text in `format` ([`write()`] or [`write_mamdani`]).
    pub fn write(&self, format: Format) -> Result<String, FlsError> {
        match self {
            FileSystem::Tsk(t) => write(t, format),
            FileSystem::Mamdani(m) => write_mamdani(m, format),
        }
    }
}

/// The largest file read.
pub const MAX_BYTES: usize = 16 << 20;
/// The most inputs.
pub const MAX_INPUTS: usize = 64;
/// The most outputs.
pub const MAX_OUTPUTS: usize = 64;
/// The most MFs of one input or output.
pub const MAX_MFS: usize = 1024;
/// The most input sets in all (each pair of two curved MFs is checked on a grid).
pub const MAX_SETS: usize = 4096;
/// The most input sets whose lower MF is checked on a grid ([`It2Set::checked_on_grid`]:
/// curved MFs of different shapes or centres), each some 20,000 evaluations.
///
/// [`It2Set::checked_on_grid`]: crate::fls::It2Set::checked_on_grid
pub const MAX_GRID_SETS: usize = 512;
/// The most rules.
pub const MAX_RULES: usize = 100_000;

/// A file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// MATLAB's Fuzzy Logic Toolbox, type-1 Sugeno or Mamdani.
    Fis,
    /// Taskin and Kumbasar's IT2-FLS toolbox, interval type-2 Sugeno.
    T2fis,
}

/// The formats' names (their extensions).
pub const FORMAT_NAMES: &[&str] = &["fis", "t2fis"];

impl FromStr for Format {
    type Err = crate::error::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "fis" => Ok(Format::Fis),
            "t2fis" => Ok(Format::T2fis),
            _ => Err(crate::error::UnknownName::one_of(s, FORMAT_NAMES)),
        }
    }
}

impl Format {
    /// The extension, without the dot.
    pub fn name(self) -> &'static str {
        match self {
            Format::Fis => "fis",
            Format::T2fis => "t2fis",
        }
    }
}

/// The system in `bytes` (UTF-8 text) of format `format`.
pub fn read(bytes: &[u8], format: Format) -> Result<FileSystem, FlsError> {
    if bytes.len() > MAX_BYTES {
        return Err(syntax::error(
            1,
            "file",
            format!("{} bytes: at most {MAX_BYTES} are read", bytes.len()),
        ));
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
        syntax::error(line, "text", format!("not UTF-8 (byte {at})"))
    })?;
    read::system(text, format)
}

/// `tsk` as the text of a file of format `format`.
pub fn write(tsk: &Tsk, format: Format) -> Result<String, FlsError> {
    write::system(tsk, format)
}

/// `m` as the text of a file of format `format`: a `.fis` ([`mamdani::write`]); `.t2fis`
/// holds Sugeno systems only.
pub fn write_mamdani(m: &Mamdani, format: Format) -> Result<String, FlsError> {
    match format {
        Format::Fis => mamdani::write(m),
        Format::T2fis => Err(write::unwritable(
            format,
            "the system".to_owned(),
            "a Mamdani system: .t2fis holds Sugeno systems; write .fis",
        )),
    }
}

/// `v` as written in a file: an integer without a fraction (`1`, `-0`), `Inf`/`-Inf`, else
/// Rust's shortest form that reads back to the same float (`-1.8`, `1e-7`).
pub fn number_text(v: f64) -> String {
    if v.is_infinite() {
        if v > 0.0 { "Inf" } else { "-Inf" }.to_owned()
    } else if v == v.trunc() && v.abs() < 1e15 {
        if v == 0.0 && v.is_sign_negative() {
            "-0".to_owned()
        } else {
            format!("{v}")
        }
    } else {
        format!("{v:?}")
    }
}

/// A name of the rule grammar made from `raw` and not in `taken`: other characters become
/// `_`, a leading digit gets a `_` before it, a keyword a `_` after it; an empty or taken
/// result is `fallback` (with `_2`, `_3`, ... if that is taken too).
pub fn identifier(raw: &str, fallback: &str, taken: &[String]) -> String {
    let mut s: String = raw
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.chars()
        .next()
        .is_some_and(|c| !(c.is_ascii_alphabetic() || c == '_'))
    {
        s.insert(0, '_');
    }
    if !s.is_empty() && !is_name(&s) {
        s.push('_');
    }
    if s.is_empty() || taken.contains(&s) {
        s = fallback.to_owned();
        let mut k = 2;
        while taken.contains(&s) {
            s = format!("{fallback}_{k}");
            k += 1;
        }
    }
    s
}

#[cfg(test)]
mod tests;
