//! Independent cases of a test (pressures, bag types, sweep points, engines) side by side on
//! rayon's threads: each case is deterministic, so the results do not depend on how many
//! threads run them or in which order they finish.

use rayon::prelude::*;

/// Runs `f` once on every item and gives the results in the items' order: on `threads`
/// threads of a pool of their own, on rayon's pool of the machine's cores for 0, or here,
/// one after the other, for 1. Each thread takes the next item not yet taken, so the items
/// start in their order (a study's runs are listed in the order they are worth running).
pub fn map<T: Sync, R: Send>(threads: usize, items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    let in_order = || {
        let mut out: Vec<(usize, R)> = items.iter().enumerate().par_bridge().map(|(k, x)| (k, f(x))).collect();
        out.sort_unstable_by_key(|r| r.0);
        out.into_iter().map(|r| r.1).collect()
    };
    match threads {
        1 => items.iter().map(&f).collect(),
        0 => in_order(),
        n => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
            Ok(pool) => pool.install(in_order),
            // No threads to be had: the cases still run, one after the other.
            Err(_) => items.iter().map(&f).collect(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_item_runs_once_and_results_keep_the_items_order() {
        let items: Vec<u64> = (0..37).collect();
        for threads in [0, 1, 3, 64] {
            let out = map(threads, &items, |&j| j * j);
            assert_eq!(out, items.iter().map(|j| j * j).collect::<Vec<_>>());
        }
        assert!(map(4, &Vec::<u64>::new(), |&j| j).is_empty());
    }
}
