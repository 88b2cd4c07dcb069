//! Other tools' formats.

pub mod osim;
