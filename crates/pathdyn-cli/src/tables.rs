//! The CSV inputs of the problem format: joint waypoints `s,<joint...>`,
//! tip points `x,y,z`, and check profiles `s,sd`. Errors name the file, the
//! line and the column.

use std::fmt;
use std::path::{Path, PathBuf};

/// What is wrong in a CSV file, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct TableError {
    /// The CSV file.
    pub file: PathBuf,
    /// 1-based line, where known.
    pub line: Option<u64>,
    /// 1-based column and its header name, where known.
    pub column: Option<(usize, String)>,
    /// What is wrong.
    pub reason: String,
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ": line {line}")?;
        }
        if let Some((c, name)) = &self.column {
            write!(f, ", column {c} (`{name}`)")?;
        }
        write!(f, ": {}", self.reason)
    }
}

impl std::error::Error for TableError {}

/// Joint waypoints: `s` strictly increasing and one column per joint.
#[derive(Clone, Debug, PartialEq)]
pub struct JointTable {
    /// Column names after `s` (joint names as the file gives them).
    pub names: Vec<String>,
    /// The path coordinate at each row.
    pub s: Vec<f64>,
    /// Joint positions, one row per waypoint.
    pub q: Vec<Vec<f64>>,
}

impl JointTable {
    /// Number of joint columns.
    pub fn dof(&self) -> usize {
        self.names.len()
    }
}

/// A motion to check: `s` strictly increasing, `sd >= 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedProfile {
    /// Path coordinate.
    pub s: Vec<f64>,
    /// Path speed.
    pub sd: Vec<f64>,
}

/// A table of finite numbers with its header.
struct Numbers {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
    /// line of each row
    lines: Vec<u64>,
}

fn read_numbers(file: &Path, expect: Option<&[&str]>, min_columns: usize) -> Result<Numbers, TableError> {
    let err = |line: Option<u64>, column: Option<(usize, String)>, reason: String| TableError {
        file: file.to_path_buf(),
        line,
        column,
        reason,
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_path(file)
        .map_err(|e| err(None, None, format!("cannot read: {e}")))?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| err(Some(1), None, format!("cannot read the header: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    if header.iter().all(|h| h.is_empty()) {
        return Err(err(Some(1), None, "is empty or has no header line".into()));
    }
    if let Some(want) = expect {
        if header != want {
            return Err(err(
                Some(1),
                None,
                format!("the header must be `{}`, not `{}`", want.join(","), header.join(",")),
            ));
        }
    }
    if header.len() < min_columns {
        return Err(err(
            Some(1),
            None,
            format!("needs at least {min_columns} columns, the header has {}", header.len()),
        ));
    }
    for (i, h) in header.iter().enumerate() {
        if h.is_empty() {
            return Err(err(Some(1), Some((i + 1, String::new())), "the header has an empty column name".into()));
        }
        if header[..i].contains(h) {
            return Err(err(Some(1), Some((i + 1, h.clone())), "the column name appears twice".into()));
        }
        if i > 0 && h.parse::<f64>().is_ok() {
            return Err(err(
                Some(1),
                Some((i + 1, h.clone())),
                "looks like a number: the header line is missing".into(),
            ));
        }
    }
    let mut rows = Vec::new();
    let mut lines = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line());
            err(line, None, format!("cannot read: {e}"))
        })?;
        let line = record.position().map_or(0, |p| p.line());
        if record.len() == 1 && record.get(0) == Some("") {
            continue; // a blank line
        }
        if record.len() != header.len() {
            return Err(err(
                Some(line),
                None,
                format!("has {} columns, the header has {}", record.len(), header.len()),
            ));
        }
        let mut row = Vec::with_capacity(header.len());
        for (c, field) in record.iter().enumerate() {
            let col = Some((c + 1, header[c].clone()));
            let v: f64 =
                field.parse().map_err(|_| err(Some(line), col.clone(), format!("`{field}` is not a number")))?;
            if !v.is_finite() {
                return Err(err(Some(line), col, format!("must be a finite number, not `{field}`")));
            }
            row.push(v);
        }
        rows.push(row);
        lines.push(line);
    }
    if rows.len() < 2 {
        return Err(err(None, None, format!("needs at least 2 data rows, has {}", rows.len())));
    }
    Ok(Numbers { header, rows, lines })
}

fn strictly_increasing(file: &Path, t: &Numbers) -> Result<(), TableError> {
    for k in 1..t.rows.len() {
        if t.rows[k][0] <= t.rows[k - 1][0] {
            return Err(TableError {
                file: file.to_path_buf(),
                line: Some(t.lines[k]),
                column: Some((1, t.header[0].clone())),
                reason: format!(
                    "s must increase strictly: {} follows {} (line {})",
                    t.rows[k][0],
                    t.rows[k - 1][0],
                    t.lines[k - 1]
                ),
            });
        }
    }
    Ok(())
}

/// Joint waypoints: header `s,<one column per joint>`.
pub fn read_joint_waypoints(file: &Path) -> Result<JointTable, TableError> {
    let t = read_numbers(file, None, 2)?;
    if t.header[0] != "s" {
        return Err(TableError {
            file: file.to_path_buf(),
            line: Some(1),
            column: Some((1, t.header[0].clone())),
            reason: "the first column must be `s` (header `s,<one column per joint>`)".into(),
        });
    }
    strictly_increasing(file, &t)?;
    let names = t.header[1..].to_vec();
    let s = t.rows.iter().map(|r| r[0]).collect();
    let q = t.rows.into_iter().map(|r| r[1..].to_vec()).collect();
    Ok(JointTable { names, s, q })
}

/// Tip points: header `x,y,z`; consecutive points must differ (the spline
/// runs over cumulative chord length).
pub fn read_points(file: &Path) -> Result<Vec<[f64; 3]>, TableError> {
    let t = read_numbers(file, Some(&["x", "y", "z"]), 3)?;
    let points: Vec<[f64; 3]> = t.rows.iter().map(|r| [r[0], r[1], r[2]]).collect();
    for k in 1..points.len() {
        if points[k] == points[k - 1] {
            return Err(TableError {
                file: file.to_path_buf(),
                line: Some(t.lines[k]),
                column: None,
                reason: format!("repeats the point of line {}: consecutive points must differ", t.lines[k - 1]),
            });
        }
    }
    Ok(points)
}

/// A profile to check: header `s,sd`, s strictly increasing, sd >= 0.
pub fn read_profile(file: &Path) -> Result<SpeedProfile, TableError> {
    let t = read_numbers(file, Some(&["s", "sd"]), 2)?;
    strictly_increasing(file, &t)?;
    for (k, r) in t.rows.iter().enumerate() {
        if r[1] < 0.0 {
            return Err(TableError {
                file: file.to_path_buf(),
                line: Some(t.lines[k]),
                column: Some((2, "sd".into())),
                reason: format!("the path speed must be >= 0, not {}", r[1]),
            });
        }
    }
    Ok(SpeedProfile { s: t.rows.iter().map(|r| r[0]).collect(), sd: t.rows.iter().map(|r| r[1]).collect() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn file(text: &str) -> tempfile::NamedTempFile {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        f.write_all(text.as_bytes()).unwrap();
        f
    }

    #[test]
    fn waypoints_are_read_by_row() {
        let f = file("s,a,b\n0,1,2\n0.5, 3 ,4\n1,5,6\n");
        let t = read_joint_waypoints(f.path()).unwrap();
        assert_eq!(t.names, vec!["a", "b"]);
        assert_eq!(t.s, vec![0.0, 0.5, 1.0]);
        assert_eq!(t.q[1], vec![3.0, 4.0]);
    }

    #[test]
    fn errors_name_line_and_column() {
        let f = file("s,a,b\n0,1,2\n1,nan,4\n");
        let e = read_joint_waypoints(f.path()).unwrap_err();
        assert_eq!((e.line, e.column.clone()), (Some(3), Some((2, "a".to_string()))));
        let f = file("s,a,b\n0,1,2\n0,3,4\n");
        let e = read_joint_waypoints(f.path()).unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.reason.contains("increase strictly"));
        let f = file("s,a,b\n0,1,2\n1,3\n");
        let e = read_joint_waypoints(f.path()).unwrap_err();
        assert!(e.reason.contains("has 2 columns"), "{e}");
        let f = file("0,1,2\n1,3,4\n2,3,4\n");
        assert!(read_joint_waypoints(f.path()).unwrap_err().to_string().contains("header"));
    }

    #[test]
    fn profile_rejects_negative_speed() {
        let f = file("s,sd\n0,0\n1,-0.1\n");
        let e = read_profile(f.path()).unwrap_err();
        assert_eq!(e.column, Some((2, "sd".to_string())));
        let f = file("s,sd\n0,0\n1,0.5\n");
        assert_eq!(read_profile(f.path()).unwrap().sd, vec![0.0, 0.5]);
    }
}
