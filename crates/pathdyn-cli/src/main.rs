//! The `pathdyn` command: problem files in, time-optimal motions, mobility
//! spaces and checks out. `pathdyn --help` explains the use.
//!
//! Exit status: 0 done; 2 invalid problem (`ProblemError`); 3
//! infeasible (`InfeasibleError`); 1 any other error; 101 an
//! internal error (a panic, which is a bug).

use anyhow::{Context, Result};
use clap::Parser;
use pathdyn_cli::cli::{Cli, Command};
use pathdyn_cli::output::{self, check_distinct, check_writable, to_json, write_atomic};
use pathdyn_cli::problem::{PathSpec, Problem, ProblemError, RobotSource, TorqueLimits};
use pathdyn_cli::{examples, pipeline, tables};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Exit status of a panic.
const EXIT_INTERNAL: i32 = 101;

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        eprintln!("error: internal error (a bug in pathdyn, please report it with the problem file): {info}");
        std::process::exit(EXIT_INTERNAL);
    }));
    let cli = Cli::parse();
    let outcome = run(cli.command);
    pathdyn_cli::progress::finish();
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(pathdyn_cli::exit_status(&e))
        }
    }
}

fn run(command: Command) -> Result<()> {
    match command {
        Command::Solve { problem, output, csv, plots, simulate } => {
            let p = Problem::load(&problem)?;
            let mut outs = vec![output.as_path()];
            outs.extend(csv.as_deref());
            check_distinct(&inputs(&p), &outs)?;
            solve(&p, &output, csv.as_deref(), plots.as_deref(), simulate)
        }
        Command::Coefficients { problem, output } => {
            let p = Problem::load(&problem)?;
            check_distinct(&inputs(&p), &[&output])?;
            check_writable(&output)?;
            let c = pipeline::coefficients(&p)?;
            write_atomic(&output, &to_json(&c)?)?;
            eprintln!("wrote {}", output.display());
            Ok(())
        }
        Command::Space { problem, output, mesh } => {
            let p = Problem::load(&problem)?;
            let mut outs = vec![output.as_path()];
            outs.extend(mesh.as_deref());
            check_distinct(&inputs(&p), &outs)?;
            check_writable(&output)?;
            if let Some(m) = &mesh {
                check_writable(m)?;
            }
            let (space, m) = pipeline::space(&p, mesh.is_some())?;
            let json = to_json(&space)?;
            let ply = match (&mesh, m) {
                (Some(_), Some(m)) => Some(output::ply(&m.vertices, &m.triangles)?),
                (Some(_), None) => anyhow::bail!("internal error: no mesh was computed"),
                _ => None,
            };
            write_atomic(&output, &json)?;
            eprintln!("wrote {}", output.display());
            if let (Some(path), Some(bytes)) = (mesh, ply) {
                write_atomic(&path, &bytes)?;
                eprintln!("wrote {}", path.display());
            }
            Ok(())
        }
        Command::Check { problem, profile, output } => {
            let p = Problem::load(&problem)?;
            let prof = tables::read_profile(&profile).map_err(|e| ProblemError {
                file: profile.clone(),
                line: e.line.map(|l| l as usize),
                field: "--profile".into(),
                reason: e.to_string(),
            })?;
            let mut ins = inputs(&p);
            ins.push(&profile);
            check_distinct(&ins, &[&output])?;
            check_writable(&output)?;
            let c = pipeline::check(&p, &prof)?;
            write_atomic(&output, &to_json(&c)?)?;
            eprintln!("wrote {}: {}", output.display(), if c.feasible { "feasible" } else { "not feasible" });
            Ok(())
        }
        Command::Plot { kind, input, output } => {
            check_writable(&output)?;
            if input.extension().is_some_and(|e| e == "toml") {
                let p = Problem::load(&input)?;
                pipeline::plot(kind, pipeline::PlotInput::Problem(&p), &output)?
            } else {
                let text = std::fs::read(&input).with_context(|| format!("cannot read result {}", input.display()))?;
                let r: output::ResultJson = serde_json::from_slice(&text).with_context(|| {
                    format!("{} is neither a problem file (.toml) nor a result of `pathdyn solve`", input.display())
                })?;
                pipeline::plot(kind, pipeline::PlotInput::Result(&r), &output)?
            }
            eprintln!("wrote {}", output.display());
            Ok(())
        }
        Command::Examples { name: None, .. } => {
            let width = examples::EXAMPLES.iter().map(|e| e.name.len()).max().unwrap_or(0);
            for e in examples::EXAMPLES {
                println!("{:width$}  {}", e.name, e.summary);
            }
            println!("\nWrite one into a folder: pathdyn examples NAME --out DIR");
            Ok(())
        }
        Command::Examples { name: Some(name), out, force } => {
            let e = examples::find(&name)?;
            let Some(dir) = out else {
                println!("{}", e.problem);
                return Ok(());
            };
            let w = examples::write_example(e, &dir, force)?;
            for f in &w.files {
                println!("wrote {}", f.display());
            }
            println!("run it: pathdyn solve {} -o {}", w.problem.display(), dir.join("result.json").display());
            Ok(())
        }
        Command::Demo { out } => demo(&out),
        Command::Validate { problem } => {
            let p = Problem::load(&problem)?;
            println!("{}", summary(&p));
            Ok(())
        }
    }
}

/// The files a problem reads: itself, its URDF, its CSV.
fn inputs(p: &Problem) -> Vec<&Path> {
    let mut v = vec![p.file.as_path()];
    if let RobotSource::Urdf { file, .. } = &p.robot {
        v.push(file);
    }
    match &p.path {
        PathSpec::JointWaypoints { file, .. } | PathSpec::Points { file, .. } => v.push(file),
        _ => {}
    }
    v
}

/// Solve and write the result, its CSV and plots; all outputs are checked
/// writable before the work and rendered before the first is written.
fn solve(p: &Problem, output: &Path, csv: Option<&Path>, plots: Option<&Path>, simulate: bool) -> Result<()> {
    check_writable(output)?;
    if let Some(c) = csv {
        check_writable(c)?;
    }
    if let Some(d) = plots {
        if d.exists() && !d.is_dir() {
            anyhow::bail!("cannot write plots into {}: it is not a folder", d.display());
        }
    }
    let sol = pipeline::solution(p)?;
    let mut result = pipeline::result_json(&sol, sol.projected.timings.total());
    if simulate {
        result.simulation = Some(pipeline::simulation(&sol)?);
    }
    let json = to_json(&result)?;
    let csv_bytes = csv.map(|_| output::result_csv(&result)).transpose()?;
    write_atomic(output, &json)?;
    eprintln!("wrote {} (duration {} s)", output.display(), result.duration);
    if let (Some(c), Some(bytes)) = (csv, csv_bytes) {
        write_atomic(c, &bytes)?;
        eprintln!("wrote {}", c.display());
    }
    if let Some(dir) = plots {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create folder {}", dir.display()))?;
        for f in pipeline::standard_plots(p, &sol, dir)? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

/// The example the demo runs.
const DEMO_EXAMPLE: &str = "fig11-extremals";

fn demo(out: &Path) -> Result<()> {
    let e = examples::find(DEMO_EXAMPLE)?;
    let w = examples::write_example(e, out, true)?;
    eprintln!("pathdyn demo: example {} ({}) in {}", e.name, e.summary, out.display());
    let p = Problem::load(&w.problem)?;
    solve(&p, &out.join("result.json"), Some(&out.join("result.csv")), Some(&out.join("plots")), true)?;
    let (space, _) = pipeline::space(&p, false)?;
    let space_file: PathBuf = out.join("space.json");
    write_atomic(&space_file, &to_json(&space)?)?;
    eprintln!("wrote {}", space_file.display());
    Ok(())
}

/// A few lines on a checked problem.
fn summary(p: &Problem) -> String {
    let robot = match &p.robot {
        RobotSource::VerticalArm { arm, .. } => {
            format!("built-in vertical-arm with {} links ({} joints)", arm.links.len(), arm.links.len() + 1)
        }
        RobotSource::Urdf { file, .. } => {
            format!("URDF {} (joint count checked when the URDF is loaded)", file.display())
        }
    };
    let path = match &p.path {
        PathSpec::JointWaypoints { file, table } => {
            format!("joint-waypoints from {} ({} rows, {} joints)", file.display(), table.s.len(), table.dof())
        }
        PathSpec::Points { file, points, .. } => format!("points from {} ({} points)", file.display(), points.len()),
        other => other.type_name().to_string(),
    };
    let l = &p.limits;
    let mut limits = Vec::new();
    match &l.torque {
        Some(TorqueLimits::Symmetric(_)) => limits.push("torque"),
        Some(TorqueLimits::Range { .. }) => limits.push("torque_min/torque_max"),
        None => {}
    }
    if l.velocity.is_some() {
        limits.push("velocity");
    }
    if l.acceleration.is_some() {
        limits.push("acceleration");
    }
    if l.tool_speed.is_some() {
        limits.push("tool_speed");
    }
    if l.friction_from_urdf {
        limits.push("friction");
    }
    format!(
        "{}: valid\n  robot: {robot}\n  path: {path}\n  limits: {}\n  grid: {} points\n  boundary: sd = {} at the \
         start, {} at the end\n  solver: {:?}",
        p.file.display(),
        limits.join(", "),
        p.grid_points,
        p.boundary.start_speed,
        p.boundary.end_speed,
        p.method
    )
}
