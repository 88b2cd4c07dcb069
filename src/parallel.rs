//! Work over the exercises (or the starts) in parallel, with the result of the sequential loop:
//! each item is computed on its own, so the outputs do not depend on the thread count, and a
//! failure is the first one in the items' order, not whichever thread failed first.

use rayon::prelude::*;

/// `f` of every item, in parallel, collected in order; the first failure in order if any.
pub fn try_map<T: Sync, U: Send, E: Send>(
    items: &[T],
    f: impl Fn(&T) -> Result<U, E> + Sync + Send,
) -> Result<Vec<U>, E> {
    let results: Vec<Result<U, E>> = items.par_iter().map(f).collect();
    results.into_iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_failure_in_order_is_reported() {
        let items: Vec<u32> = (0..1000).collect();
        let r = try_map(&items, |&i| if i % 300 == 299 { Err(i) } else { Ok(i * 2) });
        assert_eq!(r, Err(299));
        let ok = try_map(&items, |&i| Ok::<_, ()>(i + 1)).unwrap();
        assert_eq!(ok, (1..1001).collect::<Vec<_>>());
    }
}
