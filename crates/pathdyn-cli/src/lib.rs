//! The `pathdyn` command as a library: reading and checking problem files,
//! writing results, the built-in examples, and the one module that calls the
//! core ([`pipeline`]). The binary (`src/main.rs`) is a thin layer on top.

pub mod cli;
pub mod examples;
pub mod output;
pub mod pipeline;
pub mod problem;
pub mod tables;
