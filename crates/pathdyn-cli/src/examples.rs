//! The built-in examples: the files of the repository's `examples/` folder,
//! carried in the binary.

use crate::output::write_atomic;
use anyhow::{bail, Result};
use std::path::{Path, PathBuf};

/// The UR5 URDF of the repository's `robots/` folder, which the UR5 example
/// refers to.
pub const UR5_URDF: &str = include_str!("../../../robots/ur5.urdf");

/// The file name the UR5 example's problem refers to.
pub const UR5_URDF_NAME: &str = "ur5.urdf";

/// One example: a problem file and its data files.
#[derive(Clone, Copy, Debug)]
pub struct Example {
    /// Name on the command line.
    pub name: &'static str,
    /// One line for the listing.
    pub summary: &'static str,
    /// The problem file's text (written as `problem.toml`).
    pub problem: &'static str,
    /// Data files: name and text.
    pub data: &'static [(&'static str, &'static str)],
    /// Needs the UR5 URDF next to it.
    pub needs_ur5: bool,
}

macro_rules! problem {
    ($dir:literal) => {
        include_str!(concat!("../../../examples/", $dir, "/problem.toml"))
    };
}

/// All built-in examples.
pub const EXAMPLES: &[Example] = &[
    Example {
        name: "fig09-vertical-circle",
        summary: "seed Fig. 9: the default arm tracks a circle in a vertical plane",
        problem: problem!("fig09-vertical-circle"),
        data: &[],
        needs_ur5: false,
    },
    Example {
        name: "fig10-horizontal-circle",
        summary: "seed Fig. 10: a horizontal circle and its mobility space",
        problem: problem!("fig10-horizontal-circle"),
        data: &[],
        needs_ur5: false,
    },
    Example {
        name: "fig11-extremals",
        summary: "seed Fig. 11: extremals and interior switching points on a horizontal circle",
        problem: problem!("fig11-extremals"),
        data: &[],
        needs_ur5: false,
    },
    Example {
        name: "fig12-spiral",
        summary: "seed Fig. 12: a polishing spiral at constant height (one revolution)",
        problem: problem!("fig12-spiral"),
        data: &[],
        needs_ur5: false,
    },
    Example {
        name: "fig13-six-spirals",
        summary: "seed Fig. 13: the polishing spiral with six revolutions",
        problem: problem!("fig13-six-spirals"),
        data: &[],
        needs_ur5: false,
    },
    Example {
        name: "fig14-constraint-z",
        summary: "seed Fig. 14: a spiral in the plane z = const (constraint forces of that plane)",
        problem: problem!("fig14-constraint-z"),
        data: &[],
        needs_ur5: false,
    },
    Example {
        name: "ur5-joint-waypoints",
        summary: "a six-axis UR5 (URDF) through joint-space waypoints, URDF torque and speed limits",
        problem: problem!("ur5-joint-waypoints"),
        data: &[("path.csv", include_str!("../../../examples/ur5-joint-waypoints/path.csv"))],
        needs_ur5: true,
    },
    Example {
        name: "infeasible",
        summary: "a circle with torque limits far too small: `solve` exits with status 3",
        problem: problem!("infeasible"),
        data: &[],
        needs_ur5: false,
    },
];

/// The example called `name`.
pub fn find(name: &str) -> Result<&'static Example> {
    match EXAMPLES.iter().find(|e| e.name == name) {
        Some(e) => Ok(e),
        None => {
            let names: Vec<_> = EXAMPLES.iter().map(|e| e.name).collect();
            bail!("unknown example `{name}`; the examples are: {}", names.join(", "))
        }
    }
}

/// What [`write_example`] wrote.
#[derive(Debug)]
pub struct Written {
    /// The problem file.
    pub problem: PathBuf,
    /// All files written, the problem first.
    pub files: Vec<PathBuf>,
}

/// Write the example's files into `dir` (created if needed). Existing files
/// are only replaced with `force`.
pub fn write_example(example: &Example, dir: &Path, force: bool) -> Result<Written> {
    std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("cannot create folder {}: {e}", dir.display()))?;
    let mut files: Vec<(PathBuf, &str)> = vec![(dir.join("problem.toml"), example.problem)];
    for (name, text) in example.data {
        files.push((dir.join(name), text));
    }
    if example.needs_ur5 {
        files.push((dir.join(UR5_URDF_NAME), UR5_URDF));
    }
    if !force {
        if let Some((p, _)) = files.iter().find(|(p, _)| p.exists()) {
            bail!("{} exists already; use --force to replace the example's files", p.display());
        }
    }
    for (p, text) in &files {
        write_atomic(p, text.as_bytes())?;
    }
    Ok(Written { problem: files[0].0.clone(), files: files.into_iter().map(|(p, _)| p).collect() })
}
