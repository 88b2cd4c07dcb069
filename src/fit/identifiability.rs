//! What the measurements determine (docs/fit.md, "What the data determine"): each parameter's
//! spread over the starts that fit about as well as the best, and the parameter combinations the
//! weighted residuals pin down at the optimum (the singular values of their Jacobian).
//!
//! Twelve forces cannot fix 38 parameters: the penalties choose among fits of nearly equal
//! error, and a parameter the forces leave free lands wherever its start and the penalties put
//! it. Both figures show which those are, from two sides: the spread is global (different
//! starts, different basins), the singular values local (the curvature at the optimum).

use super::objective::Variable;
use crate::model::Model;
use nalgebra::DMatrix;

/// Starts whose cost is within this share of the best count as fitting equally well.
pub const NEAR_BEST: f64 = 0.01;
/// Costs this far apart are equal whatever the best (an exact fit's cost is rounding noise, of
/// which a share says nothing).
pub const NEAR_BEST_FLOOR: f64 = 1e-12;
/// A parameter whose spread over those starts exceeds this share of its median is not
/// determined by the measurements.
pub const SPREAD_LIMIT: f64 = 0.10;
/// A singular value above this share of the largest counts as a determined combination.
pub const DETERMINED_RATIO: f64 = 1e-3;
/// How many of the strongest and of the undetermined combinations are named.
pub const NAMED: usize = 3;
/// A combination is named by its components of at least this magnitude (the vector has unit
/// length), and at least by its largest.
pub const NAMED_COMPONENT: f64 = 0.25;

/// One parameter's values over the starts near the best.
#[derive(Clone, Debug, PartialEq)]
pub struct Spread {
    /// Index into the fit's variables.
    pub variable: usize,
    pub min: f64,
    pub median: f64,
    pub max: f64,
}

impl Spread {
    /// (max − min) / |median|.
    pub fn relative(&self) -> f64 {
        (self.max - self.min) / self.median.abs().max(f64::MIN_POSITIVE)
    }
    /// Whether the starts near the best agree on it within SPREAD_LIMIT.
    pub fn determined(&self) -> bool {
        self.relative() <= SPREAD_LIMIT
    }
}

/// The starts within NEAR_BEST of the lowest cost, or NEAR_BEST_FLOOR of it (indices, in start
/// order), and every parameter's spread over them.
#[derive(Clone, Debug, PartialEq)]
pub struct Spreads {
    pub near_best: Vec<usize>,
    pub parameters: Vec<Spread>,
}

impl Spreads {
    /// Whether at least two starts are near the best, so that a spread says something.
    pub fn compared(&self) -> bool {
        self.near_best.len() > 1
    }
    /// Whether the starts near the best disagree on parameter `i` (a spread to say so).
    pub fn undetermined(&self, i: usize) -> bool {
        self.compared() && self.parameters.get(i).is_some_and(|p| !p.determined())
    }
}

/// The spreads over starts with costs `costs` and best points `points` (one per start).
pub fn spreads(costs: &[f64], points: &[Vec<f64>]) -> Spreads {
    let best = costs.iter().copied().fold(f64::INFINITY, f64::min);
    let near_best: Vec<usize> = (0..costs.len())
        .filter(|&k| costs[k].is_finite() && costs[k] <= best * (1.0 + NEAR_BEST) + NEAR_BEST_FLOOR)
        .collect();
    let n = points.first().map_or(0, Vec::len);
    let parameters = (0..n)
        .map(|i| {
            let mut values: Vec<f64> = near_best.iter().map(|&k| points[k][i]).collect();
            values.sort_by(f64::total_cmp);
            let m = values.len();
            let median = if m % 2 == 1 {
                values[m / 2]
            } else {
                0.5 * (values[m / 2 - 1] + values[m / 2])
            };
            Spread {
                variable: i,
                min: values[0],
                median,
                max: values[m - 1],
            }
        })
        .collect();
    Spreads {
        near_best,
        parameters,
    }
}

/// A direction in the parameters off their bounds (relative changes, unit length): its
/// singular value and its largest components (variable index, weight).
#[derive(Clone, Debug, PartialEq)]
pub struct Combination {
    pub singular_value: f64,
    pub components: Vec<(usize, f64)>,
}

/// The local picture at the optimum.
#[derive(Clone, Debug, PartialEq)]
pub struct Identifiability {
    /// The variables off their bounds (indices), the Jacobian's columns.
    pub off_bound: Vec<usize>,
    /// Descending.
    pub singular_values: Vec<f64>,
    /// How many singular values exceed DETERMINED_RATIO of the largest: the combinations the
    /// measurements (with the penalties) determine.
    pub determined: usize,
    /// The NAMED strongest combinations, strongest first.
    pub strongest: Vec<Combination>,
    /// Up to NAMED of the undetermined ones, weakest first.
    pub undetermined: Vec<Combination>,
}

/// The singular values of the weighted residual Jacobian `j` (rows: residuals, columns: the
/// fit's variables) at `x`, over the variables off their bounds. The columns are scaled by the
/// parameters' values, ∂r/∂ln p, so that a singular value is the residuals' change per unit
/// relative change along its combination, whatever the parameters' sizes.
pub fn identifiability(j: &DMatrix<f64>, x: &[f64], variables: &[Variable]) -> Identifiability {
    let off_bound: Vec<usize> = (0..variables.len())
        .filter(|&i| x[i] > variables[i].min && x[i] < variables[i].max)
        .collect();
    if off_bound.is_empty() || j.nrows() == 0 {
        return Identifiability {
            off_bound,
            singular_values: Vec::new(),
            determined: 0,
            strongest: Vec::new(),
            undetermined: Vec::new(),
        };
    }
    let scaled = DMatrix::from_fn(j.nrows(), off_bound.len(), |r, c| {
        j[(r, off_bound[c])] * x[off_bound[c]]
    });
    // Without rows enough, the missing singular values are zero: pad so that every column has
    // its direction (nalgebra's thin SVD gives min(rows, columns) of them).
    let padded = if scaled.nrows() < scaled.ncols() {
        scaled.clone().resize_vertically(scaled.ncols(), 0.0)
    } else {
        scaled
    };
    let svd = padded.svd(false, true);
    let v_t = svd.v_t.expect("right singular vectors were asked for");
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| {
        svd.singular_values[b]
            .total_cmp(&svd.singular_values[a])
            .then(a.cmp(&b))
    });
    let singular_values: Vec<f64> = order.iter().map(|&k| svd.singular_values[k]).collect();
    let largest = singular_values[0];
    let determined = singular_values
        .iter()
        .filter(|&&s| s > DETERMINED_RATIO * largest)
        .count();
    let combination = |k: usize| {
        let row: Vec<f64> = v_t.row(order[k]).iter().copied().collect();
        named(singular_values[k], &row, &off_bound)
    };
    let strongest = (0..determined.min(NAMED)).map(combination).collect();
    let undetermined = (determined..singular_values.len())
        .rev()
        .take(NAMED)
        .map(combination)
        .collect();
    Identifiability {
        off_bound,
        singular_values,
        determined,
        strongest,
        undetermined,
    }
}

/// A singular vector as a combination: its sign fixed so that its largest component is
/// positive (an SVD's sign is arbitrary), named by the components of at least NAMED_COMPONENT,
/// largest first.
fn named(singular_value: f64, row: &[f64], columns: &[usize]) -> Combination {
    let largest = (0..row.len())
        .max_by(|&a, &b| row[a].abs().total_cmp(&row[b].abs()).then(b.cmp(&a)))
        .unwrap_or(0);
    let sign = if row[largest] < 0.0 { -1.0 } else { 1.0 };
    let mut order: Vec<usize> = (0..row.len()).collect();
    order.sort_by(|&a, &b| row[b].abs().total_cmp(&row[a].abs()).then(a.cmp(&b)));
    let components = order
        .iter()
        .enumerate()
        .filter(|&(rank, &c)| rank == 0 || row[c].abs() >= NAMED_COMPONENT)
        .map(|(_, &c)| (columns[c], sign * row[c]))
        .collect();
    Combination {
        singular_value,
        components,
    }
}

/// A variable's name as a biomechanist writes it: `Lom(trapc)`, `Lst(lvs)`.
pub fn variable_name(model: &Model, v: &Variable) -> String {
    format!("{}({})", v.kind.label(), model.muscles[v.muscle].name)
}

/// A combination in words: `+0.71 Lom(a) −0.70 Lst(a)`.
pub fn combination_text(model: &Model, variables: &[Variable], c: &Combination) -> String {
    c.components
        .iter()
        .map(|&(i, w)| {
            format!(
                "{}{:.2} {}",
                if w < 0.0 { "−" } else { "+" },
                w.abs(),
                variable_name(model, &variables[i])
            )
        })
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::MuscleParameter;

    fn var(muscle: usize) -> Variable {
        Variable {
            muscle,
            kind: MuscleParameter::OptimalFiberLength,
            min: 0.01,
            max: 10.0,
        }
    }

    /// Median of an even count is the mean of the middle two; starts beyond 1 % of the best
    /// and failed starts are left out.
    #[test]
    fn spreads_take_the_starts_near_the_best() {
        let costs = [1.0, 1.005, 2.0, f64::INFINITY, 1.01];
        let points = vec![
            vec![1.0, 5.0],
            vec![1.2, 5.0],
            vec![9.0, 9.0],
            vec![9.0, 9.0],
            vec![1.4, 5.1],
        ];
        let s = spreads(&costs, &points);
        assert_eq!(s.near_best, vec![0, 1, 4]);
        assert_eq!(s.parameters[0].median, 1.2);
        assert_eq!((s.parameters[0].min, s.parameters[0].max), (1.0, 1.4));
        assert!(!s.parameters[0].determined());
        assert!(s.parameters[1].determined());
        let even = spreads(&costs[..2], &points[..2]);
        assert!((even.parameters[0].median - 1.1).abs() < 1e-15);
    }

    /// r depends on x₀ and x₁ only through x₀·x₁, and on x₂ by itself: in relative changes the
    /// null direction is (1, −1, 0)/√2 exactly, and the two determined ones span the rest. A
    /// variable on its bound is left out.
    #[test]
    fn a_product_leaves_one_combination_undetermined() {
        let x = [2.0, 0.5, 3.0, 0.01];
        let vars = [var(0), var(1), var(2), var(3)];
        // r₀ = x₀x₁ − 1, r₁ = 2(x₀x₁ − 1) + (x₂ − 3), r₂ = x₂ − 3; the last variable on its
        // bound with a column of its own.
        let (p0, p1) = (x[1], x[0]);
        let j = DMatrix::from_row_slice(
            3,
            4,
            &[
                p0,
                p1,
                0.0,
                1.0,
                2.0 * p0,
                2.0 * p1,
                1.0,
                0.0,
                0.0,
                0.0,
                1.0,
                0.0,
            ],
        );
        let id = identifiability(&j, &x, &vars);
        assert_eq!(id.off_bound, vec![0, 1, 2]);
        assert_eq!(id.singular_values.len(), 3);
        assert_eq!(id.determined, 2);
        assert!(id.singular_values[2] < 1e-14 * id.singular_values[0]);
        let null = &id.undetermined[0];
        assert_eq!(null.components.len(), 2);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert_eq!(null.components[0].0, 0);
        assert!((null.components[0].1 - h).abs() < 1e-12);
        assert_eq!(null.components[1].0, 1);
        assert!((null.components[1].1 + h).abs() < 1e-12);
        // The determined directions are orthogonal to it: x₀ and x₁ enter them equally.
        for c in &id.strongest {
            let w = |i: usize| c.components.iter().find(|p| p.0 == i).map_or(0.0, |p| p.1);
            assert!((w(0) - w(1)).abs() < 1e-12, "{c:?}");
        }
    }

    /// Fewer residuals than parameters: the missing singular values are zeros, each with its
    /// direction.
    #[test]
    fn fewer_rows_than_columns_pad_with_zeros() {
        let vars = [var(0), var(1), var(2)];
        let j = DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]);
        let id = identifiability(&j, &[1.0, 1.0, 1.0], &vars);
        assert_eq!(id.singular_values.len(), 3);
        assert_eq!(id.determined, 1);
        assert_eq!(id.undetermined.len(), 2);
        assert_eq!(id.strongest[0].components, vec![(0, 1.0)]);
    }

    #[test]
    fn everything_on_a_bound_leaves_nothing_to_decompose() {
        let vars = [var(0)];
        let id = identifiability(&DMatrix::from_element(1, 1, 1.0), &[10.0], &vars);
        assert!(id.off_bound.is_empty() && id.singular_values.is_empty());
    }
}
