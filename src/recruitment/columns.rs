//! The reduced matrix by columns, without its zeros.
//!
//! The dual Newton refinement and the feasibility polish work muscle by
//! muscle: `g = M' y` is one dot product per column, the equations
//! `M_F u_F(y)` and the residual `b - M u` add one column per muscle, and the
//! Jacobian `M_F D M_F'` and Gram matrix `M W M'` add one weighted outer
//! product per muscle. A muscle spans few of a model's coordinates (on the
//! built-in trunk with its shoulder girdle a column has about 6 nonzeros of 29
//! rows), so the dense row-major walks cost five to twenty times the work and
//! jump `n_cols` entries per step. A general sparse crate (or clarabel's own
//! `CscMatrix`) has the storage but not these fused kernels into a small dense
//! lower triangle; they are a few lines each, written here.

/// Column-compressed nonzeros of a dense row-major `n_rows x n_cols` matrix;
/// the row indices of each column increase.
#[derive(Debug, Default, Clone)]
pub(super) struct Columns {
    n_rows: usize,
    /// Column `k` is `rows[start[k]..start[k + 1]]`, `values[..]` alike.
    start: Vec<usize>,
    rows: Vec<usize>,
    values: Vec<f64>,
    /// `fill_from_rows`: the next free slot of each column.
    next: Vec<usize>,
    /// The row structure `fill_from_rows` last sorted (`row_start`, `cols`)
    /// and each of its entries' slot: the same structure again (a held
    /// pose, or a moving one whose nonzeros stay) only scatters the values.
    from_start: Vec<usize>,
    from_cols: Vec<usize>,
    slot: Vec<usize>,
}

impl Columns {
    /// Refills the buffers from the dense row-major `matrix`, keeping every
    /// entry that is not exactly zero.
    #[cfg(test)]
    pub fn fill_from_dense(&mut self, matrix: &[f64], n_rows: usize, n_cols: usize) {
        self.from_start.clear();
        self.n_rows = n_rows;
        self.start.clear();
        self.rows.clear();
        self.values.clear();
        self.start.push(0);
        for k in 0..n_cols {
            for a in 0..n_rows {
                let value = matrix.get(a * n_cols + k).copied().unwrap_or(0.0);
                if value != 0.0 {
                    self.rows.push(a);
                    self.values.push(value);
                }
            }
            self.start.push(self.rows.len());
        }
    }

    /// Refills the buffers from the same matrix by rows: row `a`'s columns
    /// are `cols[row_start[a]..row_start[a + 1]]`, with `values` alike
    /// (a counting sort, so each column's rows increase).
    pub fn fill_from_rows(
        &mut self,
        n_rows: usize,
        n_cols: usize,
        row_start: &[usize],
        cols: &[usize],
        values: &[f64],
    ) {
        if self.n_rows == n_rows
            && self.n_cols() == n_cols
            && !self.from_start.is_empty()
            && self.from_start == row_start
            && self.from_cols == cols
            && values.len() == cols.len()
        {
            for (&slot, &value) in self.slot.iter().zip(values) {
                self.values[slot] = value;
            }
            return;
        }
        self.n_rows = n_rows;
        self.start.clear();
        self.start.resize(n_cols + 1, 0);
        for &k in cols {
            self.start[k + 1] += 1;
        }
        for k in 0..n_cols {
            self.start[k + 1] += self.start[k];
        }
        let nnz = cols.len();
        self.rows.clear();
        self.rows.resize(nnz, 0);
        self.values.clear();
        self.values.resize(nnz, 0.0);
        self.next.clear();
        self.next.extend_from_slice(&self.start[..n_cols]);
        self.slot.clear();
        for a in 0..n_rows.min(row_start.len().saturating_sub(1)) {
            for entry in row_start[a]..row_start[a + 1] {
                let k = cols[entry];
                let slot = self.next[k];
                self.rows[slot] = a;
                self.values[slot] = values[entry];
                self.slot.push(slot);
                self.next[k] += 1;
            }
        }
        // Kept for the next call only when every entry has its slot (rows
        // beyond `n_rows` leave theirs unsorted).
        self.from_start.clear();
        self.from_cols.clear();
        if self.slot.len() == nnz && row_start.first() == Some(&0) {
            self.from_start.extend_from_slice(row_start);
            self.from_cols.extend_from_slice(cols);
        }
    }

    /// A dense row-major matrix by columns.
    #[cfg(test)]
    pub fn from_dense(matrix: &[f64], n_rows: usize, n_cols: usize) -> Self {
        let mut columns = Self::default();
        columns.fill_from_dense(matrix, n_rows, n_cols);
        columns
    }

    /// Rows of the matrix.
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// Columns of the matrix.
    pub fn n_cols(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// The column starts and row indices, and the values to overwrite in
    /// place (the structure stays).
    pub fn parts_mut(&mut self) -> (&[usize], &[usize], &mut [f64]) {
        (&self.start, &self.rows, &mut self.values)
    }

    /// The row indices and values of column `k`.
    #[inline]
    pub fn column(&self, k: usize) -> (&[usize], &[f64]) {
        let range = self.start[k]..self.start[k + 1];
        (&self.rows[range.clone()], &self.values[range])
    }

    /// `(M' y)_k`.
    #[inline]
    pub fn dot(&self, k: usize, y: &[f64]) -> f64 {
        let (rows, values) = self.column(k);
        dot(rows, values, y)
    }

    /// `(M' y)_k` (as `dot`), then `out += f((M' y)_k) M_k` (as
    /// `add_scaled`): Newton's evaluation, one call and one lookup of the
    /// column per free muscle.
    #[inline]
    pub fn dot_then_add(
        &self,
        k: usize,
        y: &[f64],
        f: impl FnOnce(f64) -> f64,
        out: &mut [f64],
    ) -> f64 {
        let (rows, values) = self.column(k);
        let g = dot(rows, values, y);
        add_scaled(rows, values, f(g), out);
        g
    }

    /// `out += alpha * M_k` (column `k`).
    #[inline]
    pub fn add_scaled(&self, k: usize, alpha: f64, out: &mut [f64]) {
        let (rows, values) = self.column(k);
        add_scaled(rows, values, alpha, out);
    }

    /// Adds `weight * M_k M_k'` to the lower triangle of the dense row-major
    /// `n_rows x n_rows` matrix `out` (see `mirror_lower`).
    #[inline]
    pub fn add_outer_lower(&self, k: usize, weight: f64, out: &mut [f64]) {
        let n = self.n_rows;
        let (rows, values) = self.column(k);
        for (i, (&a, &v_a)) in rows.iter().zip(values).enumerate() {
            let w_a = weight * v_a;
            let row = &mut out[a * n..a * n + n];
            for (&b, &v_b) in rows[..=i].iter().zip(&values[..=i]) {
                row[b] += w_a * v_b;
            }
        }
    }
}

/// `sum_a values_a y[rows_a]`: a column's product with `y`.
#[inline]
fn dot(rows: &[usize], values: &[f64], y: &[f64]) -> f64 {
    rows.iter().zip(values).map(|(&a, v)| v * y[a]).sum()
}

/// `out[rows_a] += alpha values_a`: a column, scaled, added to `out`.
#[inline]
fn add_scaled(rows: &[usize], values: &[f64], alpha: f64, out: &mut [f64]) {
    for (&a, v) in rows.iter().zip(values) {
        out[a] += alpha * v;
    }
}

/// Copies the lower triangle of the dense row-major `n x n` matrix onto its
/// upper triangle.
pub(super) fn mirror_lower(matrix: &mut [f64], n: usize) {
    for a in 0..n {
        for b in 0..a {
            matrix[b * n + a] = matrix[a * n + b];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The column kernels equal the dense products they replace (exactly:
    /// one product per entry, summed in row order, on small integers).
    #[test]
    fn column_kernels_equal_the_dense_products() {
        // 3 x 4 with zeros.
        let m = [1.0, 0.0, 2.0, 0.0, 0.0, 3.0, -1.0, 0.0, 4.0, 0.0, 0.0, 5.0];
        let c = Columns::from_dense(&m, 3, 4);
        assert_eq!((c.n_rows(), c.n_cols()), (3, 4));
        assert_eq!(c.column(2), (&[0, 1][..], &[2.0, -1.0][..]));
        let y = [1.0, 2.0, 3.0];
        for k in 0..4 {
            let dense: f64 = (0..3).map(|a| m[a * 4 + k] * y[a]).sum();
            assert_eq!(c.dot(k, &y), dense);
        }
        let mut out = [0.0; 3];
        c.add_scaled(0, 2.0, &mut out);
        assert_eq!(out, [2.0, 0.0, 8.0]);
        let w = [1.0, 2.0, 3.0, 4.0];
        let mut gram = [0.0; 9];
        for (k, &weight) in w.iter().enumerate() {
            c.add_outer_lower(k, weight, &mut gram);
        }
        mirror_lower(&mut gram, 3);
        // The same matrix by rows gives the same columns.
        let mut by_rows = Columns::default();
        by_rows.fill_from_rows(
            3,
            4,
            &[0, 2, 4, 6],
            &[0, 2, 1, 2, 0, 3],
            &[1.0, 2.0, 3.0, -1.0, 4.0, 5.0],
        );
        for k in 0..4 {
            assert_eq!(by_rows.column(k), c.column(k), "column {k}");
        }
        for a in 0..3 {
            for b in 0..3 {
                let dense: f64 = (0..4).map(|k| m[a * 4 + k] * m[b * 4 + k] * w[k]).sum();
                assert_eq!(gram[a * 3 + b], dense, "({a}, {b})");
            }
        }
    }

    /// Refilling with the same structure scatters the new values into the
    /// kept slots; another structure of the same size is sorted afresh:
    /// both equal a fresh fill.
    #[test]
    fn refills_equal_fresh_fills() {
        let fresh = |start: &[usize], cols: &[usize], values: &[f64]| {
            let mut c = Columns::default();
            c.fill_from_rows(3, 4, start, cols, values);
            c
        };
        let start = [0, 2, 4, 6];
        let cols = [0, 2, 1, 2, 0, 3];
        let mut kept = Columns::default();
        kept.fill_from_rows(3, 4, &start, &cols, &[1.0, 2.0, 3.0, -1.0, 4.0, 5.0]);
        let values = [7.0, -2.0, 0.5, 9.0, -4.0, 1.5];
        kept.fill_from_rows(3, 4, &start, &cols, &values);
        let want = fresh(&start, &cols, &values);
        let other_cols = [1, 3, 0, 2, 1, 2];
        let mut moved = kept.clone();
        moved.fill_from_rows(3, 4, &start, &other_cols, &values);
        let want_moved = fresh(&start, &other_cols, &values);
        for k in 0..4 {
            assert_eq!(kept.column(k), want.column(k), "column {k}");
            assert_eq!(moved.column(k), want_moved.column(k), "moved column {k}");
        }
        assert_ne!(moved.column(3), want.column(3));
    }
}
