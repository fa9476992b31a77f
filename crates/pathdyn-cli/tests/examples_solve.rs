//! Every built-in example through the `pathdyn` binary: it solves, the result
//! parses and has the spec's fields, its motion passes `pathdyn check`
//! against the mobility space, its boundary speeds are the problem's, and its
//! duration equals the second solver's. The infeasible example exits 3 with s,
//! the joint and the limit; `pathdyn space`, `coefficients` and `plot` work
//! on them too.

mod support;

use serde_json::Value;
use std::fs;
use std::path::Path;
use support::{ok, run, FEASIBLE_EXAMPLES};

fn read(p: &Path) -> Value {
    serde_json::from_slice(&fs::read(p).unwrap()).unwrap()
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn set_method(problem: &Path, method: &str) {
    let text = fs::read_to_string(problem).unwrap();
    let mut out: String =
        text.lines().filter(|l| !l.trim_start().starts_with("method")).map(|l| format!("{l}\n")).collect();
    if !out.contains("[solver]") {
        out.push_str("\n[solver]\n");
    }
    out = out.replace("[solver]\n", &format!("[solver]\nmethod = \"{method}\"\n"));
    fs::write(problem, out).unwrap();
}

#[test]
fn every_feasible_example_solves_and_its_result_passes_the_checks() {
    let tmp = tempfile::tempdir().unwrap();
    for name in FEASIBLE_EXAMPLES {
        let dir = tmp.path().join(name);
        ok(&run(&["examples", name, "--out", dir.to_str().unwrap()]), name);
        let problem = dir.join("problem.toml");
        let mut durations = Vec::new();
        for method in ["extremals", "reachability"] {
            set_method(&problem, method);
            let out = dir.join(format!("result-{method}.json"));
            ok(&run(&["solve", problem.to_str().unwrap(), "-o", out.to_str().unwrap()]), name);
            let r = read(&out);
            for field in
                ["duration", "s", "sd", "sdd", "t", "q", "qd", "qdd", "torque", "mvc", "switch_points", "timings_ms"]
            {
                assert!(r.get(field).is_some(), "{name}: result lacks {field}");
            }
            assert!(r["timings_ms"]["total"].as_f64().unwrap() > 0.0);
            let s = numbers(&r["s"]);
            let sd = numbers(&r["sd"]);
            let t = numbers(&r["t"]);
            let duration = r["duration"].as_f64().unwrap();
            assert!(duration.is_finite() && duration > 0.0);
            assert!((t[t.len() - 1] - duration).abs() < 1e-12 * duration);
            assert!(t.windows(2).all(|w| w[1] > w[0]), "{name}: time must increase");
            // The examples start and end at rest.
            assert!(sd[0].abs() < 1e-12 && sd[sd.len() - 1].abs() < 1e-12, "{name}: boundary speeds");
            // sd never above the maximum velocity curve.
            for (i, m) in r["mvc"].as_array().unwrap().iter().enumerate() {
                if let Some(m) = m.as_f64() {
                    assert!(sd[i] <= m * (1.0 + 1e-9) + 1e-12, "{name}: sd above the MVC at s = {}", s[i]);
                }
            }
            // The motion, handed back as a profile, passes the check.
            let profile = dir.join(format!("profile-{method}.csv"));
            let mut csv = String::from("s,sd\n");
            for (a, b) in s.iter().zip(&sd) {
                csv += &format!("{a:e},{b:e}\n");
            }
            fs::write(&profile, csv).unwrap();
            let check = dir.join(format!("check-{method}.json"));
            ok(
                &run(&[
                    "check",
                    problem.to_str().unwrap(),
                    "--profile",
                    profile.to_str().unwrap(),
                    "-o",
                    check.to_str().unwrap(),
                ]),
                name,
            );
            let c = read(&check);
            assert_eq!(c["feasible"], Value::Bool(true), "{name} {method}: {}", c["violations"]);
            // The check's torques are the result's (same discretisation).
            let (ta, tb) = (&r["torque"], &c["torque"]);
            for i in [0, s.len() / 2, s.len() - 1] {
                for (x, y) in numbers(&ta[i]).iter().zip(numbers(&tb[i])) {
                    assert!((x - y).abs() <= 1e-6 * x.abs().max(1.0), "{name}: torque at {i}: {x} vs {y}");
                }
            }
            durations.push(duration);
        }
        let (a, b) = (durations[0], durations[1]);
        assert!((a - b).abs() / b < 2e-3, "{name}: extremals {a} s vs reachability {b} s");
    }
}

#[test]
fn the_infeasible_example_exits_3_naming_s_joint_and_limit_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("inf");
    ok(&run(&["examples", "infeasible", "--out", dir.to_str().unwrap()]), "examples");
    let out = dir.join("result.json");
    let o = run(&["solve", dir.join("problem.toml").to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(msg.contains("s = ") && msg.contains("joint") && msg.contains("torque_"), "{msg}");
    assert!(!out.exists());
    let leftovers: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(leftovers.iter().all(|f| !f.to_string_lossy().contains(".tmp")), "{leftovers:?}");
}

#[test]
fn space_coefficients_and_plots_of_an_example() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("fig10");
    ok(&run(&["examples", "fig10-horizontal-circle", "--out", dir.to_str().unwrap()]), "examples");
    let problem = dir.join("problem.toml");
    let p = problem.to_str().unwrap();
    let space = dir.join("space.json");
    let mesh = dir.join("space.ply");
    ok(&run(&["space", p, "-o", space.to_str().unwrap(), "--mesh", mesh.to_str().unwrap()]), "space");
    let sp = read(&space);
    let polys = sp["polygons"].as_array().unwrap();
    assert_eq!(polys.len(), numbers(&sp["s"]).len());
    for poly in polys {
        let v = poly["vertices"].as_array().unwrap();
        let e = poly["edges"].as_array().unwrap();
        assert_eq!(v.len(), e.len());
        assert!(e.iter().all(|e| e["limit"].is_string()));
    }
    assert!(fs::read_to_string(&mesh).unwrap().starts_with("ply"));
    let coeffs = dir.join("coeffs.json");
    ok(&run(&["coefficients", p, "-o", coeffs.to_str().unwrap()]), "coefficients");
    let c = read(&coeffs);
    for f in ["s", "q", "dq", "ddq", "a", "b", "c"] {
        assert!(c.get(f).is_some(), "coefficients lack {f}");
    }
    // x_max of the space is the square of the result's mvc.
    let result = dir.join("r.json");
    let plots = dir.join("plots");
    ok(&run(&["solve", p, "-o", result.to_str().unwrap(), "--plots", plots.to_str().unwrap()]), "solve");
    let r = read(&result);
    for (m, x) in r["mvc"].as_array().unwrap().iter().zip(sp["x_max"].as_array().unwrap()) {
        let (m, x) = (m.as_f64().unwrap(), x.as_f64().unwrap());
        assert!((m * m - x).abs() <= 1e-9 * x.max(1.0));
    }
    for kind in ["polygons", "polygon-stack", "space3d", "extremals", "torques", "path3d"] {
        for ext in ["svg", "png"] {
            let f = plots.join(format!("{kind}.{ext}"));
            assert!(fs::metadata(&f).map(|m| m.len() > 5000).unwrap_or(false), "{f:?} missing or tiny");
        }
    }
    // A plot from the result file alone.
    let from_result = dir.join("torques-from-result.svg");
    ok(&run(&["plot", "torques", result.to_str().unwrap(), "-o", from_result.to_str().unwrap()]), "plot");
    assert!(fs::read_to_string(&from_result).unwrap().contains("<svg"));
}

#[test]
fn a_bearing_force_limit_slows_the_motion_and_holds_along_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("fig10");
    ok(&run(&["examples", "fig10-horizontal-circle", "--out", dir.to_str().unwrap()]), "examples");
    let problem = dir.join("problem.toml");
    let free = dir.join("free.json");
    ok(&run(&["solve", problem.to_str().unwrap(), "-o", free.to_str().unwrap()]), "solve");
    let text = fs::read_to_string(&problem).unwrap();
    let limited_text = text.replace("[limits]\n", "[limits]\njoint_force = [inf, 200.0, inf]\n");
    assert_ne!(text, limited_text);
    fs::write(&problem, limited_text).unwrap();
    let limited = dir.join("limited.json");
    ok(&run(&["solve", problem.to_str().unwrap(), "-o", limited.to_str().unwrap()]), "solve limited");
    let (f, l) = (read(&free), read(&limited));
    let radial = |r: &Value| -> f64 {
        // Joint 1 turns about y: its radial (bearing) force is the x-z part.
        r["reactions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w[1][0].as_f64().unwrap().hypot(w[1][2].as_f64().unwrap()))
            .fold(0.0, f64::max)
    };
    assert!(radial(&f) > 200.0, "the free motion must load the bearing beyond the limit for the test to mean anything");
    assert!(radial(&l) <= 200.0 * (1.0 + 1e-9), "radial force {} above 200 N", radial(&l));
    let (tf, tl) = (f["duration"].as_f64().unwrap(), l["duration"].as_f64().unwrap());
    assert!(tl > tf, "limited {tl} s not slower than free {tf} s");
}
