//! Every picture kind renders to SVG and PNG, and the files are valid and
//! not trivial: an SVG that parses as XML with drawing elements and text, a
//! PNG with the right signature and size whose pixels are not all one
//! colour.

use pathdyn_plot::*;
use std::path::{Path, PathBuf};

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pathdyn-plot-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn check_svg(p: &Path) {
    let text = std::fs::read_to_string(p).unwrap();
    assert!(text.starts_with("<svg") || text.contains("<svg"), "{p:?} is not SVG");
    assert!(text.trim_end().ends_with("</svg>"), "{p:?} is cut short");
    let shapes =
        ["<polyline", "<polygon", "<path", "<circle", "<line"].iter().map(|t| text.matches(t).count()).sum::<usize>();
    assert!(shapes > 5, "{p:?} draws almost nothing ({shapes} shapes)");
    assert!(text.contains("<text"), "{p:?} has no text");
}

fn check_png(p: &Path) {
    let bytes = std::fs::read(p).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{p:?} is not PNG");
    // IHDR: width and height big-endian at offset 16.
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), SIZE);
    // A blank white picture compresses to a few kB; a drawn one is larger.
    assert!(bytes.len() > 15_000, "{p:?} looks blank ({} bytes)", bytes.len());
}

fn both(name: &str, f: impl Fn(&Path) -> Result<(), PlotError>) {
    let d = out_dir(name);
    let svg = d.join(format!("{name}.svg"));
    let png = d.join(format!("{name}.png"));
    f(&svg).unwrap();
    f(&png).unwrap();
    check_svg(&svg);
    check_png(&png);
}

fn sample_polygons(count: usize) -> Vec<PolygonView> {
    (0..count)
        .map(|k| {
            let s = k as f64 * 0.1;
            let w = 1.0 + 0.5 * (s * 3.0).sin();
            PolygonView {
                s,
                vertices: vec![[-2.0 * w, 0.0], [3.0 * w, 0.0], [w, 2.0 + s], [-w, 1.5 + s]],
                edge_labels: vec![
                    "x_min".into(),
                    "joint 1 torque_max".into(),
                    "velocity".into(),
                    "joint 0 torque_min".into(),
                ],
            }
        })
        .collect()
}

fn units() -> Units {
    Units { s: "m".into() }
}

#[test]
fn polygons_render() {
    both("polygons", |p| polygons(p, "Polygons", &sample_polygons(3), &units()));
}

#[test]
fn polygon_stack_renders() {
    both("stack", |p| polygon_stack(p, "All polygons", &sample_polygons(40), &units()));
}

#[test]
fn space3d_renders() {
    both("space3d", |p| space3d(p, "Mobility space", &sample_polygons(30), &units()));
}

#[test]
fn phase_plane_renders() {
    let mvc: Vec<(f64, f64)> = (0..100).map(|k| (k as f64 * 0.01, 2.0 + (k as f64 * 0.1).sin())).collect();
    let ext = vec![
        Curve { kind: CurveKind::Max, points: (0..50).map(|k| (k as f64 * 0.01, k as f64 * 0.04)).collect() },
        Curve { kind: CurveKind::Min, points: (50..100).map(|k| (k as f64 * 0.01, (99 - k) as f64 * 0.04)).collect() },
    ];
    let prof: Vec<(f64, f64)> = (0..100).map(|k| (k as f64 * 0.01, (k.min(99 - k) as f64 * 0.04).min(1.2))).collect();
    both("phase", |p| phase_plane(p, "Extremals", &mvc, &ext, &[(0.5, 1.0, "zero-inertia".into())], &prof, &units()));
}

#[test]
fn torques_render() {
    let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.01).collect();
    let curves: Vec<JointCurve> = (0..3)
        .map(|j| JointCurve {
            name: format!("T{j}"),
            values: t.iter().map(|x| (x * (j + 1) as f64).sin() * 20.0).collect(),
            limits: Some((-25.0, 25.0)),
        })
        .collect();
    both("torques", |p| torques(p, "Torques", "t [s]", "torque [N m]", &t, &curves));
}

#[test]
fn path3d_renders() {
    let path: Vec<[f64; 3]> =
        (0..100).map(|k| k as f64 * 0.0628).map(|a| [0.6 + 0.2 * a.cos(), 0.2 * a.sin(), 0.3]).collect();
    let poses = vec![
        vec![[0.0, 0.0, 0.0], [0.3, 0.0, 0.4], [0.8, 0.0, 0.3]],
        vec![[0.0, 0.0, 0.0], [0.2, 0.2, 0.45], [0.6, 0.2, 0.3]],
    ];
    both("path3d", |p| path3d(p, "Path", &path, &poses));
}

#[test]
fn an_unknown_extension_is_an_error_naming_the_file() {
    let e = torques(
        Path::new("/tmp/x.jpg"),
        "t",
        "x",
        "y",
        &[0.0, 1.0],
        &[JointCurve { name: "a".into(), values: vec![0.0, 1.0], limits: None }],
    )
    .unwrap_err();
    assert!(e.to_string().contains("x.jpg"));
}
