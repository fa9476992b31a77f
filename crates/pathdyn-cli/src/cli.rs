//! The command line, as clap derive types.

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

const LONG_ABOUT: &str = "\
pathdyn projects a robot's equations of motion onto a prescribed path: along the
path coordinate s every joint torque reads tau = a(s) sdd + b(s) sd^2 + c(s).
The limits (torques, speeds, accelerations, tool speed) then cut a convex polygon
out of the plane of u = (sd^2)' and x = sd^2 at every s; together these polygons
form the mobility space, and the fastest motion along the path runs on its border.

A run reads a problem file (TOML: robot, path, limits, grid, boundary, solver;
see docs/problem-format.md) and writes JSON results.

Exit status: 0 done; 2 the problem is invalid (the message names the file, the
field and why); 3 the path cannot be followed within the limits (the message
names s, the joint and the limit); 1 any other error (e.g. an output file that
cannot be written). A failed run leaves existing output files untouched.";

const AFTER_HELP: &str = "\
Getting started:
  pathdyn demo                                    solve a built-in example into ./pathdyn-demo/
  pathdyn examples                                list the built-in examples
  pathdyn examples fig10-horizontal-circle --out circle
  pathdyn solve circle/problem.toml -o circle/result.json --csv circle/result.csv";

/// The `pathdyn` command.
#[derive(Debug, Parser)]
#[command(
    name = "pathdyn",
    version,
    about = "Robot path dynamics: the time-optimal motion along a path, its mobility space, and checks of any motion",
    long_about = LONG_ABOUT,
    after_help = AFTER_HELP
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Compute the time-optimal motion along the path.
    #[command(
        long_about = "Compute the time-optimal motion along the problem's path within its limits and write it \
                      as JSON (duration; s, sd, sdd, t; q, qd, qdd, torque per joint; the maximum velocity \
                      curve; switching points; timings).",
        after_help = "Example:\n  pathdyn solve problem.toml -o result.json --csv result.csv --plots plots/"
    )]
    Solve {
        /// The problem file (TOML).
        problem: PathBuf,
        /// Where to write the result (JSON).
        #[arg(short = 'o', long = "output", value_name = "RESULT.json")]
        output: PathBuf,
        /// Also write the result as CSV, one row per grid point
        /// (s, t, sd, sdd, q_i, qd_i, qdd_i, torque_i).
        #[arg(long, value_name = "FILE.csv")]
        csv: Option<PathBuf>,
        /// Also draw the standard plots into this folder (created if needed).
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
        /// Also simulate the robot's forward dynamics under the computed
        /// torques (RK4, light computed-torque feedback) and report in the
        /// result how far the tip strays from the path and when it arrives.
        #[arg(long)]
        simulate: bool,
    },
    /// Write the projected dynamics a(s), b(s), c(s) and the joint path q(s).
    #[command(
        long_about = "Write the projected dynamics tau = a(s) sdd + b(s) sd^2 + c(s) at every grid point, \
                      with the joint path q(s), q'(s), q''(s), as JSON.",
        after_help = "Example:\n  pathdyn coefficients problem.toml -o coefficients.json"
    )]
    Coefficients {
        /// The problem file (TOML).
        problem: PathBuf,
        /// Where to write the coefficients (JSON).
        #[arg(short = 'o', long = "output", value_name = "COEFFS.json")]
        output: PathBuf,
    },
    /// Write the mobility space: one polygon per grid point.
    #[command(
        long_about = "Write the mobility space: at every grid point the polygon of allowed (u, x) = \
                      ((sd^2)', sd^2), its vertices counter-clockwise and which limit bounds each edge, and the \
                      largest x (the maximum velocity curve squared).",
        after_help = "Example:\n  pathdyn space problem.toml -o space.json --mesh space.ply"
    )]
    Space {
        /// The problem file (TOML).
        problem: PathBuf,
        /// Where to write the space (JSON).
        #[arg(short = 'o', long = "output", value_name = "SPACE.json")]
        output: PathBuf,
        /// Also write the space's surface as a triangle mesh (ASCII PLY) in
        /// (u, x, s) coordinates.
        #[arg(long, value_name = "FILE.ply")]
        mesh: Option<PathBuf>,
    },
    /// Check whether a given motion stays inside the mobility space.
    #[command(
        long_about = "Check whether a given motion along the path stays within the limits. The motion is a CSV \
                      with header `s,sd` (path coordinate and path speed), interpolated linearly in s onto the \
                      problem's grid. Writes whether it is feasible, where it leaves the space and by how much, \
                      and the torques along it. An infeasible profile is a result, not an error: exit status 0.",
        after_help = "Example:\n  pathdyn check problem.toml --profile motion.csv -o check.json"
    )]
    Check {
        /// The problem file (TOML).
        problem: PathBuf,
        /// The motion to check: CSV with header `s,sd`, s strictly increasing, sd >= 0.
        #[arg(long, value_name = "PROFILE.csv")]
        profile: PathBuf,
        /// Where to write the check (JSON).
        #[arg(short = 'o', long = "output", value_name = "CHECK.json")]
        output: PathBuf,
    },
    /// Draw one plot from a problem or from a result file.
    #[command(
        long_about = "Draw one plot. INPUT is a problem file (.toml: the plot is computed from it) or a result \
                      of `pathdyn solve` (.json). Kinds: polygons (the polygons of six grid points in the \
                      (u, x) plane), polygon-stack (all polygons superimposed), space3d (the mobility space over s), extremals (the maximum velocity curve \
                      and the extremals over s), torques (the joint torques along the motion), path3d (the tip's \
                      path and the robot).",
        after_help = "Example:\n  pathdyn plot torques result.json -o torques.svg"
    )]
    Plot {
        /// Which plot.
        kind: PlotKind,
        /// A problem file (.toml) or a result of `pathdyn solve` (.json).
        input: PathBuf,
        /// Where to write the picture (.svg or .png).
        #[arg(short = 'o', long = "output", value_name = "FILE.svg")]
        output: PathBuf,
    },
    /// List the built-in examples, or write one into a folder.
    #[command(
        long_about = "Without NAME: list the built-in examples, one line each. With NAME and --out: write that \
                      example's problem file (problem.toml) and its data files into the folder.",
        after_help = "Example:\n  pathdyn examples\n  pathdyn examples fig12-spiral --out spiral"
    )]
    Examples {
        /// The example to write.
        name: Option<String>,
        /// The folder to write it into (created if needed).
        #[arg(long, value_name = "DIR", requires = "name")]
        out: Option<PathBuf>,
        /// Replace files that exist already.
        #[arg(long, requires = "out")]
        force: bool,
    },
    /// The main job on a built-in example: write it, solve it, write results and plots.
    #[command(
        long_about = "Write the built-in example fig11-extremals into a folder, solve it, and write the result \
                      (JSON and CSV), the mobility space and the plots there.",
        after_help = "Example:\n  pathdyn demo --out my-demo"
    )]
    Demo {
        /// The folder for the example and its results (created if needed;
        /// files of an earlier demo there are replaced).
        #[arg(long, value_name = "DIR", default_value = "pathdyn-demo")]
        out: PathBuf,
    },
    /// Read and check a problem file without computing anything.
    #[command(
        long_about = "Read and check a problem file: every field, the files it names, and (for the built-in arm) \
                      the joint counts. Prints a one-paragraph summary. Exit status 2 if it is invalid.",
        after_help = "Example:\n  pathdyn validate problem.toml"
    )]
    Validate {
        /// The problem file (TOML).
        problem: PathBuf,
    },
}

/// The plots `pathdyn plot` can draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PlotKind {
    /// Polygons of six grid points in the (u, x) plane, edges labelled.
    Polygons,
    /// All polygons along the path superimposed.
    PolygonStack,
    /// The mobility space over s.
    Space3d,
    /// Maximum velocity curve and extremals over s.
    Extremals,
    /// Joint torques along the motion.
    Torques,
    /// The tip's path and the robot.
    Path3d,
    /// Joint torques taken by the tip contact (`[constraint]`), the seed's Fig. 14.
    ConstraintTorques,
    /// Radial bearing force of every joint along the motion, with its limit.
    JointLoads,
}
