//! Reduction of a recruitment problem to the part the optimiser must see, and
//! the row-wise infeasibility checks that can name a coordinate without a solver.
//!
//! - Muscles with no moment arm above `moment_arm_zero_m` get zero force.
//! - An unloaded coordinate whose remaining moment arms all have one sign
//!   forces those muscles to zero force (`sum C_ji f_i = 0` with `f >= 0`);
//!   this is repeated until nothing changes, because it can leave other rows
//!   one-signed. Removing them keeps a strictly feasible interior for the
//!   interior-point solver.
//! - A loaded coordinate with no free muscle, or whose free muscles all pull
//!   the wrong way, or (upper bound on) whose muscles at full strength cannot
//!   supply the load, is reported as `Unbalanceable`.
//!
//! Minimum activations `a_min` (when on) shift the variables: `f = a_min N +
//! g` with `g >= 0`, so the reduction and its checks see the load that is
//! left once every muscle pulls with its floor force, `r' = r - C (a_min N)`.
//! A muscle dropped here keeps its floor force; an unloaded row of `r'`
//! whose muscles pull one way keeps them at the floor; a row of `r'` no free
//! muscle can supply is reported with the floor torques in the message. Only
//! the criterion sees the shift (`Reduction::lower`): it is evaluated at the
//! activity `lower + u`.
//!
//! The rest is scaled for conditioning: variables are activities `u = f / N`,
//! every equilibrium row of `C diag(N)` is divided by its norm and the loads
//! are scaled to unit norm. The polynomial and min/max criteria are positively
//! homogeneous, so the solution for the unit load times the load norm is the
//! solution for the real load (with the upper bound, the bound is scaled too).

use super::columns::Columns;
use super::error::RecruitmentError;
use super::options::RecruitmentOptions;
use super::problem::RecruitmentProblem;

/// Whether the problem needs the optimiser.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Outcome {
    /// `r = 0`: all forces are zero.
    NoLoad,
    /// The reduced, scaled problem is in the `Reduction` buffers.
    Reduced,
}

/// How much of the last problem's moment arms a new one keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kept {
    /// Every value, to the bit.
    Values,
    /// Every value's class (`arm_class`).
    Classes,
    /// The classes but for signs (a moment arm that passed through zero
    /// within the step): the structure stays, the decisions may not.
    Structure,
    /// Not the structure.
    Nothing,
}

/// What the caller knows of a problem's moment arms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Arms {
    /// Nothing: they are compared with the last call's.
    Unknown,
    /// They are the last call's, value for value (the caller holds them
    /// unchanged: a held pose), so they are not compared again.
    Unchanged,
}

/// Buffers of the reduced problem, reused between calls.
#[derive(Debug, Default, Clone)]
pub(super) struct Reduction {
    /// `|C_ji| > moment_arm_zero_m`, row-major like `C`.
    nonzero: Vec<bool>,
    /// Row `j`'s muscles with `nonzero` are `row_muscles[row_start[j]..row_start[j + 1]]`
    /// (a muscle spans few coordinates: the loops below walk these lists).
    row_start: Vec<usize>,
    row_muscles: Vec<usize>,
    /// Per muscle: its column in the reduced problem, if free.
    col_index: Vec<usize>,
    /// Per entry of the reduced matrix by rows: the reduced column and value
    /// (`row_start` alike, filled in `build_scaled`).
    scaled_start: Vec<usize>,
    scaled_cols: Vec<usize>,
    scaled_values: Vec<f64>,
    /// The coordinate is loaded (`|r_j|` above the zero-load threshold).
    loaded: Vec<bool>,
    /// The muscle may carry force.
    col_free: Vec<bool>,
    /// For a muscle forced to zero: the unloaded coordinate that forced it.
    forced_by: Vec<Option<usize>>,
    /// The coordinate is an equilibrium row of the reduced problem.
    row_active: Vec<bool>,
    /// Indices of the free muscles (columns of the reduced problem).
    pub free_cols: Vec<usize>,
    /// Indices of the active coordinates (rows of the reduced problem).
    pub active_rows: Vec<usize>,
    /// Per active row: `1 / ||(C diag N)_j||` over the free muscles.
    pub row_scale: Vec<f64>,
    /// Scaled `C diag(N)`, dense row-major `active_rows x free_cols`, and
    /// its sparsity (entry counts as structurally nonzero): filled by
    /// `fill_dense` for the interior-point solver, which alone reads them (a
    /// warm-started step does not need the dense copy).
    pub matrix: Vec<f64>,
    pub pattern: Vec<bool>,
    /// `matrix` and `pattern` hold this reduction's numbers.
    dense_ready: bool,
    /// The moment arms, muscle count and zero threshold `nonzero`,
    /// `row_start` and `row_muscles` were made from: a simulation step with
    /// the same pose (an isometric trial) reuses them instead of scanning
    /// the dense `C`.
    /// (The bits of the moment arms: compared as integers, which vectorise.)
    structure_of: Vec<u64>,
    structure_n_m: usize,
    structure_zero_m: f64,
    /// Per row, the muscles with a moment arm other than exactly zero
    /// (`all_start` alike): the floor torques sum over these.
    all_start: Vec<usize>,
    all_muscles: Vec<usize>,
    /// The same by muscles: muscle `i`'s rows, each with the index of its
    /// moment arm in `C`, are `muscle_rows[muscle_start[i]..muscle_start[i +
    /// 1]]`, the rows increasing (`muscle_next`: the counting sort's next
    /// free place).
    muscle_start: Vec<usize>,
    muscle_rows: Vec<(usize, usize)>,
    muscle_next: Vec<usize>,
    /// The nonzeros of `matrix` by columns (the refinement and polish).
    pub columns: Columns,
    /// Per moment arm: its class (see `arm_class`), what the structure and
    /// the decisions below read of it; `new_classes` is the next problem's.
    classes: Vec<u64>,
    new_classes: Vec<u64>,
    /// Which rows and columns the last successful reduction kept, and for
    /// which loads: which rows were loaded and with which sign (and
    /// `zero_load_rel`). A step whose moment arms keep their classes and
    /// whose loads keep those (an isometric trial, most steps of a dynamic
    /// one) keeps them and rescales the kept columns (`rescale`).
    decided: bool,
    decided_positive: Vec<bool>,
    decided_loaded: Vec<bool>,
    decided_zero_rel: f64,
    /// The decisions (`col_free`, `row_active`) `columns` was built from,
    /// while `columns_built`: new decisions equal to them keep the columns'
    /// structure (the rescaling path).
    built_col_free: Vec<bool>,
    built_row_active: Vec<bool>,
    columns_built: bool,
    /// Per nonzero of `columns` (its slots): the index of the moment arm it
    /// scales in `C`, made at the first rescale after a full build; and per
    /// active row the sums `rescale` takes its norms from.
    slot_arm: Vec<usize>,
    slot_arm_ready: bool,
    /// Per slot: the moment arm at `slot_arm`, gathered at the first rescale
    /// after the moment arms or the slots change (emptied then), so once
    /// while the moment arms stay.
    column_arms: Vec<f64>,
    /// Per free column, its muscle's strength (the rescale's).
    column_strengths: Vec<f64>,
    row_squares: Vec<f64>,
    /// Scaled loads, unit 2-norm, one per active row.
    pub load: Vec<f64>,
    /// The 2-norm of the row-scaled loads: activities of the reduced problem
    /// times this are the real activities.
    pub load_scale: f64,
    /// Per muscle: the minimum activation applied (0 for all when off).
    pub min_activity: Vec<f64>,
    /// Per coordinate: the torque of the muscles' floor forces, `C (a_min N)`.
    floor_torque: Vec<f64>,
    /// Per coordinate: `r - floor_torque`, the load left for the optimiser.
    shifted: Vec<f64>,
    /// Per free muscle: its minimum activation in the reduced problem's units
    /// (`a_min / load_scale`): the criterion is evaluated at `lower + u`.
    pub lower: Vec<f64>,
}

impl Reduction {
    /// Reduces and scales `problem` (already validated) into the buffers;
    /// `arms`: whether its moment arms are the last call's.
    pub fn reduce(
        &mut self,
        problem: &RecruitmentProblem,
        options: &RecruitmentOptions,
        arms: Arms,
    ) -> Result<Outcome, RecruitmentError> {
        let n_m = problem.n_muscles();
        self.min_activity.clear();
        if options.min_activation && problem.min_activities.len() == n_m {
            self.min_activity.extend_from_slice(problem.min_activities);
        } else {
            self.min_activity.resize(n_m, 0.0);
        }
        let kept = self.update_structure(problem, options.moment_arm_zero_m, arms)?;
        self.floor_torque.clear();
        self.shifted.clear();
        if self.min_activity.iter().all(|&a| a == 0.0) {
            // No floor forces: the sums below are all empty.
            let none: f64 = std::iter::empty::<f64>().sum();
            self.floor_torque.resize(problem.required_n_m.len(), none);
            self.shifted
                .extend(problem.required_n_m.iter().map(|&r_j| r_j - none));
        } else {
            self.fill_floor_torques(problem);
        }
        let shifted = std::mem::take(&mut self.shifted);
        let outcome = self.reduce_shifted(problem, options, &shifted, kept);
        self.shifted = shifted;
        outcome
    }

    /// The floor torques `C (a_min N)` and the loads left after them.
    fn fill_floor_torques(&mut self, problem: &RecruitmentProblem) {
        let n_m = problem.n_muscles();
        let c = problem.moment_arms_m;
        let strengths = problem.strengths_n;
        for (j, &r_j) in problem.required_n_m.iter().enumerate() {
            // Exactly zero moment arms add nothing: the sum is the dense
            // row's, term for term.
            let floor: f64 = self
                .row_entries(j)
                .iter()
                .filter(|&&i| self.min_activity[i] != 0.0)
                .map(|&i| c[j * n_m + i] * strengths[i] * self.min_activity[i])
                .sum();
            self.floor_torque.push(floor);
            self.shifted.push(r_j - floor);
        }
    }

    /// `reduce` for the load `r` left after the floor forces; `kept`: what
    /// the moment arms keep of the last call's.
    fn reduce_shifted(
        &mut self,
        problem: &RecruitmentProblem,
        options: &RecruitmentOptions,
        r: &[f64],
        kept: Kept,
    ) -> Result<Outcome, RecruitmentError> {
        self.lower.clear();
        let max_abs_load = r.iter().fold(0.0_f64, |acc, v| acc.max(v.abs()));
        if max_abs_load == 0.0 {
            return Ok(Outcome::NoLoad);
        }
        // Which rows and muscles stay depends on the moment arms' signs and
        // structure and on which rows are loaded, not on the strengths: the
        // same structure and loads keep the last decisions.
        let zero_load = options.zero_load_rel * max_abs_load;
        let decided = std::mem::take(&mut self.decided)
            && matches!(kept, Kept::Values | Kept::Classes)
            && self.decided_zero_rel == options.zero_load_rel
            && self.decided_loaded.len() == r.len()
            && r.iter()
                .zip(self.decided_loaded.iter().zip(&self.decided_positive))
                .all(|(&r_j, (&loaded, &positive))| {
                    (r_j.abs() > zero_load) == loaded && (r_j > 0.0) == positive
                });
        if !decided {
            self.decide(problem, options, r, max_abs_load)?;
        }
        if options.upper_bound {
            self.check_capacities(problem, r)?;
        }
        // New decisions that come out as the columns' own (a load or a
        // moment arm changed sign, but no row or muscle left or joined)
        // keep the columns too.
        let columns_fit = self.columns_built
            && kept != Kept::Nothing
            && (decided
                || (self.col_free == self.built_col_free
                    && self.row_active == self.built_row_active));
        if !(columns_fit && self.rescale(problem, r, max_abs_load)) {
            self.build_scaled(problem, r, max_abs_load)?;
        }
        let scale = self.load_scale;
        self.lower
            .extend(self.free_cols.iter().map(|&i| self.min_activity[i] / scale));
        self.decided = true;
        self.decided_zero_rel = options.zero_load_rel;
        self.decided_loaded.clone_from(&self.loaded);
        self.decided_positive.clear();
        self.decided_positive.extend(r.iter().map(|&r_j| r_j > 0.0));
        Ok(Outcome::Reduced)
    }

    /// The rows and muscles the reduced problem keeps (`col_free`,
    /// `row_active`, `forced_by`), or the error of a row no muscle can
    /// balance.
    fn decide(
        &mut self,
        problem: &RecruitmentProblem,
        options: &RecruitmentOptions,
        r: &[f64],
        max_abs_load: f64,
    ) -> Result<(), RecruitmentError> {
        let n_c = problem.n_coordinates();
        let n_m = problem.n_muscles();
        let c = problem.moment_arms_m;
        let zero_load = options.zero_load_rel * max_abs_load;
        self.col_free.clear();
        self.col_free.resize(n_m, false);
        for &i in &self.row_muscles {
            self.col_free[i] = true;
        }
        self.loaded.clear();
        self.loaded.extend(r.iter().map(|v| v.abs() > zero_load));
        self.forced_by.clear();
        self.forced_by.resize(n_m, None);
        self.row_active.clear();
        self.row_active.resize(n_c, true);

        loop {
            let mut changed = false;
            for (j, &r_j) in r.iter().enumerate() {
                if !self.row_active[j] {
                    continue;
                }
                let (pos, neg) = self.sign_counts(c, n_m, j);
                if !self.loaded[j] {
                    if pos == 0 || neg == 0 {
                        self.row_active[j] = false;
                        for &i in &self.row_muscles[self.row_start[j]..self.row_start[j + 1]] {
                            if self.col_free[i] {
                                self.col_free[i] = false;
                                self.forced_by[i] = Some(j);
                                changed = true;
                            }
                        }
                    }
                } else if pos + neg == 0 || (r_j > 0.0 && pos == 0) || (r_j < 0.0 && neg == 0) {
                    return Err(self.row_error(problem, j, r_j, pos, neg));
                }
            }
            if !changed {
                return Ok(());
            }
        }
    }

    /// With the upper bound on: the error of a loaded row whose muscles at
    /// full strength cannot supply its load.
    fn check_capacities(
        &self,
        problem: &RecruitmentProblem,
        r: &[f64],
    ) -> Result<(), RecruitmentError> {
        let n_c = problem.n_coordinates();
        let n_m = problem.n_muscles();
        let c = problem.moment_arms_m;
        let strengths = problem.strengths_n;
        for j in (0..n_c).filter(|&j| self.row_active[j] && self.loaded[j]) {
            let mut capacity_pos = 0.0;
            let mut capacity_neg = 0.0;
            let muscles = &self.row_muscles[self.row_start[j]..self.row_start[j + 1]];
            for &i in muscles.iter().filter(|&&i| self.col_free[i]) {
                let torque = c[j * n_m + i] * strengths[i] * (1.0 - self.min_activity[i]);
                if torque > 0.0 {
                    capacity_pos += torque;
                } else {
                    capacity_neg += torque;
                }
            }
            let capacity = if r[j] > 0.0 {
                capacity_pos
            } else {
                capacity_neg
            };
            if r[j].abs() > capacity.abs() {
                let detail = format!(
                        "with forces bounded by the strengths (upper bound on), the muscles spanning it can supply at most {capacity} N m{}",
                        self.floor_note(j)
                    );
                return Err(RecruitmentError::Unbalanceable {
                    coordinate: problem.coordinate_names[j].clone(),
                    required_n_m: problem.required_n_m[j],
                    detail,
                });
            }
        }
        Ok(())
    }

    /// The nonzero structure of the problem's `C` (`n_coordinates x n_m`,
    /// row-major), made again only when the classes of `C`'s values, its
    /// shape or the threshold changed since the last call; a new `C` is
    /// checked for finiteness first (`RecruitmentProblem::validate` less
    /// what the caller checked). Returns how much of the last one it kept.
    /// Moment arms the caller knows `Unchanged` are not compared (on the
    /// trunk, 8 700 values: a twentieth of a held pose's step) when the last
    /// call left a structure of their size.
    fn update_structure(
        &mut self,
        problem: &RecruitmentProblem,
        zero_m: f64,
        arms: Arms,
    ) -> Result<Kept, RecruitmentError> {
        let (c, n_m) = (problem.moment_arms_m, problem.n_muscles());
        let same_shape = self.structure_zero_m == zero_m
            && self.structure_n_m == n_m
            && !self.row_start.is_empty();
        let same_values = match arms {
            Arms::Unchanged => c.len() == self.structure_of.len(),
            Arms::Unknown => same_bits(c, &self.structure_of),
        };
        if same_shape && same_values {
            debug_assert!(same_bits(c, &self.structure_of), "moment arms changed");
            return Ok(Kept::Values);
        }
        let all_finite = classify(c, zero_m, &mut self.structure_of, &mut self.new_classes);
        // Forgotten until the new one is made: a failed check leaves no
        // structure to match the next problem against.
        if !all_finite {
            self.row_start.clear();
            self.structure_of.clear();
            problem.validate_moment_arms()?;
        }
        // The arms gathered for the last rescale are another matrix's.
        self.column_arms.clear();
        std::mem::swap(&mut self.classes, &mut self.new_classes);
        if same_shape && self.classes == self.new_classes {
            return Ok(Kept::Classes);
        }
        // Positive and negative (2 and 3) alike: the same entries.
        if same_shape
            && self.classes.len() == self.new_classes.len()
            && self
                .classes
                .iter()
                .zip(&self.new_classes)
                .all(|(a, b)| (*a).min(2) == (*b).min(2))
        {
            return Ok(Kept::Structure);
        }
        self.columns_built = false;
        self.structure_n_m = n_m;
        self.structure_zero_m = zero_m;
        self.nonzero.clear();
        self.nonzero.extend(c.iter().map(|v| v.abs() > zero_m));
        self.row_start.clear();
        self.row_muscles.clear();
        self.row_start.push(0);
        self.all_start.clear();
        self.all_muscles.clear();
        self.all_start.push(0);
        if n_m > 0 {
            for (row, nonzero) in c.chunks_exact(n_m).zip(self.nonzero.chunks_exact(n_m)) {
                for (i, (&c_ji, &nz)) in row.iter().zip(nonzero).enumerate() {
                    if nz {
                        self.row_muscles.push(i);
                    }
                    if c_ji != 0.0 {
                        self.all_muscles.push(i);
                    }
                }
                self.row_start.push(self.row_muscles.len());
                self.all_start.push(self.all_muscles.len());
            }
        }
        // The same entries by muscles (a counting sort), each muscle's
        // rows increasing.
        self.muscle_start.clear();
        self.muscle_start.resize(n_m + 1, 0);
        for &i in &self.all_muscles {
            self.muscle_start[i + 1] += 1;
        }
        for i in 0..n_m {
            self.muscle_start[i + 1] += self.muscle_start[i];
        }
        self.muscle_next.clear();
        self.muscle_next
            .extend_from_slice(&self.muscle_start[..n_m]);
        self.muscle_rows.clear();
        self.muscle_rows.resize(self.all_muscles.len(), (0, 0));
        for (j, entries) in self.all_start.windows(2).enumerate() {
            for &i in &self.all_muscles[entries[0]..entries[1]] {
                self.muscle_rows[self.muscle_next[i]] = (j, j * n_m + i);
                self.muscle_next[i] += 1;
            }
        }
        Ok(Kept::Nothing)
    }

    /// For messages about coordinate `j`: what the floor forces of the
    /// minimum activations take of its load (empty without them).
    pub(super) fn floor_note(&self, j: usize) -> String {
        let floor = self.floor_torque.get(j).copied().unwrap_or(0.0);
        if floor == 0.0 {
            return String::new();
        }
        format!(
            " (the muscles' minimum activations, which keep every muscle at or above its \
             floor force, supply {floor} N m there; --min-activation off, \
             RecruitmentOptions::min_activation false, drops them)"
        )
    }

    /// Counts the free muscles with positive and negative moment arms about `j`.
    fn sign_counts(&self, c: &[f64], n_m: usize, j: usize) -> (usize, usize) {
        let mut pos = 0;
        let mut neg = 0;
        for &i in &self.row_muscles[self.row_start[j]..self.row_start[j + 1]] {
            if self.col_free[i] {
                if c[j * n_m + i] > 0.0 {
                    pos += 1;
                } else {
                    neg += 1;
                }
            }
        }
        (pos, neg)
    }

    /// The error for a loaded row that no free muscle can balance.
    fn row_error(
        &self,
        problem: &RecruitmentProblem,
        j: usize,
        required: f64,
        pos: usize,
        neg: usize,
    ) -> RecruitmentError {
        let n_m = problem.n_muscles();
        let spanning: Vec<usize> = (0..n_m).filter(|&i| self.nonzero[j * n_m + i]).collect();
        let detail = if spanning.is_empty() {
            "no muscle has a moment arm about it".to_string()
        } else if pos + neg == 0 {
            let held: Vec<String> = spanning
                .iter()
                .map(|&i| {
                    let by = self
                        .forced_by
                        .get(i)
                        .copied()
                        .flatten()
                        .and_then(|k| problem.coordinate_names.get(k))
                        .map_or("?", String::as_str);
                    format!("{} (by {by})", problem.muscle_names[i])
                })
                .collect();
            format!(
                "every muscle spanning it must stay slack to keep an unloaded coordinate in equilibrium: {}",
                held.join(", ")
            )
        } else {
            let (needed, have) = if required > 0.0 {
                ("positive", "negative")
            } else {
                ("negative", "positive")
            };
            format!(
                "it needs a {needed} generalized force but all {} muscles that can act on it have {have} moment arms",
                pos + neg
            )
        };
        let floor = self.floor_note(j);
        let detail = if floor.is_empty() {
            detail
        } else {
            format!("{detail}: {required} N m remain to balance{floor}")
        };
        RecruitmentError::Unbalanceable {
            coordinate: problem.coordinate_names[j].clone(),
            required_n_m: problem.required_n_m[j],
            detail,
        }
    }

    /// Fills the scaled dense matrix, pattern and loads of the reduced
    /// problem. Norms are taken with max-abs scaling and the loads divided
    /// by the largest one first, so that loads and strengths anywhere in the
    /// floating-point range neither overflow nor underflow here.
    fn build_scaled(
        &mut self,
        problem: &RecruitmentProblem,
        r: &[f64],
        max_abs_load: f64,
    ) -> Result<(), RecruitmentError> {
        let n_m = problem.n_muscles();
        let n_c = problem.n_coordinates();
        let c = problem.moment_arms_m;
        let strengths = problem.strengths_n;
        self.columns_built = false;
        self.free_cols.clear();
        self.free_cols
            .extend((0..n_m).filter(|&i| self.col_free[i]));
        self.active_rows.clear();
        self.active_rows
            .extend((0..n_c).filter(|&j| self.row_active[j]));
        let n_u = self.free_cols.len();
        self.col_index.clear();
        self.col_index.resize(n_m, usize::MAX);
        for (k, &i) in self.free_cols.iter().enumerate() {
            self.col_index[i] = k;
        }
        self.scaled_start.clear();
        self.scaled_cols.clear();
        self.scaled_values.clear();
        self.scaled_start.push(0);
        self.row_scale.clear();
        self.load.clear();
        for &j in &self.active_rows {
            let start = self.scaled_values.len();
            for &i in &self.row_muscles[self.row_start[j]..self.row_start[j + 1]] {
                if !self.col_free[i] {
                    continue;
                }
                self.scaled_cols.push(self.col_index[i]);
                self.scaled_values.push(c[j * n_m + i] * strengths[i]);
            }
            // Every active row has at least one free nonzero entry (checked in
            // `reduce`), so the norm is positive, and finite unless a product
            // overflowed (the inputs are finite): then the first such product
            // is named.
            let scale = 1.0 / norm2(&self.scaled_values[start..]);
            if !(scale.is_finite() && scale > 0.0) {
                let row = &self.row_muscles[self.row_start[j]..self.row_start[j + 1]];
                let overflowed = row
                    .iter()
                    .filter(|&&i| self.col_free[i])
                    .map(|&i| (i, c[j * n_m + i] * strengths[i]))
                    .find(|(_, value)| !value.is_finite());
                if let Some((i, value)) = overflowed {
                    return Err(RecruitmentError::NonFinite {
                        what: format!(
                            "moment arm times strength of muscle {} about coordinate {}",
                            problem.muscle_names[i], problem.coordinate_names[j]
                        ),
                        value,
                    });
                }
            }
            for value in &mut self.scaled_values[start..] {
                *value *= scale;
            }
            self.scaled_start.push(self.scaled_values.len());
            self.row_scale.push(scale);
            self.load.push(r[j] / max_abs_load * scale);
        }
        let m_e = self.active_rows.len();
        self.columns.fill_from_rows(
            m_e,
            n_u,
            &self.scaled_start,
            &self.scaled_cols,
            &self.scaled_values,
        );
        self.slot_arm_ready = false;
        self.built_col_free.clone_from(&self.col_free);
        self.built_row_active.clone_from(&self.row_active);
        self.columns_built = true;
        // The rescaling path's buffers, made here where the full build
        // allocates anyway: a rescale allocates nothing.
        self.slot_arm.reserve(self.scaled_cols.len());
        self.column_arms.reserve(self.scaled_cols.len());
        self.column_strengths.reserve(n_u);
        self.row_squares.reserve(m_e);
        self.finish_scaling(problem, max_abs_load)
    }

    /// `build_scaled` for the rows and columns of the last one and new
    /// strengths: the kept columns' values are the moment arms times the
    /// strengths, scaled by the rows' norms. The squares are summed by
    /// columns, each row's in increasing column order as `build_scaled`
    /// sums them by rows, and the values then written once as `(arm *
    /// strength) * scale`, `build_scaled`'s product: the numbers are its own
    /// to the bit, without gathering or sorting. Returns `false`, changing nothing the
    /// caller reads, where a row's values leave the range of the plain norm
    /// (`build_scaled` then scales them, or names the overflow).
    fn rescale(&mut self, problem: &RecruitmentProblem, r: &[f64], max_abs_load: f64) -> bool {
        let n_m = problem.n_muscles();
        let c = problem.moment_arms_m;
        let strengths = problem.strengths_n;
        if !self.slot_arm_ready {
            self.slot_arm.clear();
            for (k, &i) in self.free_cols.iter().enumerate() {
                let (rows, _) = self.columns.column(k);
                self.slot_arm
                    .extend(rows.iter().map(|&a| self.active_rows[a] * n_m + i));
            }
            self.slot_arm_ready = true;
            self.column_arms.clear();
        }
        if self.column_arms.len() != self.slot_arm.len() {
            self.column_arms.clear();
            self.column_arms
                .extend(self.slot_arm.iter().map(|&index| c[index]));
        }
        let (start, rows, values) = self.columns.parts_mut();
        if values.len() != self.column_arms.len() {
            return false;
        }
        self.column_strengths.clear();
        self.column_strengths
            .extend(self.free_cols.iter().map(|&i| strengths[i]));
        // By columns: consecutive terms belong to different rows, so the
        // rows' sums advance side by side (one row's sum at a time is a
        // chain of dependent additions, three times slower on the trunk).
        self.row_squares.clear();
        self.row_squares.resize(self.active_rows.len(), 0.0);
        let squares = &mut self.row_squares[..];
        for (k, &strength) in self.column_strengths.iter().enumerate() {
            let range = start[k]..start[k + 1];
            for (&a, &arm) in rows[range.clone()].iter().zip(&self.column_arms[range]) {
                let v = arm * strength;
                squares[a] += v * v;
            }
        }
        // `build_scaled`'s norm sums plain squares while a row's largest
        // value lies in [1e-100, 1e100]; a sum of `n` squares in
        // [n 1e-198, 1e198] proves it (the largest square is at least the
        // mean and at most the sum, with room for rounding), without a
        // running maximum. Elsewhere `build_scaled` rewrites the values.
        let in_range = self
            .row_squares
            .iter()
            .zip(self.scaled_start.windows(2))
            .all(|(&squares, entries)| {
                let n = (entries[1] - entries[0]) as f64;
                squares <= PLAIN_SQUARES_MAX && squares >= n * PLAIN_SQUARES_MIN
            });
        if !in_range {
            return false;
        }
        self.row_scale.clear();
        self.row_scale
            .extend(self.row_squares.iter().map(|squares| 1.0 / squares.sqrt()));
        let row_scale = &self.row_scale[..];
        for (k, &strength) in self.column_strengths.iter().enumerate() {
            let range = start[k]..start[k + 1];
            for ((value, &arm), &a) in values[range.clone()]
                .iter_mut()
                .zip(&self.column_arms[range.clone()])
                .zip(&rows[range])
            {
                *value = arm * strength * row_scale[a];
            }
        }
        self.load.clear();
        self.load.extend(
            self.active_rows
                .iter()
                .zip(&self.row_scale)
                .map(|(&j, &scale)| r[j] / max_abs_load * scale),
        );
        // Out of range after all: `build_scaled` names it.
        self.finish_scaling(problem, max_abs_load).is_ok()
    }

    /// The loads scaled to unit norm and the checks of the scales, the end
    /// of `build_scaled` and `rescale`.
    fn finish_scaling(
        &mut self,
        problem: &RecruitmentProblem,
        max_abs_load: f64,
    ) -> Result<(), RecruitmentError> {
        self.dense_ready = false;
        let load_norm = norm2(&self.load);
        for value in &mut self.load {
            *value /= load_norm;
        }
        self.load_scale = load_norm * max_abs_load;
        for (&j, &scale) in self.active_rows.iter().zip(&self.row_scale) {
            if !(scale.is_finite() && scale > 0.0 && self.load_scale.is_finite() && load_norm > 0.0)
            {
                return Err(RecruitmentError::NonFinite {
                    what: format!(
                        "scaling of the equilibrium at coordinate {} (moment arms, strengths or loads out of range)",
                        problem.coordinate_names[j]
                    ),
                    value: scale,
                });
            }
        }
        Ok(())
    }
}

impl Reduction {
    /// Fills the dense `matrix` and `pattern` from the reduced rows (once
    /// per reduction).
    pub fn fill_dense(&mut self) {
        if self.dense_ready {
            return;
        }
        let (m_e, n_u) = (self.active_rows.len(), self.free_cols.len());
        self.matrix.clear();
        self.matrix.resize(m_e * n_u, 0.0);
        self.pattern.clear();
        self.pattern.resize(m_e * n_u, false);
        for k in 0..n_u {
            let (rows, values) = self.columns.column(k);
            for (&a, &value) in rows.iter().zip(values) {
                self.matrix[a * n_u + k] = value;
                self.pattern[a * n_u + k] = true;
            }
        }
        self.dense_ready = true;
    }

    /// The muscles with a moment arm other than exactly zero about row `j`
    /// of the last problem reduced (all rows, reduced or not).
    pub fn row_entries(&self, j: usize) -> &[usize] {
        match (self.all_start.get(j), self.all_start.get(j + 1)) {
            (Some(&a), Some(&b)) => self.all_muscles.get(a..b).unwrap_or(&[]),
            _ => &[],
        }
    }

    /// The coordinates about which muscle `i` has a moment arm other than
    /// exactly zero in the last problem reduced (`row_entries` by muscles),
    /// increasing, each with the index of that moment arm in `C`.
    pub fn muscle_entries(&self, i: usize) -> &[(usize, usize)] {
        match (self.muscle_start.get(i), self.muscle_start.get(i + 1)) {
            (Some(&a), Some(&b)) => self.muscle_rows.get(a..b).unwrap_or(&[]),
            _ => &[],
        }
    }

    /// The sparsity of the reduced matrix by rows: row `a`'s columns are
    /// `cols[start[a]..start[a + 1]]` (with `free_cols` and `active_rows`,
    /// the problem's shape).
    pub fn structure(&self) -> (&[usize], &[usize]) {
        (&self.scaled_start, &self.scaled_cols)
    }
}

/// What the reduction reads of a finite moment arm: exactly zero (0: no
/// term of the floor torques), at most the zero threshold (1: no entry of
/// the reduced problem), positive (2) or negative (3).
/// (Sums of comparisons rather than branches, as wide as the values, which
/// the compiler vectorises: a dynamic trial classifies every moment arm
/// every step.)
fn arm_class(value: f64, zero_m: f64) -> u64 {
    u64::from(value != 0.0) + u64::from(value.abs() > zero_m) + u64::from(value < -zero_m)
}

/// Each moment arm's bits into `bits` and class (`arm_class`) into
/// `classes`; returns whether every value is finite: none has every
/// exponent bit set (infinities and NaNs), counted on the bits in integers
/// per block, which vectorises (a dynamic trial reads every moment arm
/// every step; a fold of float comparisons did not vectorise).
fn classify(values: &[f64], zero_m: f64, bits: &mut Vec<u64>, classes: &mut Vec<u64>) -> bool {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    bits.clear();
    bits.extend(values.iter().map(|v| v.to_bits()));
    classes.clear();
    classes.extend(values.iter().map(|&v| arm_class(v, zero_m)));
    bits.chunks(64).all(|block| {
        block
            .iter()
            .fold(0u64, |n, &b| n + u64::from(b & EXPONENT == EXPONENT))
            == 0
    })
}

/// The largest values' range in which `norm2` sums plain squares.
const PLAIN_NORM_MIN: f64 = 1e-100;
const PLAIN_NORM_MAX: f64 = 1e100;
/// Sums of squares (per value, for the lower end) that prove the largest
/// value within that range (`Reduction::rescale`).
const PLAIN_SQUARES_MIN: f64 = 1e-198;
const PLAIN_SQUARES_MAX: f64 = 1e198;

/// Euclidean norm with max-abs scaling (no overflow or underflow of squares)
/// where the values are so large or small that their squares could leave
/// the floating-point range; the plain sum of squares otherwise (a division
/// per value was a tenth of a trunk step's reduction).
fn norm2(values: &[f64]) -> f64 {
    let max = values.iter().fold(0.0_f64, |acc, v| acc.max(v.abs()));
    if max == 0.0 || !max.is_finite() {
        return max;
    }
    if (PLAIN_NORM_MIN..=PLAIN_NORM_MAX).contains(&max) {
        return values.iter().map(|v| v * v).sum::<f64>().sqrt();
    }
    max * values.iter().map(|v| (v / max).powi(2)).sum::<f64>().sqrt()
}

/// Whether `values` have exactly the `bits` (`f64::to_bits`): compared in
/// blocks without an early exit inside a block, which the compiler
/// vectorises (an `f64` slice comparison goes value by value; on a trunk
/// pose, 8 700 moment arms a recruitment).
fn same_bits(values: &[f64], bits: &[u64]) -> bool {
    values.len() == bits.len()
        && values.chunks(64).zip(bits.chunks(64)).all(|(a, b)| {
            a.iter()
                .zip(b)
                .fold(0u64, |acc, (v, w)| acc | (v.to_bits() ^ w))
                == 0
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The norm agrees with the scaled one to rounding in the plain range
    /// and stays finite and exact where squares would overflow or
    /// underflow.
    #[test]
    fn norm_is_exact_across_the_range() {
        assert_eq!(norm2(&[3.0, 4.0]), 5.0);
        let close = |got: f64, want: f64| (got - want).abs() <= 4.0 * f64::EPSILON * want;
        assert!(close(norm2(&[3e200, -4e200]), 5e200));
        assert!(close(norm2(&[3e-200, 4e-200]), 5e-200));
        assert_eq!(norm2(&[0.0, -0.0]), 0.0);
        assert_eq!(norm2(&[f64::INFINITY, 1.0]), f64::INFINITY);
        let v = [0.3, -1.7, 2.9e-3, 41.0];
        let scaled = 41.0 * v.iter().map(|x| (x / 41.0_f64).powi(2)).sum::<f64>().sqrt();
        assert!(close(norm2(&v), scaled));
    }

    /// Everything a solver reads from a reduction, as bits.
    fn snapshot(reduction: &mut Reduction) -> Vec<u64> {
        reduction.fill_dense();
        let mut bits: Vec<u64> = Vec::new();
        let sizes = [reduction.free_cols.len(), reduction.active_rows.len()];
        bits.extend(sizes.iter().map(|&n| n as u64));
        bits.extend(reduction.free_cols.iter().map(|&i| i as u64));
        bits.extend(reduction.active_rows.iter().map(|&j| j as u64));
        for k in 0..reduction.free_cols.len() {
            let (rows, values) = reduction.columns.column(k);
            bits.extend(rows.iter().map(|&a| a as u64));
            bits.extend(values.iter().map(|v| v.to_bits()));
        }
        for values in [
            &reduction.row_scale,
            &reduction.load,
            &reduction.lower,
            &reduction.matrix,
        ] {
            bits.extend(values.iter().map(|v| v.to_bits()));
        }
        bits.extend(reduction.pattern.iter().map(|&p| u64::from(p)));
        bits.push(reduction.load_scale.to_bits());
        bits
    }

    /// A reduction reused for new strengths of the same moment arms and
    /// loads, or for new moment arms of the same classes and loads of the
    /// same signs (the rescaling path), equals a fresh one to the bit; so do
    /// reductions after the loads change which rows stay, after a moment
    /// arm changes class, after strengths whose products leave the plain
    /// norm's range (the full build's scaled norm), with minimum
    /// activations, and after a failed reduction.
    #[test]
    fn rescaled_reductions_equal_fresh_ones() {
        let names = |prefix: &str, n: usize| -> Vec<String> {
            (0..n).map(|k| format!("{prefix}{k}")).collect()
        };
        let (coordinates, muscles) = (names("q", 4), names("m", 6));
        // Row 2 is one-signed and unloaded in the first loads (its muscles 4
        // and 5 are forced slack); row 3 has no muscle at all.
        #[rustfmt::skip]
        let arms = vec![
            0.03, -0.02, 0.0, 0.01, 0.0, 0.0,
            0.0, 0.04, -0.05, 0.02, 1e-12, 0.0,
            0.0, 0.0, 0.0, 0.0, 0.03, 0.02,
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ];
        let c = std::cell::RefCell::new(arms.clone());
        let floors = [0.01, 0.02, 0.0, 0.05, 0.01, 0.0];
        let solve = |reduction: &mut Reduction,
                     r: &[f64],
                     strengths: &[f64],
                     min_activation: bool|
         -> Result<Vec<u64>, RecruitmentError> {
            let c = c.borrow();
            let problem = RecruitmentProblem {
                coordinate_names: &coordinates,
                muscle_names: &muscles,
                moment_arms_m: &c,
                required_n_m: r,
                strengths_n: strengths,
                min_activities: &floors,
            };
            let options = RecruitmentOptions {
                min_activation,
                ..RecruitmentOptions::default()
            };
            reduction.reduce(&problem, &options, Arms::Unknown)?;
            Ok(snapshot(reduction))
        };
        let fresh = |r: &[f64], strengths: &[f64], min_activation: bool| {
            solve(&mut Reduction::default(), r, strengths, min_activation)
        };
        let mut kept = Reduction::default();
        let r = [3.0, -1.5, 0.0, 0.0];
        let mut strengths = vec![900.0, 650.0, 300.0, 1200.0, 400.0, 800.0];
        for step in 0..5 {
            let reused = solve(&mut kept, &r, &strengths, false).unwrap();
            assert_eq!(reused, fresh(&r, &strengths, false).unwrap(), "step {step}");
            for (i, n) in strengths.iter_mut().enumerate() {
                *n *= 1.0 - 0.013 * (i + 1) as f64;
            }
        }
        assert!(kept.slot_arm_ready, "the rescaling path ran");
        // Row 2 loaded: muscles 4 and 5 join.
        let loaded = [3.0, -1.5, 0.7, 0.0];
        let reused = solve(&mut kept, &loaded, &strengths, false).unwrap();
        assert_eq!(reused, fresh(&loaded, &strengths, false).unwrap());
        assert_eq!(kept.free_cols.len(), 6);
        // Products below the plain norm's range, then back.
        let tiny: Vec<f64> = strengths.iter().map(|n| n * 1e-110).collect();
        let reused = solve(&mut kept, &loaded, &tiny, false).unwrap();
        assert_eq!(reused, fresh(&loaded, &tiny, false).unwrap());
        let reused = solve(&mut kept, &loaded, &strengths, false).unwrap();
        assert_eq!(reused, fresh(&loaded, &strengths, false).unwrap());
        // Minimum activations shift the loads by strength-dependent floors.
        for step in 0..3 {
            strengths[step] *= 0.9;
            let reused = solve(&mut kept, &loaded, &strengths, true).unwrap();
            assert_eq!(reused, fresh(&loaded, &strengths, true).unwrap());
        }
        // Moment arms that move (a dynamic trial) but keep their classes,
        // with loads that move too: the rescaling path again.
        for step in 1..4 {
            for (k, arm) in c.borrow_mut().iter_mut().enumerate() {
                if *arm != 0.0 && arms[k].abs() > 1e-9 {
                    *arm = arms[k] * (1.0 + 0.01 * (step * (k % 5)) as f64);
                }
            }
            let moved = [3.0 + 0.1 * step as f64, -1.5, 0.7 - 0.05 * step as f64, 0.0];
            let reused = solve(&mut kept, &moved, &strengths, false).unwrap();
            assert!(kept.slot_arm_ready, "step {step}: the rescaling path ran");
            assert_eq!(
                reused,
                fresh(&moved, &strengths, false).unwrap(),
                "step {step}"
            );
        }
        // Moment arms that move while the load is zero (no reduction made),
        // then the same arms loaded: the arms of the last rescale are not
        // reused for them.
        for (k, arm) in c.borrow_mut().iter_mut().enumerate() {
            if arms[k].abs() > 1e-9 {
                *arm = arms[k] * 1.05;
            }
        }
        let _ = solve(&mut kept, &[0.0; 4], &strengths, false).unwrap();
        let reused = solve(&mut kept, &loaded, &strengths, false).unwrap();
        assert_eq!(reused, fresh(&loaded, &strengths, false).unwrap());
        // A moment arm changes sign, but every row and muscle stays: the
        // decisions are made again and the columns kept.
        c.borrow_mut()[1] = 0.02;
        let reused = solve(&mut kept, &loaded, &strengths, false).unwrap();
        assert!(kept.slot_arm_ready, "the columns kept");
        assert_eq!(reused, fresh(&loaded, &strengths, false).unwrap());
        c.borrow_mut()[1] = -0.02;
        // One that makes the unloaded row 2 two-signed frees its muscles:
        // new columns.
        let step = solve(&mut kept, &r, &strengths, false).unwrap();
        assert_eq!(step, fresh(&r, &strengths, false).unwrap());
        assert_eq!(kept.free_cols.len(), 4);
        c.borrow_mut()[2 * 6 + 5] = -0.02;
        let reused = solve(&mut kept, &r, &strengths, false).unwrap();
        assert!(!kept.slot_arm_ready, "a full build");
        assert_eq!(kept.free_cols.len(), 6);
        assert_eq!(reused, fresh(&r, &strengths, false).unwrap());
        c.borrow_mut()[2 * 6 + 5] = 0.02;
        // A NaN moment arm is named, and the next problem starts afresh.
        c.borrow_mut()[3] = f64::NAN;
        assert!(solve(&mut kept, &loaded, &strengths, false).is_err());
        c.borrow_mut()[3] = 0.01;
        let reused = solve(&mut kept, &loaded, &strengths, false).unwrap();
        assert_eq!(reused, fresh(&loaded, &strengths, false).unwrap());
        // A load on the muscle-less row fails, and the next call starts over.
        let unbalanced = [3.0, -1.5, 0.7, 2.0];
        assert!(solve(&mut kept, &unbalanced, &strengths, false).is_err());
        assert!(!kept.decided);
        let reused = solve(&mut kept, &loaded, &strengths, false).unwrap();
        assert_eq!(reused, fresh(&loaded, &strengths, false).unwrap());
    }

    /// The classification finds every infinity and NaN wherever it sits;
    /// the largest, smallest and subnormal finite values are finite; the
    /// bits and classes are every value's.
    #[test]
    fn classify_finds_every_non_finite_value() {
        let finite = [
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE,
            4e-320,
            -0.0,
            0.0,
            1.5,
            -2e-13,
        ];
        let mut values: Vec<f64> = (0..150).map(|k| finite[k % finite.len()]).collect();
        let (mut bits, mut classes) = (vec![7; 3], Vec::new());
        assert!(classify(&values, 1e-12, &mut bits, &mut classes));
        let want_bits: Vec<u64> = values.iter().map(|v| v.to_bits()).collect();
        let want_classes: Vec<u64> = values.iter().map(|&v| arm_class(v, 1e-12)).collect();
        assert_eq!((&bits, &classes), (&want_bits, &want_classes));
        assert_eq!(&classes[..8], &[2, 3, 1, 1, 0, 0, 2, 1]);
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN] {
            for at in [0, 63, 64, 100, 149] {
                let kept = values[at];
                values[at] = bad;
                assert!(
                    !classify(&values, 1e-12, &mut bits, &mut classes),
                    "{bad} at {at}"
                );
                values[at] = kept;
            }
        }
        assert!(classify(&[], 1e-12, &mut bits, &mut classes));
        assert!(bits.is_empty() && classes.is_empty());
    }

    /// Equal bits only: a changed value anywhere in any block, a signed
    /// zero or another length differ.
    #[test]
    fn same_bits_compares_every_value() {
        let values: Vec<f64> = (0..300).map(|k| k as f64 * 0.1 - 7.0).collect();
        let bits: Vec<u64> = values.iter().map(|v| v.to_bits()).collect();
        assert!(same_bits(&values, &bits));
        for k in [0, 63, 64, 150, 299] {
            let mut other = values.clone();
            other[k] = f64::from_bits(other[k].to_bits() ^ 1);
            assert!(!same_bits(&other, &bits), "value {k}");
        }
        assert!(!same_bits(&[-0.0], &[0.0_f64.to_bits()]));
        assert!(!same_bits(&values[..299], &bits));
        assert!(same_bits(&[], &[]));
    }
}
