//! Side-by-side timing of pathdyn and copp's TOPP2-RA on the Panda problems
//! of issue 8, and pathdyn's scaling in N. See bench/compare/README.md.
//!
//! Subcommands (all print a table and write JSON under `--out`):
//! - `run`: problems `va` (velocity + acceleration), `tva` (torque +
//!   velocity + acceleration) and `tva60` (torque limits at 60 % of the
//!   URDF's, so that they bind) at N = 100, 1000, 10 000: writes the grid
//!   samples `panda_N<N>.csv` that the Python tools read, times pathdyn
//!   and copp (median of `--reps` runs), writes `rust.json`;
//! - `scale`: pathdyn's whole `tva` pipeline at N = 100 .. 10^6: median
//!   time and peak heap (counting allocator), writes `scale.json`;
//! - `once N [REPS]`: `tva` pipelines at N (for `/usr/bin/time -v`, `perf`).
//!
//! `--clock cpu` (default: this thread's CPU time) or `--clock wall`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::RefCell;
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Timestamps on the clock chosen with `--clock`: `cpu` (default) is this
/// thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`), which time slices given to
/// other processes on a shared machine do not inflate; `wall` is
/// `CLOCK_MONOTONIC`. Same interface as `std::time::Instant`.
mod clock {
    use std::sync::atomic::{AtomicBool, Ordering};

    static WALL: AtomicBool = AtomicBool::new(false);

    /// Use wall time instead of thread CPU time.
    pub fn use_wall(wall: bool) {
        WALL.store(wall, Ordering::Relaxed);
    }

    /// The clock's name, for the tables.
    pub fn name() -> &'static str {
        if WALL.load(Ordering::Relaxed) {
            "wall"
        } else {
            "thread CPU"
        }
    }

    #[derive(Clone, Copy)]
    pub struct Instant(f64);

    pub struct Secs(f64);

    impl Secs {
        pub fn as_secs_f64(&self) -> f64 {
            self.0
        }
    }

    impl Instant {
        pub fn now() -> Self {
            let id = if WALL.load(Ordering::Relaxed) { libc::CLOCK_MONOTONIC } else { libc::CLOCK_THREAD_CPUTIME_ID };
            let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
            // SAFETY: a valid clock id and a valid pointer to a timespec.
            unsafe { libc::clock_gettime(id, &mut ts) };
            Instant(ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9)
        }

        pub fn elapsed(&self) -> Secs {
            Secs(Instant::now().0 - self.0)
        }
    }

    impl std::ops::Sub for Instant {
        type Output = Secs;
        fn sub(self, rhs: Instant) -> Secs {
            Secs(self.0 - rhs.0)
        }
    }
}
use clock::Instant;

use copp::robot::{Robot, RobotBasic, RobotTorque};
use copp::solver::topp2_ra::{s_to_t_topp2, topp2_ra, ReachSet2OptionsBuilder, Topp2ProblemBuilder};
use nalgebra::DMatrixView;
use pathdyn_core::path::{JointPath, JointSamples};
use pathdyn_core::projection::coefficients;
use pathdyn_core::robot::dynamics::{rnea, Workspace};
use pathdyn_core::robot::urdf::load_chain;
use pathdyn_core::robot::Chain;
use pathdyn_core::solve::reachability;
use pathdyn_core::space::rows::RowPlan;

// ---------------------------------------------------------------------------
// Peak heap: a counting allocator around the system one.

struct Counting;
static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            let now = CURRENT.fetch_add(l.size(), Ordering::Relaxed) + l.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) };
        CURRENT.fetch_sub(l.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        let q = unsafe { System.realloc(p, l, new) };
        if !q.is_null() {
            if new >= l.size() {
                let now = CURRENT.fetch_add(new - l.size(), Ordering::Relaxed) + (new - l.size());
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                CURRENT.fetch_sub(l.size() - new, Ordering::Relaxed);
            }
        }
        q
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Heap bytes in use above what was live when `f` started, at its peak.
fn peak_heap<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = CURRENT.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let out = f();
    (out, PEAK.load(Ordering::Relaxed) - base)
}

// ---------------------------------------------------------------------------
// The problem: Panda, joint waypoints, limits from the URDF.

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Panda {
    chain: Chain,
    /// The parsed waypoints (s, q rows), as a problem file's CSV gives them.
    s: Vec<f64>,
    q: Vec<Vec<f64>>,
    tau: Vec<f64>,
    vel: Vec<f64>,
    acc: Vec<f64>,
}

fn panda() -> Panda {
    let chain = load_chain(&root().join("robots/panda.urdf"), Some("panda_link0"), Some("panda_hand_tcp"))
        .expect("robots/panda.urdf loads");
    let text = std::fs::read_to_string(root().join("bench/compare/data/panda_waypoints.csv")).expect("waypoints");
    let (mut s, mut q) = (Vec::new(), Vec::new());
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split(',').map(|x| x.trim().parse().expect("number")).collect();
        s.push(v[0]);
        q.push(v[1..].to_vec());
    }
    let lim = |f: fn(&pathdyn_core::robot::JointLimits) -> f64| chain.joints.iter().map(|j| f(&j.limits)).collect();
    let (tau, vel, acc) = (lim(|l| l.effort), lim(|l| l.velocity), lim(|l| l.acceleration));
    Panda { chain, s, q, tau, vel, acc }
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    /// Velocity + acceleration.
    Va,
    /// Torque + velocity + acceleration.
    Tva,
    /// As `Tva` with the torque limits at [`TIGHT_TORQUE`] of the URDF's, so
    /// that they bind (the URDF's never do on this path): a check that every
    /// tool's inverse dynamics agree, and the timing with active torque rows.
    Tva60,
}

/// The fraction of the URDF efforts that `Tva60` allows.
const TIGHT_TORQUE: f64 = 0.6;

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Va => "va",
            Kind::Tva => "tva",
            Kind::Tva60 => "tva60",
        }
    }

    /// The symmetric torque limits, if any.
    fn torque(self, p: &Panda) -> Option<Vec<f64>> {
        match self {
            Kind::Va => None,
            Kind::Tva => Some(p.tau.clone()),
            Kind::Tva60 => Some(p.tau.iter().map(|t| t * TIGHT_TORQUE).collect()),
        }
    }
}

fn neg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| -x).collect()
}

/// pathdyn, everything from the parsed waypoints to the duration; stage
/// times (ms) into `t` when given.
fn pathdyn_pipeline(p: &Panda, kind: Kind, n: usize, t: Option<&mut [f64; 5]>) -> f64 {
    let t0 = Instant::now();
    let jp = JointPath::new(&p.s, &p.q).expect("waypoints");
    let joints = jp.sample(n).expect("points");
    let t1 = Instant::now();
    // All rows of a kind list in one pass (RowPlan), as the library's
    // pipeline::constraint_set builds them.
    let (vmin, amin) = (neg(&p.vel), neg(&p.acc));
    let (t2, cs) = match kind.torque(p) {
        Some(tau) => {
            let co = coefficients(&p.chain, joints);
            let t2 = Instant::now();
            let tmin = neg(&tau);
            let mut plan = RowPlan::new(co.points());
            plan.torque(&co.a, &co.b, &co.c, &tmin, &tau, None, None).expect("rows");
            plan.velocity(&co.joints.dq, &vmin, &p.vel).expect("rows");
            plan.acceleration(&co.joints.dq, &co.joints.ddq, &amin, &p.acc).expect("rows");
            (t2, plan.build(co.s().to_vec()).expect("rows"))
        }
        None => {
            let t2 = Instant::now();
            let mut plan = RowPlan::new(joints.s.len());
            plan.velocity(&joints.dq, &vmin, &p.vel).expect("rows");
            plan.acceleration(&joints.dq, &joints.ddq, &amin, &p.acc).expect("rows");
            (t2, plan.build(joints.s.clone()).expect("rows"))
        }
    };
    let t3 = Instant::now();
    let sol = reachability::solve(&cs, 0.0, 0.0).expect("feasible");
    let t4 = Instant::now();
    let d = sol.profile.duration();
    let t5 = Instant::now();
    if let Some(t) = t {
        let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
        *t = [ms(t0, t1), ms(t1, t2), ms(t2, t3), ms(t3, t4), ms(t4, t5)];
    }
    d
}

/// copp's robot model: pathdyn's RNEA (the same inverse dynamics pathdyn
/// projects), behind copp's inverse-dynamics trait.
struct CoppPanda<'a> {
    chain: &'a Chain,
    ws: RefCell<Workspace>,
}

impl RobotBasic for CoppPanda<'_> {
    fn dim(&self) -> usize {
        self.chain.dof()
    }
}

impl RobotTorque for CoppPanda<'_> {
    fn inverse_dynamics(
        &self,
        q: &[f64],
        dq: &[f64],
        ddq: &[f64],
        tau: &mut [f64],
    ) -> Result<(), copp::diag::RobotDynamicsError> {
        rnea(self.chain, &mut self.ws.borrow_mut(), q, dq, ddq, tau);
        Ok(())
    }
}

/// copp TOPP2-RA on the grid samples `j` (exactly pathdyn's q, q', q'').
/// Returns the duration and (setup ms, solve ms, duration ms, drop ms).
fn copp_solve(p: &Panda, kind: Kind, j: &JointSamples) -> (f64, [f64; 4]) {
    let (n, dof) = (j.s.len(), p.chain.dof());
    let t0 = Instant::now();
    // JointSeries is row-major N x dof: the same memory as a column-major
    // dof x N matrix, copp's layout (one column per station).
    let q = DMatrixView::from_slice(j.q.as_flat(), dof, n);
    let dq = DMatrixView::from_slice(j.dq.as_flat(), dof, n);
    let ddq = DMatrixView::from_slice(j.ddq.as_flat(), dof, n);
    let model = CoppPanda { chain: &p.chain, ws: RefCell::new(Workspace::new(&p.chain)) };
    let mut robot = Robot::with_capacity(model, n);
    let (vmin, amin) = (neg(&p.vel), neg(&p.acc));
    robot
        .with_s(j.s.as_slice())
        .expect("s")
        .with_q(&q, &dq, &ddq, None, 0)
        .expect("q")
        .with_axial_velocity((p.vel.as_slice(), n), (vmin.as_slice(), n), 0)
        .expect("velocity")
        .with_axial_acceleration((p.acc.as_slice(), n), (amin.as_slice(), n), 0)
        .expect("acceleration");
    if let Some(tau) = kind.torque(p) {
        let tmin = neg(&tau);
        robot.with_axial_torque((tau.as_slice(), n), (tmin.as_slice(), n), 0).expect("torque");
    }
    let problem = Topp2ProblemBuilder::new(&robot, (0, n - 1), (0.0, 0.0)).build().expect("problem");
    let options = ReachSet2OptionsBuilder::new().build().expect("options");
    let t1 = Instant::now();
    let a = topp2_ra(&problem, &options).expect("copp solves");
    let t2 = Instant::now();
    let (tf, _) = s_to_t_topp2(&j.s, &a, 0.0).expect("times");
    let t3 = Instant::now();
    drop(robot);
    let t4 = Instant::now();
    let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
    (tf, [ms(t0, t1), ms(t1, t2), ms(t2, t3), ms(t3, t4)])
}

/// Minor page faults of this thread so far.
fn minor_faults() -> i64 {
    // SAFETY: getrusage writes into the zeroed struct it is given.
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_THREAD, &mut ru) };
    ru.ru_minflt
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// Repetitions so that a size gets about the same total time.
fn reps_for(n: usize, base: usize) -> usize {
    (base * 1000 / n.max(1)).clamp(5, base)
}

fn write_samples(path: &Path, j: &JointSamples) {
    let dof = j.q.dof();
    let mut out = String::new();
    let mut head = vec!["s".to_string()];
    for p in ["q", "dq", "ddq"] {
        head.extend((1..=dof).map(|k| format!("{p}{k}")));
    }
    out.push_str(&head.join(","));
    out.push('\n');
    for i in 0..j.s.len() {
        write!(out, "{:e}", j.s[i]).unwrap();
        for series in [&j.q, &j.dq, &j.ddq] {
            for v in series.row(i) {
                write!(out, ",{v:e}").unwrap();
            }
        }
        out.push('\n');
    }
    std::fs::write(path, out).expect("write samples");
}

fn cmd_run(out: &Path, base_reps: usize) {
    let p = panda();
    let mut json = Vec::new();
    println!("one thread; medians over repeated runs; times in ms, {} clock", clock::name());
    println!(
        "{:<4} {:>6} | {:>12} {:>9} {:>7} | {:>12} {:>9} {:>9} {:>7} | {:>10} {:>8} {:>8}",
        "prob",
        "N",
        "pathdyn T",
        "whole",
        "faults",
        "copp T",
        "total",
        "solve",
        "faults",
        "rel dT",
        "x total",
        "x solve"
    );
    for kind in [Kind::Va, Kind::Tva, Kind::Tva60] {
        for n in [100, 1000, 10_000] {
            let jp = JointPath::new(&p.s, &p.q).unwrap();
            let samples = jp.sample(n).unwrap();
            write_samples(&out.join(format!("panda_N{n}.csv")), &samples);
            let reps = reps_for(n, base_reps);
            // Warm up both.
            let mut st = [0.0; 5];
            let d_pd = pathdyn_pipeline(&p, kind, n, None);
            let (d_cp, _) = copp_solve(&p, kind, &samples);
            let (mut pd_tot, mut pd_stage) = (Vec::new(), vec![Vec::new(); 5]);
            let (mut cp_tot, mut cp_solve, mut cp_setup, mut cp_sample) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            let mut cp_drop = Vec::new();
            // Each tool in its own loop, so that each sees its own allocator
            // state (the heap a solve leaves behind shapes the next one's page
            // faults); minor page faults per run are counted too.
            let f0 = minor_faults();
            for _ in 0..reps {
                let t0 = Instant::now();
                black_box(pathdyn_pipeline(&p, kind, n, Some(&mut st)));
                pd_tot.push(t0.elapsed().as_secs_f64() * 1e3);
                for k in 0..5 {
                    pd_stage[k].push(st[k]);
                }
            }
            let pd_faults = (minor_faults() - f0) as f64 / reps as f64;
            black_box(copp_solve(&p, kind, &samples));
            let f0 = minor_faults();
            for _ in 0..reps {
                // copp: the same parsed waypoints -> pathdyn's spline sampled
                // (copp has no not-a-knot spline) -> copp setup, solve, times.
                let t0 = Instant::now();
                let jp = JointPath::new(&p.s, &p.q).unwrap();
                let j = jp.sample(n).unwrap();
                let t1 = Instant::now();
                let (d, [setup, solve, _, drop_ms]) = copp_solve(&p, kind, black_box(&j));
                black_box(d);
                cp_tot.push(t0.elapsed().as_secs_f64() * 1e3);
                cp_sample.push((t1 - t0).as_secs_f64() * 1e3);
                cp_setup.push(setup);
                cp_solve.push(solve);
                cp_drop.push(drop_ms);
            }
            let cp_faults = (minor_faults() - f0) as f64 / reps as f64;
            let pd = median(&mut pd_tot);
            let stages: Vec<f64> = pd_stage.iter_mut().map(|v| median(v)).collect();
            let (ct, cs, cset, csam) =
                (median(&mut cp_tot), median(&mut cp_solve), median(&mut cp_setup), median(&mut cp_sample));
            let rel = (d_cp - d_pd) / d_pd;
            println!(
                "{:<4} {:>6} | {:>12.6} {:>9.4} {:>7.0} | {:>12.6} {:>9.4} {:>9.4} {:>7.0} | {:>10.2e} {:>8.2} {:>8.2}",
                kind.name(),
                n,
                d_pd,
                pd,
                pd_faults,
                d_cp,
                ct,
                cs,
                cp_faults,
                rel,
                ct / pd,
                cs / stages[3]
            );
            json.push(format!(
                concat!(
                    "{{\"problem\":\"{}\",\"N\":{},\"reps\":{},",
                    "\"pathdyn\":{{\"duration\":{:.17e},\"whole_ms\":{:e},\"sample_ms\":{:e},\"coefficients_ms\":{:e},",
                    "\"rows_ms\":{:e},\"solve_ms\":{:e},\"times_ms\":{:e},\"minor_faults\":{}}},",
                    "\"copp\":{{\"duration\":{:.17e},\"whole_ms\":{:e},\"sample_ms\":{:e},\"setup_ms\":{:e},\"solve_ms\":{:e},\"drop_ms\":{:e},\"minor_faults\":{}}}}}"
                ),
                kind.name(),
                n,
                reps,
                d_pd,
                pd,
                stages[0],
                stages[1],
                stages[2],
                stages[3],
                stages[4],
                pd_faults,
                d_cp,
                ct,
                csam,
                cset,
                cs,
                median(&mut cp_drop),
                cp_faults
            ));
        }
    }
    println!("pathdyn stage split is in rust.json; 'x total' = copp whole / pathdyn whole, 'x solve' = copp topp2_ra / pathdyn reachability::solve");
    let json = json.iter().map(|j| format!("{{\"clock\":\"{}\",{}", clock::name(), &j[1..])).collect::<Vec<_>>();
    std::fs::write(out.join("rust.json"), format!("[\n{}\n]\n", json.join(",\n"))).expect("write rust.json");
}

fn cmd_scale(out: &Path, base_reps: usize) {
    let p = panda();
    let mut json = Vec::new();
    println!("pathdyn whole pipeline, tva (torque + velocity + acceleration), one thread, {} clock", clock::name());
    println!(
        "{:>8} {:>6} {:>12} {:>12} {:>14} {:>10} {:>12} {:>12}",
        "N", "reps", "median ms", "us / point", "peak heap B", "B / point", "faults / run", "duration s"
    );
    for n in [100, 1000, 10_000, 100_000, 1_000_000] {
        let reps = reps_for(n, base_reps).max(3);
        let (d, heap) = peak_heap(|| pathdyn_pipeline(&p, Kind::Tva, n, None));
        let f0 = minor_faults();
        let mut t: Vec<f64> = (0..reps)
            .map(|_| {
                let t0 = Instant::now();
                black_box(pathdyn_pipeline(&p, Kind::Tva, n, None));
                t0.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        let faults = (minor_faults() - f0) as f64 / reps as f64;
        let m = median(&mut t);
        println!(
            "{:>8} {:>6} {:>12.4} {:>12.4} {:>14} {:>10.1} {:>12.0} {:>12.6}",
            n,
            reps,
            m,
            m * 1e3 / n as f64,
            heap,
            heap as f64 / n as f64,
            faults,
            d
        );
        json.push(format!(
            "{{\"N\":{n},\"reps\":{reps},\"median_ms\":{m:e},\"peak_heap_bytes\":{heap},\"minor_faults_per_run\":{faults},\"duration\":{d:.17e}}}"
        ));
    }
    std::fs::write(out.join("scale.json"), format!("[\n{}\n]\n", json.join(",\n"))).expect("write scale.json");
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut out = root().join("bench/compare/out");
    let mut reps = 200;
    let mut rest = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => out = PathBuf::from(it.next().expect("--out DIR")),
            "--reps" => reps = it.next().expect("--reps R").parse().expect("a count"),
            "--clock" => clock::use_wall(it.next().map(String::as_str) == Some("wall")),
            _ => rest.push(a.clone()),
        }
    }
    std::fs::create_dir_all(&out).expect("create the output folder");
    match rest.first().map(String::as_str) {
        None | Some("run") => cmd_run(&out, reps),
        Some("scale") => cmd_scale(&out, reps),
        Some("once") => {
            // One warm-up, then `reps` pipelines at N (for perf / time -v).
            let n: usize = rest.get(1).and_then(|v| v.parse().ok()).unwrap_or(1_000_000);
            let reps: usize = rest.get(2).and_then(|v| v.parse().ok()).unwrap_or(1);
            let kind = match rest.get(3).map(String::as_str) {
                None | Some("tva") => Kind::Tva,
                Some("va") => Kind::Va,
                Some(other) => {
                    eprintln!("unknown problem {other}; use va | tva");
                    std::process::exit(2);
                }
            };
            let p = panda();
            let (d, heap) = peak_heap(|| pathdyn_pipeline(&p, kind, n, None));
            let t0 = Instant::now();
            for _ in 0..reps {
                black_box(pathdyn_pipeline(&p, kind, n, None));
            }
            let ms = t0.elapsed().as_secs_f64() * 1e3 / reps as f64;
            println!("N = {n}: duration {d:.9} s, {ms:.4} ms per pipeline ({reps} runs), peak heap {heap} B");
        }
        Some(other) => {
            eprintln!(
                "unknown command {other}; use run | scale | once N [REPS] [va|tva] [--out DIR] [--reps R] [--clock cpu|wall]"
            );
            std::process::exit(2);
        }
    }
}
