//! Writing results: the JSON formats of the spec as serde structs, the CSV of
//! a result, an ASCII PLY mesh, and atomic file replacement.
//!
//! Atomicity: every file is written to a temporary file in the target's own
//! folder, flushed and fsynced, then renamed over the target. On any error the
//! temporary file is removed. So a reader sees either the old file or the
//! complete new one; when a run fails (invalid problem, infeasible path, I/O
//! error), an output file from an earlier run is left untouched — the exit
//! status, not the presence of the file, tells whether this run succeeded.

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A switching point of the time-optimal profile.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwitchPointJson {
    /// Where.
    pub s: f64,
    /// `zero-inertia`, `tangent` or `discontinuity`.
    pub kind: String,
}

/// Wall times in milliseconds: `total` and one entry per stage.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    /// From the parsed problem to the solution.
    pub total: f64,
    /// Per stage, by name.
    #[serde(flatten)]
    pub stages: BTreeMap<String, f64>,
}

/// The result of `pathdyn solve` (spec: Result).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ResultJson {
    /// Seconds.
    pub duration: f64,
    /// Path coordinate per grid point.
    pub s: Vec<f64>,
    /// Path speed.
    pub sd: Vec<f64>,
    /// Path acceleration.
    pub sdd: Vec<f64>,
    /// Time.
    pub t: Vec<f64>,
    /// Joint positions [N][n].
    pub q: Vec<Vec<f64>>,
    /// Joint speeds [N][n].
    pub qd: Vec<Vec<f64>>,
    /// Joint accelerations [N][n].
    pub qdd: Vec<Vec<f64>>,
    /// Driving torques [N][n].
    pub torque: Vec<Vec<f64>>,
    /// Maximum path speed per grid point; null where no limit bounds it.
    pub mvc: Vec<Option<f64>>,
    /// Switching points.
    pub switch_points: Vec<SwitchPointJson>,
    /// Per grid point, the limit that is active (the row the motion rides
    /// on), or null where none is (a boundary arc of a speed limit, x = 0).
    #[serde(default)]
    pub active: Vec<Option<EdgeJson>>,
    /// The field of extremals in the (s, sd^2) plane (the seed's Fig. 11;
    /// `extremals` method only).
    #[serde(default)]
    pub extremals: Vec<ExtremalJson>,
    /// With a `[constraint]`: the joint torques the tip contact takes along
    /// the motion, `f^c = beta sd^2 + gamma` (eq. 12) [N][n].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub constraint_torque: Vec<Vec<f64>>,
    /// With a `[constraint]`: the force the contact exerts on the tip along
    /// each of its directions, N [N][k].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub constraint_force: Vec<Vec<f64>>,
    /// The reaction wrench every joint transmits at every grid point
    /// [N][n][6]: the force (x, y, z) the parent body exerts on body j and the
    /// moment (x, y, z) about the origin of body j's frame, both in body j's
    /// frame (the driven component is the torque or force along the axis).
    #[serde(default)]
    pub reactions: Vec<Vec<[f64; 6]>>,
    /// Present when the requested solver found no way but the other solver
    /// found a profile that passes the check against every limit: which
    /// solver failed, where, and that the other one's profile is reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver_note: Option<String>,
    /// With `--simulate`: the forward simulation of the computed torques.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simulation: Option<SimulationJson>,
    /// Wall times.
    pub timings_ms: Timings,
}

/// What the forward simulation of the computed torques found.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SimulationJson {
    /// Largest distance of the simulated tip from where the motion puts it, m.
    pub max_tip_deviation: f64,
    /// When the simulated robot arrives at the end (predicted duration plus
    /// its lag), s; null if it does not settle there.
    pub arrival_time: Option<f64>,
    /// The predicted duration, s.
    pub predicted_duration: f64,
    /// Integration step, s, and feedback gains (1/s^2, 1/s).
    pub dt: f64,
    /// Proportional gain.
    pub kp: f64,
    /// Derivative gain.
    pub kd: f64,
}

/// One integrated extremal: a max-acceleration curve (integrated forward) or
/// a min-acceleration curve (backward), as a polyline in (s, sd^2).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ExtremalJson {
    /// `max` or `min`.
    pub kind: String,
    /// Path coordinate.
    pub s: Vec<f64>,
    /// sd^2 along it.
    pub sd2: Vec<f64>,
}

/// The projected dynamics (spec: Coefficients), `tau = a sdd + b sd^2 + c`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CoefficientsJson {
    /// Path coordinate.
    pub s: Vec<f64>,
    /// q(s) [N][n]
    pub q: Vec<Vec<f64>>,
    /// q'(s)
    pub dq: Vec<Vec<f64>>,
    /// q''(s)
    pub ddq: Vec<Vec<f64>>,
    /// a(s)
    pub a: Vec<Vec<f64>>,
    /// b(s)
    pub b: Vec<Vec<f64>>,
    /// c(s)
    pub c: Vec<Vec<f64>>,
}

/// One edge of a polygon: which limit of which joint bounds it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EdgeJson {
    /// Joint index, or null for a limit of no single joint.
    pub joint: Option<usize>,
    /// `torque_max`, `torque_min`, `velocity`, ...
    pub limit: String,
}

/// The polygon at one grid point, in the (u, x) = ((sd^2)', sd^2) plane.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PolygonJson {
    /// Counter-clockwise vertices [u, x].
    pub vertices: Vec<[f64; 2]>,
    /// Edge k joins vertex k and k+1 (cyclic).
    pub edges: Vec<EdgeJson>,
    /// Present (true) only when no limit bounds the polygon in u.
    #[serde(default, skip_serializing_if = "is_false")]
    pub unbounded: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// The mobility space (spec: Mobility space).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SpaceJson {
    /// Path coordinate.
    pub s: Vec<f64>,
    /// Largest sd^2 with a non-empty polygon; null where no limit bounds it.
    pub x_max: Vec<Option<f64>>,
    /// One polygon per grid point.
    pub polygons: Vec<PolygonJson>,
    /// The ruled surfaces (§3.3) formed by each limit line along s.
    #[serde(default)]
    pub surfaces: Vec<SurfaceJson>,
}

/// The ruled surface traced along s by one limit row's lines (the seed's
/// §3.3): its slope angle `gamma = -atan(B/A)` (the sign of eqs. 18-20) and
/// the derivatives along s, from which the fundamental forms follow for any
/// u along the line: `E = 1, F = 0, G = 1 + (u gamma')^2`,
/// `N = -u gamma'' / sqrt(1 + (u gamma')^2)`. Null where `alpha = 0`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SurfaceJson {
    /// Joint, or null.
    pub joint: Option<usize>,
    /// The limit (`torque`, `acceleration`, ...), both sides of its strip.
    pub limit: String,
    /// gamma(s_i), rad.
    pub gamma: Vec<Option<f64>>,
    /// gamma'(s_i), rad per unit of s.
    pub gamma_d: Vec<Option<f64>>,
    /// gamma''(s_i).
    pub gamma_dd: Vec<Option<f64>>,
}

/// One stretch of a checked profile outside the space.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ViolationJson {
    /// First grid point of the stretch.
    pub s: f64,
    /// Joint, or null.
    pub joint: Option<usize>,
    /// Limit name.
    pub limit: String,
    /// By how much the limit is exceeded there.
    pub excess: f64,
}

/// The result of `pathdyn check` (spec: Check).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CheckJson {
    /// Whether the profile stays inside the mobility space.
    pub feasible: bool,
    /// Where it leaves it.
    pub violations: Vec<ViolationJson>,
    /// Torques along the profile [N][n].
    pub torque: Vec<Vec<f64>>,
    /// Joint reaction wrenches along the profile [N][n][6] (as in a result).
    #[serde(default)]
    pub reactions: Vec<Vec<[f64; 6]>>,
}

/// Pretty JSON of any of the result structs, with a final newline. Fails
/// (instead of writing `null`) on a non-finite number, which no result may
/// contain.
pub fn to_json<T: Serialize>(value: &T) -> Result<Vec<u8>> {
    let v = serde_json::to_value(value).context("serialising the result")?;
    if let Some(path) = first_null(&v, String::new()) {
        bail!("internal error: the result has a non-finite number at {path}");
    }
    let mut out = serde_json::to_vec_pretty(&v).context("serialising the result")?;
    out.push(b'\n');
    Ok(out)
}

/// Fields whose value, or whose array items, may be null by the format:
/// `joint` (a limit of no single joint), `active` (no limit active), and the
/// curves that are unbounded where no limit binds (`mvc`, `x_max`) or
/// undefined where a row's alpha is zero (`gamma`, `gamma_d`, `gamma_dd`).
const NULLABLE: [&str; 8] = ["joint", "active", "mvc", "x_max", "gamma", "gamma_d", "gamma_dd", "arrival_time"];

/// Where serde_json put a `null` for a non-finite f64 (outside [`NULLABLE`]
/// fields).
fn first_null(v: &serde_json::Value, at: String) -> Option<String> {
    first_null_in(v, at, false)
}

fn first_null_in(v: &serde_json::Value, at: String, nullable: bool) -> Option<String> {
    match v {
        serde_json::Value::Null if nullable => None,
        serde_json::Value::Null => Some(at),
        serde_json::Value::Array(items) => {
            items.iter().enumerate().find_map(|(i, x)| first_null_in(x, format!("{at}[{i}]"), nullable))
        }
        serde_json::Value::Object(map) => map.iter().find_map(|(k, x)| {
            let nullable = NULLABLE.contains(&k.as_str());
            let at = if at.is_empty() { k.clone() } else { format!("{at}.{k}") };
            match x {
                // Items of a nullable array may be null; their own fields
                // are checked as usual.
                serde_json::Value::Array(items) if nullable => items.iter().enumerate().find_map(|(i, y)| {
                    if y.is_null() {
                        None
                    } else {
                        first_null_in(y, format!("{at}[{i}]"), false)
                    }
                }),
                _ => first_null_in(x, at, nullable),
            }
        }),
        _ => None,
    }
}

/// The result as CSV: one row per grid point, columns
/// `s,t,sd,sdd,q_0..,qd_0..,qdd_0..,torque_0..`.
pub fn result_csv(r: &ResultJson) -> Result<Vec<u8>> {
    let n_points = r.s.len();
    let n = r.q.first().map_or(0, Vec::len);
    for (name, len) in [("t", r.t.len()), ("sd", r.sd.len()), ("sdd", r.sdd.len())] {
        if len != n_points {
            bail!("internal error: result column {name} has {len} rows, s has {n_points}");
        }
    }
    for (name, m) in [("q", &r.q), ("qd", &r.qd), ("qdd", &r.qdd), ("torque", &r.torque)] {
        if m.len() != n_points || m.iter().any(|row| row.len() != n) {
            bail!("internal error: result matrix {name} is not {n_points} x {n}");
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = ["s", "t", "sd", "sdd"].iter().map(|s| s.to_string()).collect();
    for name in ["q", "qd", "qdd", "torque"] {
        header.extend((0..n).map(|i| format!("{name}_{i}")));
    }
    w.write_record(&header)?;
    let mut row: Vec<String> = Vec::with_capacity(header.len());
    for k in 0..n_points {
        row.clear();
        row.extend([r.s[k], r.t[k], r.sd[k], r.sdd[k]].iter().map(|v| v.to_string()));
        for m in [&r.q, &r.qd, &r.qdd, &r.torque] {
            row.extend(m[k].iter().map(|v| v.to_string()));
        }
        w.write_record(&row)?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("writing CSV: {e}"))
}

/// An ASCII PLY triangle mesh.
pub fn ply(vertices: &[[f64; 3]], triangles: &[[u32; 3]]) -> Result<Vec<u8>> {
    if let Some(i) = vertices.iter().position(|v| v.iter().any(|c| !c.is_finite())) {
        bail!("internal error: mesh vertex {i} is not finite");
    }
    let nv = vertices.len();
    if let Some(t) = triangles.iter().position(|t| t.iter().any(|&i| i as usize >= nv)) {
        bail!("internal error: mesh triangle {t} refers to a vertex beyond the {nv} vertices");
    }
    let mut out = Vec::with_capacity(64 + 40 * nv + 20 * triangles.len());
    write!(
        out,
        "ply\nformat ascii 1.0\ncomment written by pathdyn\nelement vertex {nv}\nproperty double x\n\
         property double y\nproperty double z\nelement face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        triangles.len()
    )?;
    for v in vertices {
        writeln!(out, "{} {} {}", v[0], v[1], v[2])?;
    }
    for t in triangles {
        writeln!(out, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    Ok(out)
}

/// Makes temporary names unique within this process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Removes the temporary file unless disarmed.
struct TempGuard(Option<PathBuf>);

impl Drop for TempGuard {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = fs::remove_file(p);
        }
    }
}

/// Check before any work that `target` can be written: its folder exists and
/// it is not a folder itself.
pub fn check_writable(target: &Path) -> Result<()> {
    let dir = parent_dir(target);
    if !dir.is_dir() {
        bail!("cannot write {}: folder {} does not exist", target.display(), dir.display());
    }
    if target.is_dir() {
        bail!("cannot write {}: it is a folder", target.display());
    }
    Ok(())
}

/// The path a file name stands for, resolved through its folder (the file
/// itself need not exist); `None` when the folder does not exist.
fn resolved(p: &Path) -> Option<PathBuf> {
    let dir = fs::canonicalize(parent_dir(p)).ok()?;
    Some(dir.join(p.file_name()?))
}

/// Check that no output overwrites an input or another output (`-o
/// problem.toml`, or `-o r.json --csv r.json`).
pub fn check_distinct(inputs: &[&Path], outputs: &[&Path]) -> Result<()> {
    let ins: Vec<PathBuf> = inputs.iter().filter_map(|p| resolved(p)).collect();
    let mut seen: Vec<PathBuf> = Vec::new();
    for o in outputs {
        let Some(r) = resolved(o) else { continue };
        if ins.contains(&r) {
            bail!("refusing to write {}: it is an input of this run", o.display());
        }
        if seen.contains(&r) {
            bail!("{} is given as two different outputs", o.display());
        }
        seen.push(r);
    }
    Ok(())
}

fn parent_dir(target: &Path) -> PathBuf {
    match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Replace `target` by `bytes` atomically (temporary file in the same
/// folder, fsync, rename). On error nothing is left behind and an existing
/// `target` is unchanged.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> Result<()> {
    check_writable(target)?;
    let dir = parent_dir(target);
    let name = target.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.{}.{}.tmp", std::process::id(), COUNTER.fetch_add(1, Ordering::Relaxed)));
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .with_context(|| format!("cannot create {}", tmp.display()))?;
    let mut guard = TempGuard(Some(tmp.clone()));
    let mut w = BufWriter::new(file);
    w.write_all(bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    let file: File = w.into_inner().map_err(|e| anyhow::anyhow!("cannot write {}: {}", tmp.display(), e.error()))?;
    file.sync_all().with_context(|| format!("cannot sync {}", tmp.display()))?;
    drop(file);
    fs::rename(&tmp, target).with_context(|| format!("cannot rename {} to {}", tmp.display(), target.display()))?;
    guard.0 = None;
    // Make the rename itself durable where the platform allows it.
    if let Ok(d) = File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Like [`write_atomic`] for a writer that needs a path (a plotting
/// backend): `render` writes a temporary file in the target's folder with
/// the target's extension, which is then renamed over the target; on error it
/// is removed.
pub fn render_atomic(target: &Path, render: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    check_writable(target)?;
    let dir = parent_dir(target);
    let name = target.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let ext = target.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.{}.tmp.{ext}", std::process::id(), COUNTER.fetch_add(1, Ordering::Relaxed)));
    let mut guard = TempGuard(Some(tmp.clone()));
    render(&tmp)?;
    File::open(&tmp).and_then(|f| f.sync_all()).with_context(|| format!("cannot sync {}", tmp.display()))?;
    fs::rename(&tmp, target).with_context(|| format!("cannot rename {} to {}", tmp.display(), target.display()))?;
    guard.0 = None;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp_files() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("r.json");
        write_atomic(&target, b"one").unwrap();
        write_atomic(&target, b"two").unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"two");
        let names: Vec<_> = fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }

    #[test]
    fn outputs_may_not_overwrite_inputs_or_each_other() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("p.toml");
        fs::write(&input, "x").unwrap();
        let same = dir.path().join(".").join("p.toml");
        assert!(check_distinct(&[&input], &[&same]).is_err());
        let r = dir.path().join("r.json");
        assert!(check_distinct(&[&input], &[&r, &r]).is_err());
        assert!(check_distinct(&[&input], &[&r, &dir.path().join("r.csv")]).is_ok());
    }

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("missing").join("r.json");
        assert!(write_atomic(&target, b"x").is_err());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn json_field_names_follow_the_spec() {
        let p = PolygonJson {
            vertices: vec![[0.0, 0.0]],
            edges: vec![EdgeJson { joint: None, limit: "x_min".into() }],
            unbounded: false,
        };
        let v: serde_json::Value = serde_json::from_slice(&to_json(&p).unwrap()).unwrap();
        assert!(v.get("unbounded").is_none());
        assert!(v["edges"][0]["joint"].is_null());
        let mut t = Timings { total: 1.5, ..Default::default() };
        t.stages.insert("ik".into(), 0.5);
        let v: serde_json::Value = serde_json::from_slice(&to_json(&t).unwrap()).unwrap();
        assert_eq!(v, serde_json::json!({"total": 1.5, "ik": 0.5}));
        let r = ResultJson { duration: f64::NAN, ..Default::default() };
        assert!(to_json(&r).unwrap_err().to_string().contains("duration"));
    }

    #[test]
    fn csv_has_one_row_per_point_and_indexed_columns() {
        let r = ResultJson {
            s: vec![0.0, 1.0],
            t: vec![0.0, 2.0],
            sd: vec![0.0, 1.0],
            sdd: vec![0.5, 0.5],
            q: vec![vec![1.0, 2.0]; 2],
            qd: vec![vec![0.0, 0.0]; 2],
            qdd: vec![vec![0.0, 0.0]; 2],
            torque: vec![vec![3.0, 4.0]; 2],
            ..Default::default()
        };
        let text = String::from_utf8(result_csv(&r).unwrap()).unwrap();
        let lines: Vec<_> = text.lines().collect();
        assert_eq!(lines[0], "s,t,sd,sdd,q_0,q_1,qd_0,qd_1,qdd_0,qdd_1,torque_0,torque_1");
        assert_eq!(lines[2], "1,2,1,0.5,1,2,0,0,0,0,3,4");
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn ply_counts_and_rejects_bad_indices() {
        let text =
            String::from_utf8(ply(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]]).unwrap()).unwrap();
        assert!(text.contains("element vertex 3\n") && text.contains("element face 1\n"));
        assert!(text.ends_with("3 0 1 2\n"));
        assert!(ply(&[[0.0; 3]], &[[0, 1, 2]]).is_err());
    }
}
