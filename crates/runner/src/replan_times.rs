//! The replans of the closed loop, summarized: a histogram of their wall-clock solve times,
//! the exact largest, and how many replans each stage of the planner decided.
//!
//! A batch holds many thousands of replans per plan; keeping every solve time of every run
//! would make the records grow with the episode length. The histogram's bins are fixed by
//! construction (integer µs, four per octave: the two bits after a time's leading one pick
//! its bin), so the histograms of runs, shards and resumed batches add bin by bin, and the
//! quantiles of the union are the quantiles of the histogram sum, whatever order the runs
//! finished in. A quantile is read as the upper edge of the bin that holds it (the largest
//! µs in the bin, at most the exact largest time): an upper bound within 25 % of the true
//! value. Solve times are wall clock, so none of this is reproducible; it lives beside the
//! metrics, never among them.

use phantasis_planner::SolvePath;

use crate::frame::PlanRecord;

/// Times below this, µs, have a bin each (0, 1, 2, 3).
const EXACT_US: u64 = 4;

/// Octaves of bins above [`EXACT_US`]: from 4 µs to 2²⁴ µs (16.8 s), four bins each.
const OCTAVES: usize = 22;

/// Number of bins: the exact ones, four per octave, and one for 2²⁴ µs and longer.
pub const BINS: usize = EXACT_US as usize + 4 * OCTAVES + 1;

// A histogram names its bins by `u8`.
const _: () = assert!(BINS <= 256);

/// The bin of a solve time of `us` µs.
pub fn bin_of(us: u64) -> usize {
    if us < EXACT_US {
        return us as usize;
    }
    let octave = 63 - us.leading_zeros() as usize;
    if octave >= 2 + OCTAVES {
        return BINS - 1;
    }
    let quarter = ((us >> (octave - 2)) & 3) as usize;
    EXACT_US as usize + 4 * (octave - 2) + quarter
}

/// The smallest time of bin `bin`, µs.
pub fn bin_lower_us(bin: usize) -> u64 {
    if bin < EXACT_US as usize {
        return bin as u64;
    }
    let k = bin - EXACT_US as usize;
    (4 + (k % 4) as u64) << (k / 4)
}

/// The largest time of bin `bin`, µs (`u64::MAX` for the last).
pub fn bin_upper_us(bin: usize) -> u64 {
    if bin + 1 >= BINS {
        u64::MAX
    } else {
        bin_lower_us(bin + 1) - 1
    }
}

/// How many replans each stage of the planner decided ([`SolvePath`]; the two clarabel
/// settings counted together).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PathCounts {
    /// Decided by the certified active-set solve.
    pub certificate: u64,
    /// Decided by clarabel (fast or default settings).
    pub clarabel: u64,
    /// The hold, with no solve.
    pub hold: u64,
    /// Plan Z, requested or a fallback.
    pub plan_z: u64,
}

impl PathCounts {
    /// Counts one replan decided by `path`.
    pub fn add(&mut self, path: SolvePath) {
        match path {
            SolvePath::Certificate => self.certificate += 1,
            SolvePath::ClarabelFast | SolvePath::ClarabelDefault => self.clarabel += 1,
            SolvePath::Hold => self.hold += 1,
            SolvePath::PlanZ => self.plan_z += 1,
        }
    }

    /// Adds the counts of `other`.
    pub fn merge(&mut self, other: &PathCounts) {
        self.certificate += other.certificate;
        self.clarabel += other.clarabel;
        self.hold += other.hold;
        self.plan_z += other.plan_z;
    }

    /// Replans counted.
    pub fn total(&self) -> u64 {
        self.certificate + self.clarabel + self.hold + self.plan_z
    }
}

/// The solve-time histogram, largest time and path counts of a set of replans (`Default`:
/// no replan). The histogram keeps its filled bins only, `(bin, count)` sorted by bin: a run
/// fills a handful of the [`BINS`], and a batch keeps one histogram per run.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ReplanTimes {
    counts: Vec<(u8, u64)>,
    max_us: u64,
    paths: PathCounts,
}

impl ReplanTimes {
    /// The replans of an episode.
    pub fn of(plans: &[PlanRecord]) -> ReplanTimes {
        let mut times = ReplanTimes::default();
        for p in plans {
            times.add(p.result.solve_time_us, p.solve.path);
        }
        times.counts.shrink_to_fit();
        times
    }

    /// The summary of a histogram read back: `(lower edge µs, count)` per bin, the largest
    /// time, µs, and the path counts; the error says what does not fit (a lower edge that is
    /// no bin's, a bin given twice, counts that do not add up, a largest time outside the
    /// last filled bin).
    pub fn from_parts(
        bins: &[(u64, u64)],
        max_us: u64,
        paths: PathCounts,
    ) -> Result<ReplanTimes, String> {
        let mut times = ReplanTimes {
            max_us,
            paths,
            ..ReplanTimes::default()
        };
        for &(lower, count) in bins {
            let bin = bin_of(lower);
            if bin_lower_us(bin) != lower {
                return Err(format!("{lower} µs is not the lower edge of a bin"));
            }
            if count == 0 || !times.count_in(bin, count, true) {
                return Err(format!("bin {lower} µs given twice or empty"));
            }
        }
        let total: u64 = times.counts.iter().map(|&(_, n)| n).sum();
        if total != paths.total() {
            return Err(format!(
                "{total} replans in the bins, {} by path",
                paths.total()
            ));
        }
        let last = times.counts.last().map(|&(b, _)| usize::from(b));
        if last.map_or(max_us != 0, |b| bin_of(max_us) != b) {
            return Err(format!("largest time {max_us} µs is not in the last bin"));
        }
        Ok(times)
    }

    /// Counts one replan of `us` µs decided by `path`.
    pub fn add(&mut self, us: u64, path: SolvePath) {
        self.count_in(bin_of(us), 1, false);
        self.max_us = self.max_us.max(us);
        self.paths.add(path);
    }

    /// Adds the replans of `other`.
    pub fn merge(&mut self, other: &ReplanTimes) {
        for &(bin, n) in &other.counts {
            self.count_in(usize::from(bin), n, false);
        }
        self.max_us = self.max_us.max(other.max_us);
        self.paths.merge(&other.paths);
    }

    /// Adds `n` replans to bin `bin` (one of [`BINS`]); false, with nothing added, when
    /// `new_only` and the bin is filled already.
    fn count_in(&mut self, bin: usize, n: u64, new_only: bool) -> bool {
        let bin = bin.min(BINS - 1) as u8;
        match self.counts.binary_search_by_key(&bin, |&(b, _)| b) {
            Ok(_) if new_only => false,
            Ok(at) => {
                self.counts[at].1 += n;
                true
            }
            Err(at) => {
                self.counts.insert(at, (bin, n));
                true
            }
        }
    }

    /// Replans counted.
    pub fn replans(&self) -> u64 {
        self.paths.total()
    }

    /// The largest solve time, µs (0 without replans).
    pub fn max_us(&self) -> u64 {
        self.max_us
    }

    /// How many replans each stage decided.
    pub fn paths(&self) -> PathCounts {
        self.paths
    }

    /// The filled bins, `(lower edge µs, count)`, in order of time.
    pub fn bins(&self) -> impl Iterator<Item = (u64, u64)> + '_ {
        self.counts
            .iter()
            .map(|&(b, n)| (bin_lower_us(usize::from(b)), n))
    }

    /// The `q`-quantile (0 < q ≤ 1) of the solve times, µs: the upper edge of the bin that
    /// holds the time of nearest rank `⌈q·n⌉` of the `n` replans, at most the largest time;
    /// `None` without replans.
    pub fn quantile_us(&self, q: f64) -> Option<u64> {
        let n = self.replans();
        if n == 0 {
            return None;
        }
        let rank = ((q * n as f64).ceil() as u64).clamp(1, n);
        let mut seen = 0;
        let &(bin, _) = self.counts.iter().find(|&&(_, c)| {
            seen += c;
            seen >= rank
        })?;
        Some(bin_upper_us(usize::from(bin)).min(self.max_us))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_cover_every_time_once_in_order() {
        // Every time lies within its bin's edges, and the edges tile 0..u64::MAX.
        assert_eq!(bin_lower_us(0), 0);
        for bin in 0..BINS - 1 {
            assert_eq!(bin_upper_us(bin) + 1, bin_lower_us(bin + 1), "bin {bin}");
        }
        assert_eq!(bin_lower_us(BINS - 1), 1 << 24);
        for us in (0..5000).chain([1 << 23, (1 << 24) - 1, 1 << 24, u64::MAX]) {
            let b = bin_of(us);
            assert!(bin_lower_us(b) <= us && us <= bin_upper_us(b), "{us} µs");
        }
        // Four per octave: an upper edge is at most 25 % above its bin's lower edge.
        for bin in EXACT_US as usize..BINS - 1 {
            let (lo, hi) = (bin_lower_us(bin), bin_upper_us(bin) + 1);
            assert!(hi * 4 <= lo * 5, "bin {bin}: {lo}..{hi}");
        }
    }

    #[test]
    fn sparse_bins_count_as_a_dense_array_would() {
        // Times spread over many octaves, added one by one to one histogram and in three
        // parts merged: both equal a dense count per bin, and in order of time.
        let times: Vec<u64> = (0..3000_u64).map(|k| (k * k * 7919) % 70_000).collect();
        let mut dense = [0_u64; BINS];
        let mut whole = ReplanTimes::default();
        let mut parts = [
            ReplanTimes::default(),
            ReplanTimes::default(),
            ReplanTimes::default(),
        ];
        for (k, &us) in times.iter().enumerate() {
            dense[bin_of(us)] += 1;
            whole.add(us, SolvePath::Certificate);
            parts[k % 3].add(us, SolvePath::Certificate);
        }
        let mut merged = ReplanTimes::default();
        for p in &parts {
            merged.merge(p);
        }
        assert_eq!(merged, whole);
        let expect: Vec<(u64, u64)> = (0..BINS)
            .filter(|&b| dense[b] > 0)
            .map(|b| (bin_lower_us(b), dense[b]))
            .collect();
        assert_eq!(whole.bins().collect::<Vec<_>>(), expect);
        assert_eq!(whole.max_us(), *times.iter().max().expect("times"));
        let back = ReplanTimes::from_parts(&expect, whole.max_us(), whole.paths());
        assert_eq!(back, Ok(whole));
    }

    #[test]
    fn a_histogram_read_back_must_fit() {
        let paths = PathCounts {
            certificate: 3,
            ..PathCounts::default()
        };
        let read = |bins: &[(u64, u64)], max| ReplanTimes::from_parts(bins, max, paths);
        assert!(read(&[(10, 1), (12, 2)], 13).is_ok());
        for (bins, max, why) in [
            (&[(10, 1), (10, 2)][..], 11, "given twice"),
            (&[(10, 3), (12, 0)][..], 11, "given twice or empty"),
            (&[(11, 1), (12, 2)][..], 13, "not the lower edge"),
            (
                &[(10, 1), (12, 1)][..],
                13,
                "2 replans in the bins, 3 by path",
            ),
            (&[(10, 1), (12, 2)][..], 20, "not in the last bin"),
        ] {
            let e = read(bins, max).expect_err(why);
            assert!(e.contains(why), "{e}");
        }
    }
}
