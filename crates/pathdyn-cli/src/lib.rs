//! The `pathdyn` command as a library: reading and checking problem files,
//! writing results, the built-in examples, and the one module that calls the
//! core ([`pipeline`]). The binary (`src/main.rs`) is a thin layer on top.

pub mod cli;
pub mod examples;
pub mod output;
pub mod pipeline;
pub mod problem;
pub mod progress;
pub mod tables;

/// Exit status of an invalid problem (or command line).
pub const EXIT_INVALID: u8 = 2;
/// Exit status of a path that cannot be followed within the limits.
pub const EXIT_INFEASIBLE: u8 = 3;
/// Exit status of any other error.
pub const EXIT_OTHER: u8 = 1;

/// The exit status for an error: 2 for a [`problem::ProblemError`], 3 for a
/// [`pipeline::InfeasibleError`], 1 for anything else.
pub fn exit_status(e: &anyhow::Error) -> u8 {
    if e.downcast_ref::<problem::ProblemError>().is_some() {
        EXIT_INVALID
    } else if e.downcast_ref::<pipeline::InfeasibleError>().is_some() {
        EXIT_INFEASIBLE
    } else {
        EXIT_OTHER
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    #[test]
    fn exit_status_follows_the_error_kind_even_with_context() {
        let p = problem::ProblemError {
            file: "p.toml".into(),
            line: None,
            field: "grid.points".into(),
            reason: "must be at least 2".into(),
        };
        let e = Err::<(), _>(p).context("while reading").unwrap_err();
        assert_eq!(exit_status(&e), 2);
        let i = pathdyn_core::solve::Infeasible {
            s: 0.25,
            index: 7,
            joint: Some(1),
            limit: "torque_max".into(),
            reason: "gravity alone needs more".into(),
        };
        let e = anyhow::Error::new(pipeline::InfeasibleError(i));
        assert_eq!(exit_status(&e), 3);
        let msg = e.to_string();
        assert!(msg.contains("s = 0.25") && msg.contains("torque_max limit of joint 1"), "{msg}");
        assert_eq!(exit_status(&anyhow::anyhow!("cannot write the result")), 1);
    }
}
