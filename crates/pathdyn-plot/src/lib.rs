//! Pictures of pathdyn results with plotters, as SVG or PNG (chosen by the
//! file's extension), with labelled axes, units, legends and a bundled font
//! (DejaVu Sans, so that no system font is needed).
//!
//! Every function takes plain data (the views below), so that it can draw a
//! result read back from a file as well as one computed in this process.
//!
//! | function | picture | seed figure |
//! |---|---|---|
//! | [`polygons`] | polygon(s) in the ((sd^2)', sd^2) plane, edges labelled | Fig. 1, Fig. 10 top right |
//! | [`polygon_stack`] | all polygons along the path superimposed | Fig. 10 bottom left, Fig. 12 middle |
//! | [`space3d`] | the mobility space over (s, sd^2, (sd^2)') as shaded ruled surfaces | Fig. 10 bottom right |
//! | [`phase_plane`] | MVC, field of extremals, switching points, optimal profile | Fig. 11 |
//! | [`torques`] | driving torques with their limits; constraint torques | Fig. 12 right, Fig. 14 |
//! | [`path3d`] | the path in 3D with the robot at a few poses | Fig. 10 top left, Fig. 12 left |

use plotters::coord::ranged3d::Cartesian3d;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

pub mod labels;

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The extension is not .svg or .png.
    #[error("{0}: a picture must end in .svg or .png")]
    Format(String),
    /// Nothing to draw.
    #[error("nothing to draw: {0}")]
    Empty(String),
    /// The drawing backend failed.
    #[error("drawing {file}: {reason}")]
    Draw {
        /// The output file.
        file: String,
        /// What failed.
        reason: String,
    },
}

fn draw_err<E: std::fmt::Display>(file: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError::Draw { file: file.display().to_string(), reason: e.to_string() }
}

static FONT: Once = Once::new();

/// Register the bundled font under the family name "sans-serif" (once).
fn init_font() {
    FONT.call_once(|| {
        // The bytes are a valid TrueType font shipped with the dejavu crate;
        // failing here would be a packaging error, reported on first text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Picture size in pixels (SVG user units).
pub const SIZE: (u32, u32) = (1000, 700);

#[derive(Clone, Copy, PartialEq, Eq)]
enum Format {
    Svg,
    Png,
}

fn format_of(file: &Path) -> Result<Format, PlotError> {
    init_font();
    match file.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("svg") => Ok(Format::Svg),
        Some("png") => Ok(Format::Png),
        _ => Err(PlotError::Format(file.display().to_string())),
    }
}

/// Draw with a closure on whichever backend the file's extension asks for.
/// The closure is pasted into each branch so that it is type-checked once per
/// backend (closures cannot be generic).
macro_rules! render {
    ($file:expr, $size:expr, $draw:expr) => {{
        let file: &Path = $file;
        match format_of(file)? {
            Format::Svg => {
                let root = SVGBackend::new(file, $size).into_drawing_area();
                root.fill(&WHITE).map_err(draw_err(file))?;
                ($draw)(root.clone())?;
                root.present().map_err(draw_err(file))
            }
            Format::Png => {
                let root = BitMapBackend::new(file, $size).into_drawing_area();
                root.fill(&WHITE).map_err(draw_err(file))?;
                ($draw)(root.clone())?;
                root.present().map_err(draw_err(file))
            }
        }
    }};
}

/// A qualitative palette that stays readable on white.
pub fn color(i: usize) -> RGBColor {
    const C: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return None;
    }
    let pad = if hi > lo { 0.06 * (hi - lo) } else { lo.abs().max(1.0) * 0.1 };
    Some((lo - pad, hi + pad))
}

/// A 2D chart with the house style: title, labelled axes with units, grid.
fn chart2d<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    file: &Path,
    title: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, PlotError>
where
    DB::ErrorType: 'static,
{
    let e = draw_err(file);
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 26))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(&e)?;
    Ok(chart)
}

/// A 3D chart with the house style, seen from `yaw` and `pitch` (radians).
#[allow(clippy::too_many_arguments)]
fn chart3d<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    file: &Path,
    title: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    z: std::ops::Range<f64>,
    yaw: f64,
    pitch: f64,
) -> Result<ChartContext<'a, DB, Cartesian3d<RangedCoordf64, RangedCoordf64, RangedCoordf64>>, PlotError>
where
    DB::ErrorType: 'static,
{
    let e = draw_err(file);
    let mut chart =
        ChartBuilder::on(root).caption(title, ("sans-serif", 26)).margin(20).build_cartesian_3d(x, y, z).map_err(&e)?;
    chart.with_projection(|mut pb| {
        pb.yaw = yaw;
        pb.pitch = pitch;
        pb.scale = 0.85;
        pb.into_matrix()
    });
    chart
        .configure_axes()
        .label_style(("sans-serif", 14))
        .light_grid_style(BLACK.mix(0.08))
        .max_light_lines(3)
        .draw()
        .map_err(&e)?;
    Ok(chart)
}

/// The legend box of a chart, at `pos`.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    file: &Path,
    pos: SeriesLabelPosition,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(draw_err(file))
}

/// One polygon of the mobility space: vertices (u, x) counter-clockwise and a
/// label for each edge (edge k joins vertex k and k+1).
#[derive(Clone, Debug, PartialEq)]
pub struct PolygonView {
    /// The path coordinate of the polygon.
    pub s: f64,
    /// Vertices `[u, x]`.
    pub vertices: Vec<[f64; 2]>,
    /// Edge labels (joint and limit), same count as vertices.
    pub edge_labels: Vec<String>,
}

/// Units of the plane: the path coordinate's unit (m for Cartesian paths).
#[derive(Clone, Debug, PartialEq)]
pub struct Units {
    /// Unit of s, e.g. "m" or "rad" or "1".
    pub s: String,
}

impl Units {
    fn x(&self) -> String {
        format!("sd² [{}²/s²]", self.s)
    }
    fn u(&self) -> String {
        format!("(sd²)' [{}/s²]", self.s)
    }
}

/// Polygons at chosen s, side by side on one pair of axes, each edge
/// labelled with its joint and limit (the seed's Fig. 1, Fig. 10 top right).
pub fn polygons(file: &Path, title: &str, polys: &[PolygonView], units: &Units) -> Result<(), PlotError> {
    if polys.iter().all(|p| p.vertices.is_empty()) {
        return Err(PlotError::Empty("no polygon has vertices".into()));
    }
    let (ulo, uhi) = range(polys.iter().flat_map(|p| p.vertices.iter().map(|v| v[0]))).unwrap_or((-1.0, 1.0));
    let (_, xhi) = range(polys.iter().flat_map(|p| p.vertices.iter().map(|v| v[1]))).unwrap_or((0.0, 1.0));
    render!(file, SIZE, |root: DrawingArea<_, Shift>| -> Result<(), PlotError> {
        let e = draw_err(file);
        let mut chart = chart2d(&root, file, title, ulo..uhi, 0.0..xhi.max(f64::MIN_POSITIVE), &units.u(), &units.x())?;
        for (pi, p) in polys.iter().enumerate() {
            if p.vertices.is_empty() {
                continue;
            }
            let c = color(pi);
            let pts: Vec<(f64, f64)> = p.vertices.iter().map(|v| (v[0], v[1])).collect();
            chart.draw_series(std::iter::once(Polygon::new(pts.clone(), c.mix(0.15)))).map_err(&e)?;
            let mut closed = pts.clone();
            closed.push(pts[0]);
            chart
                .draw_series(LineSeries::new(closed, c.stroke_width(2)))
                .map_err(&e)?
                .label(legend_text(p, units))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        legend(&mut chart, file, SeriesLabelPosition::UpperRight)?;
        if polys.len() <= 6 {
            edge_labels(&root, &chart, polys, units).map_err(&e)?;
        }
        Ok(())
    })
}

/// A polygon's entry in the legend.
fn legend_text(p: &PolygonView, units: &Units) -> String {
    format!("s = {:.3} {}", p.s, units.s)
}

/// The polygons' edge labels, placed by [`labels::place`]: in pixels, the
/// longest edges first, clear of each other, of the plot's border and of the
/// legend box (upper right); edges shorter than a few pixels get none, and
/// an edge repeated with the same label (polygons that coincide) one.
fn edge_labels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    polys: &[PolygonView],
    units: &Units,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = TextStyle::from(("sans-serif", 14).into_font());
    let legend_font = TextStyle::from(("sans-serif", 16).into_font());
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let area = labels::Rect { x0: xs.start, y0: ys.start, x1: xs.end, y1: ys.end };
    // The legend: one 16-point entry per drawn polygon, its widest text
    // plus the sample line and margins.
    let drawn: Vec<&PolygonView> = polys.iter().filter(|p| !p.vertices.is_empty()).collect();
    let widest = drawn
        .iter()
        .map(|p| root.estimate_text_size(&legend_text(p, units), &legend_font))
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .map(|(w, _)| w as i32)
        .max()
        .unwrap_or(0);
    let legend = labels::Rect {
        x0: area.x1 - widest - 60,
        y0: area.y0,
        x1: area.x1,
        y1: area.y0 + 22 * drawn.len() as i32 + 20,
    };
    let mut items = Vec::new();
    for (pi, p) in polys.iter().enumerate() {
        let n = p.vertices.len();
        for (k, text) in p.edge_labels.iter().enumerate().take(n) {
            let a = chart.backend_coord(&(p.vertices[k][0], p.vertices[k][1]));
            let b = chart.backend_coord(&(p.vertices[(k + 1) % n][0], p.vertices[(k + 1) % n][1]));
            let len = (((b.0 - a.0) as f64).powi(2) + ((b.1 - a.1) as f64).powi(2)).sqrt();
            if len < 4.0 {
                continue;
            }
            // The same edge with the same label (polygons that coincide,
            // as at the two ends of a closed path): labelled once.
            if items
                .iter()
                .any(|(_, _, t, l): &(f64, usize, &String, labels::Label)| *t == text && l.a == a && l.b == b)
            {
                continue;
            }
            let (w, h) = root.estimate_text_size(text, &font)?;
            items.push((len, pi, text, labels::Label { a, b, w: w as i32, h: h as i32 }));
        }
    }
    items.sort_by(|x, y| y.0.total_cmp(&x.0));
    let boxes: Vec<labels::Label> = items.iter().map(|i| i.3).collect();
    for ((_, pi, text, _), at) in items.iter().zip(labels::place(&boxes, area, &[legend])) {
        if let Some(at) = at {
            root.draw(&Text::new(text.to_string(), at, font.color(&color(*pi))))?;
        }
    }
    Ok(())
}

/// All polygons along the path superimposed, coloured by s (the seed's
/// Fig. 10 bottom left, Fig. 12 middle).
pub fn polygon_stack(file: &Path, title: &str, polys: &[PolygonView], units: &Units) -> Result<(), PlotError> {
    if polys.is_empty() {
        return Err(PlotError::Empty("no polygons".into()));
    }
    let (ulo, uhi) = range(polys.iter().flat_map(|p| p.vertices.iter().map(|v| v[0]))).unwrap_or((-1.0, 1.0));
    let (_, xhi) = range(polys.iter().flat_map(|p| p.vertices.iter().map(|v| v[1]))).unwrap_or((0.0, 1.0));
    let (s0, s1) = (polys[0].s, polys[polys.len() - 1].s);
    render!(file, SIZE, |root: DrawingArea<_, Shift>| -> Result<(), PlotError> {
        let e = draw_err(file);
        let mut chart = chart2d(&root, file, title, ulo..uhi, 0.0..xhi.max(f64::MIN_POSITIVE), &units.u(), &units.x())?;
        for p in polys {
            if p.vertices.is_empty() {
                continue;
            }
            let f = if s1 > s0 { (p.s - s0) / (s1 - s0) } else { 0.0 };
            let c = HSLColor(0.66 * (1.0 - f), 0.8, 0.45);
            let mut pts: Vec<(f64, f64)> = p.vertices.iter().map(|v| (v[0], v[1])).collect();
            pts.push(pts[0]);
            chart.draw_series(LineSeries::new(pts, c.stroke_width(1))).map_err(&e)?;
        }
        for (f, name) in [(0.0, format!("s = {s0:.3} {}", units.s)), (1.0, format!("s = {s1:.3} {}", units.s))] {
            let c = HSLColor(0.66 * (1.0 - f), 0.8, 0.45);
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                .map_err(&e)?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        legend(&mut chart, file, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}

/// The mobility space in 3D over (s, sd^2, (sd^2)'): the polygons along s
/// joined into shaded ruled surfaces (the seed's Fig. 10 bottom right). The
/// polygons must come in order of s.
pub fn space3d(file: &Path, title: &str, polys: &[PolygonView], units: &Units) -> Result<(), PlotError> {
    let polys: Vec<&PolygonView> = polys.iter().filter(|p| p.vertices.len() >= 2).collect();
    if polys.len() < 2 {
        return Err(PlotError::Empty("fewer than two non-empty polygons".into()));
    }
    let (ulo, uhi) = range(polys.iter().flat_map(|p| p.vertices.iter().map(|v| v[0]))).unwrap_or((-1.0, 1.0));
    let (_, xhi) = range(polys.iter().flat_map(|p| p.vertices.iter().map(|v| v[1]))).unwrap_or((0.0, 1.0));
    let (s0, s1) = (polys[0].s, polys[polys.len() - 1].s);
    // Resample every polygon's boundary at the same number of points, by
    // angle around its centroid, so that consecutive polygons join into
    // quads along rulings.
    const RAYS: usize = 48;
    let rings: Vec<Vec<(f64, f64)>> = polys.iter().map(|p| resample_ring(&p.vertices, RAYS)).collect();
    render!(file, SIZE, |root: DrawingArea<_, Shift>| -> Result<(), PlotError> {
        let e = draw_err(file);
        let mut chart = chart3d(&root, file, title, s0..s1, 0.0..xhi.max(f64::MIN_POSITIVE), ulo..uhi, 0.6, 0.35)?;
        // Quads, far ones first (painter's algorithm along the view ray).
        let mut quads = Vec::new();
        for w in 0..rings.len() - 1 {
            let (a, b) = (&rings[w], &rings[w + 1]);
            let (sa, sb) = (polys[w].s, polys[w + 1].s);
            for k in 0..RAYS {
                let k1 = (k + 1) % RAYS;
                let quad = [(sa, a[k].1, a[k].0), (sb, b[k].1, b[k].0), (sb, b[k1].1, b[k1].0), (sa, a[k1].1, a[k1].0)];
                // Shade by the surface normal against a light from above.
                let d1 = (quad[1].0 - quad[0].0, quad[1].1 - quad[0].1, quad[1].2 - quad[0].2);
                let d2 = (quad[3].0 - quad[0].0, quad[3].1 - quad[0].1, quad[3].2 - quad[0].2);
                let sx = (s1 - s0).max(1e-300);
                let xx = xhi.max(1e-300);
                let ux = (uhi - ulo).max(1e-300);
                let d1 = (d1.0 / sx, d1.1 / xx, d1.2 / ux);
                let d2 = (d2.0 / sx, d2.1 / xx, d2.2 / ux);
                let nrm = (d1.1 * d2.2 - d1.2 * d2.1, d1.2 * d2.0 - d1.0 * d2.2, d1.0 * d2.1 - d1.1 * d2.0);
                let len = (nrm.0 * nrm.0 + nrm.1 * nrm.1 + nrm.2 * nrm.2).sqrt().max(1e-300);
                let light = (0.3 * nrm.0 + 0.8 * nrm.1 + 0.5 * nrm.2).abs() / len / (0.09f64 + 0.64 + 0.25).sqrt();
                // The camera looks from large s, large u and above: the
                // farthest quads have small s, u and x; draw those first.
                let c = quad.iter().fold((0.0, 0.0, 0.0), |a, p| (a.0 + p.0 / 4.0, a.1 + p.1 / 4.0, a.2 + p.2 / 4.0));
                let depth = (c.0 - s0) / sx + (c.2 - ulo) / ux + 0.5 * c.1 / xx;
                // The floor x = 0 hides the mountain from above: leave it out.
                if quad.iter().all(|p| p.1 <= xhi * 1e-9) {
                    continue;
                }
                quads.push((depth, quad, light));
            }
        }
        quads.sort_by(|a, b| a.0.total_cmp(&b.0));
        // The entrance (first polygon) is hidden behind the surfaces; the
        // last one closes the mountain towards the viewer.
        let cap: Vec<(f64, f64, f64)> = polys[polys.len() - 1].vertices.iter().map(|v| (s1, v[1], v[0])).collect();
        chart
            .draw_series(quads.iter().map(|(_, q, light)| {
                let l = 0.3 + 0.45 * light;
                Polygon::new(q.to_vec(), HSLColor(0.58, 0.55, l).filled())
            }))
            .map_err(&e)?;
        chart
            .draw_series(std::iter::once(Polygon::new(cap, HSLColor(0.58, 0.45, 0.8).mix(0.9).filled())))
            .map_err(&e)?;
        // plotters draws no axis titles in 3D: put them at the axes' ends.
        let font = ("sans-serif", 18).into_font();
        let titles = [
            (format!("s [{}]", units.s), (0.5 * (s0 + s1), 0.0, uhi + 0.12 * (uhi - ulo))),
            (units.x(), (s0, xhi, uhi)),
            (units.u(), (s1 + 0.08 * (s1 - s0), 0.0, 0.5 * (ulo + uhi))),
        ];
        chart.draw_series(titles.into_iter().map(|(t, p)| Text::new(t, p, font.clone()))).map_err(&e)?;
        Ok(())
    })
}

/// `RAYS` points on a convex polygon's boundary at evenly spaced angles
/// around its centroid (in coordinates scaled to the polygon's extent).
fn resample_ring(v: &[[f64; 2]], rays: usize) -> Vec<(f64, f64)> {
    let n = v.len() as f64;
    let cu = v.iter().map(|p| p[0]).sum::<f64>() / n;
    let cx = v.iter().map(|p| p[1]).sum::<f64>() / n;
    let su = v.iter().map(|p| (p[0] - cu).abs()).fold(0.0, f64::max).max(1e-300);
    let sx = v.iter().map(|p| (p[1] - cx).abs()).fold(0.0, f64::max).max(1e-300);
    (0..rays)
        .map(|k| {
            let th = 2.0 * std::f64::consts::PI * k as f64 / rays as f64;
            let (du, dx) = (th.cos(), th.sin());
            // Largest t with centroid + t d inside: intersect with every edge.
            let mut best = 0.0f64;
            for i in 0..v.len() {
                let a = ((v[i][0] - cu) / su, (v[i][1] - cx) / sx);
                let j = (i + 1) % v.len();
                let b = ((v[j][0] - cu) / su, (v[j][1] - cx) / sx);
                let e = (b.0 - a.0, b.1 - a.1);
                let den = du * e.1 - dx * e.0;
                if den.abs() < 1e-300 {
                    continue;
                }
                let t = (a.0 * e.1 - a.1 * e.0) / den;
                let w = (a.0 * dx - a.1 * du) / den;
                if (-1e-12..=1.0 + 1e-12).contains(&w) && t > best {
                    best = t;
                }
            }
            (cu + best * du * su, cx + best * dx * sx)
        })
        .collect()
}

/// What an extremal is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveKind {
    /// Max-acceleration curve (integrated forward).
    Max,
    /// Min-acceleration curve (integrated backward).
    Min,
}

/// A curve in the (s, sd^2) plane.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Max or min extremal.
    pub kind: CurveKind,
    /// Points (s, x).
    pub points: Vec<(f64, f64)>,
}

/// The (s, sd^2) plane: the maximum velocity curve, the field of extremals,
/// the switching points and the time-optimal profile (the seed's Fig. 11).
pub fn phase_plane(
    file: &Path,
    title: &str,
    mvc: &[(f64, f64)],
    extremals: &[Curve],
    switch_points: &[(f64, f64, String)],
    profile: &[(f64, f64)],
    units: &Units,
) -> Result<(), PlotError> {
    if mvc.is_empty() && profile.is_empty() {
        return Err(PlotError::Empty("no curve".into()));
    }
    let (s0, s1) = range(mvc.iter().chain(profile).map(|p| p.0)).unwrap_or((0.0, 1.0));
    let xs = profile.iter().map(|p| p.1).chain(extremals.iter().flat_map(|c| c.points.iter().map(|p| p.1)));
    // Let the MVC be clipped where it runs off to very large values (where
    // no limit binds): show up to twice the profile's and extremals' top.
    let top = range(xs).map(|r| r.1 * 2.0).unwrap_or(1.0);
    let xtop = range(mvc.iter().map(|p| p.1)).map(|r| r.1).unwrap_or(1.0).min(top.max(f64::MIN_POSITIVE));
    render!(file, SIZE, |root: DrawingArea<_, Shift>| -> Result<(), PlotError> {
        let e = draw_err(file);
        let mut chart = chart2d(&root, file, title, s0..s1, 0.0..xtop * 1.05, &format!("s [{}]", units.s), &units.x())?;
        let clip = |p: &(f64, f64)| (p.0, p.1.min(xtop * 1.05));
        chart
            .draw_series(LineSeries::new(mvc.iter().map(clip), RED.stroke_width(2)))
            .map_err(&e)?
            .label("maximum velocity curve")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        let blue = RGBColor(60, 110, 220);
        let green = RGBColor(30, 160, 90);
        let mut labelled = [false, false];
        for c in extremals {
            let (col, idx, name) = match c.kind {
                CurveKind::Max => (blue, 0, "max-acceleration extremals"),
                CurveKind::Min => (green, 1, "min-acceleration extremals"),
            };
            let series = chart
                .draw_series(LineSeries::new(c.points.iter().map(clip), col.mix(0.8).stroke_width(2)))
                .map_err(&e)?;
            if !labelled[idx] {
                labelled[idx] = true;
                series
                    .label(name)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
            }
        }
        if !profile.is_empty() {
            chart
                .draw_series(LineSeries::new(profile.iter().copied(), BLACK.stroke_width(3)))
                .map_err(&e)?
                .label("time-optimal profile")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
        }
        if !switch_points.is_empty() {
            chart
                .draw_series(switch_points.iter().map(|(s, x, _)| Circle::new((*s, x.min(xtop)), 6, MAGENTA.filled())))
                .map_err(&e)?
                .label("switching points")
                .legend(|(x, y)| Circle::new((x + 10, y), 5, MAGENTA.filled()));
            chart
                .draw_series(switch_points.iter().map(|(s, x, kind)| {
                    Text::new(kind.clone(), (*s, x.min(xtop) * 1.02), ("sans-serif", 14).into_font())
                }))
                .map_err(&e)?;
        }
        legend(&mut chart, file, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}

/// One joint's curve over the motion with its limits.
#[derive(Clone, Debug, PartialEq)]
pub struct JointCurve {
    /// Legend name, e.g. "T1 (joint0)".
    pub name: String,
    /// Values at the abscissae.
    pub values: Vec<f64>,
    /// Lower and upper limits, drawn dashed where finite.
    pub limits: Option<(f64, f64)>,
}

/// Curves per joint over time or s with their limits (driving torques: the
/// seed's Fig. 12 right; constraint torques: Fig. 14).
pub fn torques(
    file: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    abscissa: &[f64],
    curves: &[JointCurve],
) -> Result<(), PlotError> {
    if abscissa.is_empty() || curves.is_empty() {
        return Err(PlotError::Empty("no samples".into()));
    }
    let (a0, a1) = range(abscissa.iter().copied()).unwrap_or((0.0, 1.0));
    let vals = curves.iter().flat_map(|c| {
        c.values.iter().copied().chain(c.limits.into_iter().flat_map(|(lo, hi)| [lo, hi]).filter(|v| v.is_finite()))
    });
    let (ylo, yhi) = range(vals).unwrap_or((-1.0, 1.0));
    render!(file, SIZE, |root: DrawingArea<_, Shift>| -> Result<(), PlotError> {
        let e = draw_err(file);
        let mut chart = chart2d(&root, file, title, a0..a1, ylo..yhi, x_desc, y_desc)?;
        for (j, c) in curves.iter().enumerate() {
            let col = color(j);
            // One pixel wide: plotters draws a wider polyline as one polygon
            // with mitred joins, and the one-step torque jumps at switching
            // points then turn into spikes far beyond the data (through the
            // title and the axis). A 1-px line is drawn segment by segment.
            chart
                .draw_series(LineSeries::new(
                    abscissa.iter().copied().zip(c.values.iter().copied()),
                    col.stroke_width(1),
                ))
                .map_err(&e)?
                .label(c.name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
            if let Some((lo, hi)) = c.limits {
                for lim in [lo, hi].into_iter().filter(|v| v.is_finite()) {
                    chart
                        .draw_series(DashedLineSeries::new(vec![(a0, lim), (a1, lim)], 8, 6, col.stroke_width(1)))
                        .map_err(&e)?;
                }
            }
        }
        legend(&mut chart, file, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}

/// The path in 3D with the robot drawn at a few poses (each pose the joint
/// positions from the base to the tip), the seed's Fig. 10 top left and
/// Fig. 12 left.
pub fn path3d(file: &Path, title: &str, path: &[[f64; 3]], poses: &[Vec<[f64; 3]>]) -> Result<(), PlotError> {
    if path.is_empty() {
        return Err(PlotError::Empty("no path points".into()));
    }
    let all = || path.iter().chain(poses.iter().flatten());
    let r = |k: usize| range(all().map(|p| p[k])).unwrap_or((-1.0, 1.0));
    let (xr, yr, zr) = (r(0), r(1), r(2));
    // Equal scales on all axes so that the robot is not distorted.
    let half = [xr.1 - xr.0, yr.1 - yr.0, zr.1 - zr.0].into_iter().fold(0.0, f64::max) / 2.0;
    let mid = |r: (f64, f64)| (r.0 + r.1) / 2.0;
    let (cx, cy, cz) = (mid(xr), mid(yr), mid(zr));
    render!(file, SIZE, |root: DrawingArea<_, Shift>| -> Result<(), PlotError> {
        let e = draw_err(file);
        let mut chart =
            chart3d(&root, file, title, cx - half..cx + half, cz - half..cz + half, cy - half..cy + half, 0.8, 0.3)?;
        // plotters' 3D axes are (x, y up, z): map world (x, y, z) to (x, z, y).
        let map = |p: &[f64; 3]| (p[0], p[2], p[1]);
        chart
            .draw_series(LineSeries::new(path.iter().map(map), RED.stroke_width(2)))
            .map_err(&e)?
            .label("path (x, y, z) [m]")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        let font = ("sans-serif", 18).into_font();
        let titles = [
            ("x [m]".to_string(), (cx, cz - half, cy + half * 1.15)),
            ("y [m]".to_string(), (cx + half * 1.15, cz - half, cy)),
            ("z [m]".to_string(), (cx + half, cz + half * 1.05, cy - half)),
        ];
        chart.draw_series(titles.into_iter().map(|(t, p)| Text::new(t, p, font.clone()))).map_err(&e)?;
        for (k, pose) in poses.iter().enumerate() {
            let col = color(k).mix(0.8);
            chart.draw_series(LineSeries::new(pose.iter().map(map), col.stroke_width(4))).map_err(&e)?;
            chart.draw_series(pose.iter().map(|p| Circle::new(map(p), 4, BLACK.filled()))).map_err(&e)?;
        }
        legend(&mut chart, file, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}
