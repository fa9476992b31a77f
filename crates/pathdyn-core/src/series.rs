//! Per-grid-point vectors stored flat.

/// `N` vectors of `n` numbers (one per joint), one after another: row `i` is
/// the vector at grid point `i`. A flat layout keeps the hot loops free of
/// per-point allocation and walks memory in order.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSeries {
    n: usize,
    data: Vec<f64>,
}

impl JointSeries {
    /// `points` rows of `n` zeros.
    pub fn zeros(points: usize, n: usize) -> Self {
        Self { n, data: vec![0.0; points * n] }
    }

    /// From flat row-major data; `data.len()` must be a multiple of `n`.
    pub fn from_flat(n: usize, data: Vec<f64>) -> Self {
        assert!(n > 0 && data.len().is_multiple_of(n), "flat data does not split into rows of {n}");
        Self { n, data }
    }

    /// Number of grid points (rows).
    pub fn len(&self) -> usize {
        self.data.len().checked_div(self.n).unwrap_or(0)
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Number of joints (columns).
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The vector at grid point `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.n..(i + 1) * self.n]
    }

    /// The vector at grid point `i`, mutable.
    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        &mut self.data[i * self.n..(i + 1) * self.n]
    }

    /// All rows in order.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = &[f64]> {
        self.data.chunks_exact(self.n.max(1))
    }

    /// The flat data, row-major.
    pub fn as_flat(&self) -> &[f64] {
        &self.data
    }

    /// Rows as nested vectors (for output).
    pub fn to_nested(&self) -> Vec<Vec<f64>> {
        self.rows().map(|r| r.to_vec()).collect()
    }
}
