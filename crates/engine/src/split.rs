//! How the parallel passes cut their arrays into tasks.

/// A chunk length of at most `target` that cuts `len` items into a whole multiple of
/// `threads` chunks of equal length (but the last), so that no thread is left a block more
/// than the others: 13,000 contacts in blocks of 2,048 gave one of two threads 4 blocks and
/// the other 3. Work of one `target` or less stays one chunk, as the task overhead would
/// outweigh the split. Each item is evaluated alone and results are gathered in item order,
/// so the cut changes no result, whatever the thread count.
pub(crate) fn even_chunk(len: usize, target: usize, threads: usize) -> usize {
    let chunks = len.div_ceil(target.max(1));
    let chunks = if chunks > 1 { chunks.next_multiple_of(threads.max(1)) } else { 1 };
    len.div_ceil(chunks).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn chunks_share_the_items_evenly_between_the_threads(
            len in 0usize..200_000, target in 1usize..5_000, threads in 1usize..9,
        ) {
            let chunk = even_chunk(len, target, threads);
            prop_assert!(chunk >= 1);
            let chunks = len.div_ceil(chunk);
            // Never coarser than asked, and, where there is work for every thread, the
            // threads' shares differ by at most one chunk's worth (the last may be short).
            prop_assert!(chunk <= target.max(1) || len <= target);
            if chunks >= threads {
                let per_thread = |t: usize| (t..chunks).step_by(threads).map(|c| chunk.min(len - c * chunk)).sum::<usize>();
                let shares: Vec<usize> = (0..threads).map(per_thread).collect();
                let (lo, hi) = (shares.iter().min().unwrap(), shares.iter().max().unwrap());
                prop_assert!(hi - lo <= chunk, "{shares:?}");
            }
        }
    }

    #[test]
    fn thirteen_thousand_contacts_go_four_and_four() {
        assert_eq!(even_chunk(13_000, 2048, 2), 1625);
        assert_eq!(even_chunk(5_280, 1024, 2), 880);
        assert_eq!(even_chunk(400, 1024, 2), 400);
        assert_eq!(even_chunk(0, 2048, 2), 1);
    }
}
