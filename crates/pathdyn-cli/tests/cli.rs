//! The `pathdyn` binary on real files in a temporary folder.
//!
//! The bad-problem corpus lives in `tests/bad/`: each `NAME.toml` has a
//! `NAME.expect` whose first line is the expected exit status and whose other
//! lines are fragments the error message must contain.

mod support;

use std::fs;
use std::path::{Path, PathBuf};
use support::{files_in, manifest, pathdyn, run, stderr, FEASIBLE_EXAMPLES};

fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            fs::copy(e.path(), target).unwrap();
        }
    }
}

#[test]
fn every_bad_problem_exits_2_naming_file_and_field_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad");
    copy_dir(&manifest().join("tests/bad"), &bad);
    let out = tmp.path().join("out");
    fs::create_dir(&out).unwrap();
    // An earlier run's result must survive a failed run unchanged.
    let stale = out.join("old.json");
    fs::write(&stale, "{\"from\": \"an earlier run\"}").unwrap();

    let mut cases: Vec<PathBuf> = fs::read_dir(&bad)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 30, "the corpus has {} cases", cases.len());
    let mut failures = Vec::new();
    for case in &cases {
        let name = case.file_name().unwrap().to_string_lossy().into_owned();
        let expect =
            fs::read_to_string(case.with_extension("expect")).unwrap_or_else(|_| panic!("{name} has no .expect file"));
        let mut lines = expect.lines();
        let status: i32 = lines.next().unwrap().trim().parse().unwrap();
        let fragments: Vec<&str> = lines.filter(|l| !l.trim().is_empty()).collect();
        for (cmd, outputs) in [
            ("solve", vec!["-o", "result.json", "--csv", "result.csv"]),
            ("coefficients", vec!["-o", "result.json"]),
            ("space", vec!["-o", "result.json", "--mesh", "mesh.ply"]),
            ("validate", vec![]),
        ] {
            let mut args: Vec<std::ffi::OsString> = vec![cmd.into(), case.clone().into()];
            for (i, a) in outputs.iter().enumerate() {
                args.push(if i % 2 == 1 { out.join(a).into() } else { (*a).into() });
            }
            let a: Vec<&std::ffi::OsStr> = args.iter().map(|s| s.as_os_str()).collect();
            let o = pathdyn(&a);
            let msg = stderr(&o);
            let mut problems = Vec::new();
            if o.status.code() != Some(status) {
                problems.push(format!("exit {:?}, expected {status}", o.status.code()));
            }
            if !msg.starts_with("error: ") {
                problems.push("message does not start with `error: `".to_string());
            }
            if !msg.contains(&name) {
                problems.push("message does not name the file".to_string());
            }
            for f in &fragments {
                if !msg.contains(f) {
                    problems.push(format!("message lacks `{f}`"));
                }
            }
            if msg.contains("panicked") || msg.contains("internal error") {
                problems.push("panic".to_string());
            }
            if !problems.is_empty() {
                failures.push(format!("{name} ({cmd}): {}\n  stderr: {msg}", problems.join("; ")));
            }
        }
        assert_eq!(files_in(&out), vec!["old.json"], "{name} left files behind");
    }
    assert_eq!(fs::read_to_string(&stale).unwrap(), "{\"from\": \"an earlier run\"}");
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn a_bad_check_profile_exits_2_naming_the_profile_line_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = tmp.path().join("ex");
    assert!(run(&["examples", "fig10-horizontal-circle", "--out", ex.to_str().unwrap()]).status.success());
    for (text, fragment) in [
        ("s,sd\n0,0\n0.5,-1\n1,0\n", "line 3, column 2 (`sd`)"),
        ("s,sd\n0,0\n0.5,1\n0.5,1\n", "line 4"),
        ("s,v\n0,0\n1,0\n", "header must be `s,sd`"),
        ("s,sd\n0,0\n1,inf\n", "finite"),
    ] {
        let profile = tmp.path().join("profile.csv");
        fs::write(&profile, text).unwrap();
        let out = tmp.path().join("check.json");
        let o = run(&[
            "check",
            ex.join("problem.toml").to_str().unwrap(),
            "--profile",
            profile.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{msg}");
        assert!(msg.contains("profile.csv") && msg.contains(fragment) && msg.contains("--profile"), "{msg}");
        assert!(!out.exists());
    }
}

#[test]
fn every_example_is_written_and_validates() {
    let tmp = tempfile::tempdir().unwrap();
    let listing = run(&["examples"]);
    assert!(listing.status.success());
    let text = String::from_utf8(listing.stdout).unwrap();
    let names: Vec<&str> =
        text.lines().take_while(|l| !l.trim().is_empty()).map(|l| l.split_whitespace().next().unwrap()).collect();
    let expected: Vec<&str> = FEASIBLE_EXAMPLES.iter().copied().chain(["infeasible"]).collect();
    assert_eq!(names, expected);
    for name in names {
        let dir = tmp.path().join(name);
        let o = run(&["examples", name, "--out", dir.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        // The binary carries exactly the repository's files.
        let repo = manifest().join("../../examples").join(name);
        for f in files_in(&repo) {
            assert_eq!(fs::read(repo.join(&f)).unwrap(), fs::read(dir.join(&f)).unwrap(), "{name}/{f}");
        }
        // Writing again without --force refuses and leaves the files alone.
        let again = run(&["examples", name, "--out", dir.to_str().unwrap()]);
        assert_eq!(again.status.code(), Some(1));
        assert!(stderr(&again).contains("--force"));

        let v = run(&["validate", dir.join("problem.toml").to_str().unwrap()]);
        assert!(v.status.success(), "{name}: {}", stderr(&v));
        assert!(String::from_utf8_lossy(&v.stdout).contains("valid"));
    }
    let o = run(&["examples", "no-such-example", "--out", tmp.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("unknown example `no-such-example`"));
}

#[test]
fn help_of_every_subcommand_explains_and_shows_an_example() {
    let top = run(&["--help"]);
    assert!(top.status.success());
    let top = String::from_utf8(top.stdout).unwrap();
    assert!(top.contains("Exit status") && top.contains("pathdyn demo"), "{top}");
    for sub in ["solve", "coefficients", "space", "check", "plot", "examples", "demo", "validate"] {
        let o = run(&[sub, "--help"]);
        assert!(o.status.success(), "{sub}");
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(text.contains("Example:") && text.contains(&format!("pathdyn {sub}")), "{sub}: {text}");
    }
    let plot = String::from_utf8(run(&["plot", "--help"]).stdout).unwrap();
    for kind in ["polygons", "space3d", "extremals", "torques", "path3d"] {
        assert!(plot.contains(kind), "{plot}");
    }
}

#[test]
fn usage_errors_do_not_panic() {
    for args in [&["solve"][..], &["solve", "x.toml"], &["plot", "nonsense", "x.toml", "-o", "y.svg"], &["frobnicate"]]
    {
        let o = run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(!stderr(&o).contains("panicked"));
    }
    let o = run(&["solve", "/nonexistent/problem.toml", "-o", "/tmp/never.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/problem.toml") && stderr(&o).contains("cannot read"));
}

#[test]
fn an_unwritable_output_fails_before_any_work_and_leaves_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = tmp.path().join("ex");
    assert!(run(&["examples", "fig12-spiral", "--out", ex.to_str().unwrap()]).status.success());
    let o = run(&[
        "solve",
        ex.join("problem.toml").to_str().unwrap(),
        "-o",
        tmp.path().join("no/such/folder/r.json").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
}

#[test]
fn an_output_may_not_overwrite_the_problem_file() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = tmp.path().join("ex");
    assert!(run(&["examples", "fig10-horizontal-circle", "--out", ex.to_str().unwrap()]).status.success());
    let problem = ex.join("problem.toml");
    let before = fs::read(&problem).unwrap();
    let o = run(&["solve", problem.to_str().unwrap(), "-o", problem.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("is an input of this run"), "{}", stderr(&o));
    assert_eq!(fs::read(&problem).unwrap(), before);
}
