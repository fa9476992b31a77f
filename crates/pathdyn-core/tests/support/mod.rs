//! Helpers shared by the integration tests of pathdyn-core. Each test file
//! pulls this in with `mod support;` and uses only part of it.
//!
//! - [`dynamics`]: the xorshift64* RNG, random chains and states, built-in arms;
//! - [`rng`]: SplitMix64, the generator of the paper, space and reachability tests;
//! - [`alloc`]: a per-thread counting allocator (each test installs it with
//!   `#[global_allocator]` itself, so that only those tests count);
//! - [`sets`]: grid, point-mass set, brute-force u intervals, a bisection for
//!   the largest x and a row-excess checker, independent of the solvers;
//! - [`paper`]: random vertical arms of the paper tests;
//! - [`polygon`]: vertex-list comparison of polygons to 1e-9;
//! - [`robots`]: random chains, arms and waypoint paths of the robustness tests.
#![allow(dead_code)]

pub mod alloc;
pub mod dynamics;
pub mod paper;
pub mod polygon;
pub mod rng;
pub mod robots;
pub mod sets;
