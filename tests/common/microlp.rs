//! The static method's largest-force programme posed to microlp, an independent simplex, for
//! the tests and benchmarks to check and measure the method's own simplex against.

use microlp::{ComparisonOp, OptimizationDirection, Problem};
use model_tool::exercise::statics::equilibrium::Equilibrium;
use model_tool::exercise::statics::programme::Bounds;

/// F* by microlp: the same variables, bounds and rows as `programme::largest`; `None` where
/// microlp stops without a solution.
pub fn largest_force(eq: &Equilibrium, bounds: &Bounds) -> Option<f64> {
    let c = &eq.columns;
    let mut p = Problem::new(OptimizationDirection::Maximize);
    let muscles: Vec<_> = (0..c.muscles.len())
        .map(|i| p.add_var(0.0, (bounds.passive[i], bounds.active[i])))
        .collect();
    let contacts: Vec<_> = (0..c.contacts.len())
        .map(|_| p.add_var(0.0, (0.0, f64::INFINITY)))
        .collect();
    let force = p.add_var(1.0, (0.0, f64::INFINITY));
    for &q in &eq.free {
        let mut row: Vec<_> = muscles
            .iter()
            .zip(&c.muscles)
            .map(|(&v, r)| (v, r[q]))
            .chain(contacts.iter().zip(&c.contacts).map(|(&v, r)| (v, r[q])))
            .collect();
        row.push((force, c.apparatus[q]));
        // microlp refuses rows whose coefficients span more than about 1e6; moment arms below
        // 1 pm (rounding of zero, 1e-17 m) change F* by under 1e-9 N.
        row.retain(|(_, r)| r.abs() > 1e-12);
        p.add_constraint(row.as_slice(), ComparisonOp::Eq, -c.gravity[q]);
    }
    match p.solve().ok()? {
        microlp::SolveOutcome::Solution(sol) => Some(sol[force]),
        microlp::SolveOutcome::Interrupted(_) => None,
    }
}
