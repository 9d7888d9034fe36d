//! Command implementations of the `fmusyn` binary that are more than a few lines.

pub mod design;
