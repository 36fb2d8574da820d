//! Running a chain of second-order sections over a long signal: the loops
//! behind [`crate::emg::filter::filtfilt`], fast and reproducible.
//!
//! Every section computes what SciPy's `sosfilt` computes, in transposed
//! direct form II, with the same operations in the same order, so a signal
//! filters to SciPy's bits. Three ways of going faster:
//!
//! - **Registers**: the states of a chain of up to eight sections live in
//!   locals, not in memory ([`run_chain`]).
//! - **Lanes**: four sections at once in the four lanes of an AVX2 vector,
//!   skewed by one sample per lane (lane `k` filters sample `i - k`, so
//!   that its input is lane `k - 1`'s output of the step before). A lane's
//!   multiply and add round as the scalar ones do, so the bits stay the
//!   same; the CPU is asked at run time, and the scalar loop runs where it
//!   lacks AVX2. One section's recursion bounds a loop (each output waits
//!   for the one before), so four sections in lanes cost about what one
//!   costs alone, and two signals' lanes interleaved on one thread cost
//!   little more than one's.
//! - **Segments**: a signal of at least twice [`SEGMENT_LEN`] samples is
//!   cut in segments, filtered two by two (interleaved) on rayon's threads.
//!   A segment after the first starts at rest a warm-up before its first
//!   sample, long enough for the slowest pole to bring the start's trace
//!   below 1e-40 of the signal, so that its state is the single pass's to
//!   rounding; that rounding the recursion then carries at its own level
//!   (measured: at most 1.8e-13 of the largest output, on a 6 Hz
//!   low-pass). The cuts depend only on the signal's length, never on the
//!   threads at hand, so a result is the same on every machine.
//!
//! Written here rather than taken from a crate: no SIMD crate at hand
//! chooses its instruction set at run time and shifts lanes across a
//! 256-bit vector, and the skew needs both.

use rayon::prelude::*;

/// One second-order section in transposed direct form II with its state.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Section {
    pub b: [f64; 3],
    pub a1: f64,
    pub a2: f64,
    pub z0: f64,
    pub z1: f64,
}

impl Section {
    /// One sample through the section (the operations of `sci-rs`'s `sosfilt`).
    #[inline(always)]
    fn step(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.z0;
        self.z0 = self.b[1] * x - self.a1 * y + self.z1;
        self.z1 = self.b[2] * x - self.a2 * y;
        y
    }

    /// Largest magnitude of the roots of `z^2 + a1 z + a2` (the section's
    /// poles): how fast its state forgets where it started.
    fn pole_radius(&self) -> f64 {
        let disc = self.a1 * self.a1 - 4.0 * self.a2;
        if disc < 0.0 {
            self.a2.abs().sqrt()
        } else {
            let root = disc.sqrt();
            ((-self.a1 + root) / 2.0)
                .abs()
                .max(((-self.a1 - root) / 2.0).abs())
        }
    }
}

/// Fewest samples per segment of a pass filtered in parallel.
pub(crate) const SEGMENT_LEN: usize = 1 << 18;

/// What is left of a start state after the warm-up, relative to it.
const SETTLED: f64 = 1e-40;

/// Longest chain whose states are kept in registers (a band-pass of order
/// up to 8, or order 4 with four notches).
const MAX_INLINE_SECTIONS: usize = 8;

/// One pass through `chain` over `data`, in place: from the first sample to
/// the last, or from the last to the first when `backward`. The chain's
/// states are those at the pass's first sample; their values after the pass
/// are not kept.
pub(crate) fn run_pass(chain: &[Section], data: &mut [f64], backward: bool) {
    let n = data.len();
    let count = n / SEGMENT_LEN;
    let seg = n.div_ceil(count.max(1));
    let warm = warm_up_len(chain).filter(|&w| count > 1 && w <= seg / 4);
    let Some(warm) = warm else {
        run_segment(&mut chain.to_vec(), data, backward);
        return;
    };
    let chunks = n.div_ceil(seg);
    // The warm-up inputs of every segment after the first (the samples
    // before it in the pass's order), copied before any segment is filtered
    // in place. `k * seg` is at least `seg >= 4 * warm` and below `n`.
    let mut warm_ups: Vec<Option<Vec<f64>>> = vec![None];
    for k in 1..chunks {
        let start = k * seg;
        let before: Vec<f64> = if backward {
            data[n - start..n - start + warm]
                .iter()
                .rev()
                .copied()
                .collect()
        } else {
            data[start - warm..start].to_vec()
        };
        warm_ups.push(Some(before));
    }
    let segments: Vec<&mut [f64]> = if backward {
        data.rchunks_mut(seg).collect()
    } else {
        data.chunks_mut(seg).collect()
    };
    let mut jobs: Vec<(&mut [f64], Option<Vec<f64>>)> =
        segments.into_iter().zip(warm_ups).collect();
    // Two segments per task: their recursions interleave on one thread.
    jobs.par_chunks_mut(2).for_each(|pair| {
        let mut states: Vec<Vec<Section>> = pair
            .iter_mut()
            .map(|(_, warm_up)| {
                let mut local = chain.to_vec();
                if let Some(before) = warm_up {
                    for s in &mut local {
                        s.z0 = 0.0;
                        s.z1 = 0.0;
                    }
                    run_segment(&mut local, before, false);
                }
                local
            })
            .collect();
        match (pair, states.as_mut_slice()) {
            ([(a, _), (b, _)], [chain_a, chain_b]) => {
                run_segment_pair((chain_a, a), (chain_b, b), backward);
            }
            ([(a, _)], [chain_a]) => run_segment(chain_a, a, backward),
            _ => {}
        }
    });
}

/// Samples a segment's warm-up takes for the chain's slowest pole to bring
/// a start state below [`SETTLED`] of itself; `None` when a pole is not
/// inside the unit circle (the state never settles).
fn warm_up_len(chain: &[Section]) -> Option<usize> {
    let radius = chain.iter().map(Section::pole_radius).fold(0.0, f64::max);
    if radius.is_nan() || radius >= 1.0 {
        return None;
    }
    if radius == 0.0 {
        return Some(2 * chain.len());
    }
    let len = (SETTLED.ln() / radius.ln()).ceil();
    (len.is_finite() && len < usize::MAX as f64).then_some(len as usize + 2 * chain.len())
}

/// One segment through the chain, its states carried on: four sections at
/// a time in AVX2 lanes where the CPU has them, the rest one at a time.
fn run_segment(chain: &mut [Section], data: &mut [f64], backward: bool) {
    #[cfg(target_arch = "x86_64")]
    if chain.len() >= 4 && data.len() >= 8 && std::arch::is_x86_feature_detected!("avx2") {
        let mut groups = chain.chunks_exact_mut(4);
        for group in groups.by_ref() {
            if let Ok(four) = <&mut [Section; 4]>::try_from(group) {
                // SAFETY: the CPU has AVX2 (asked just above).
                unsafe {
                    if backward {
                        lanes::run4::<true>(four, data);
                    } else {
                        lanes::run4::<false>(four, data);
                    }
                }
            }
        }
        let rest = groups.into_remainder();
        if !rest.is_empty() {
            run_iter(rest, data, backward);
        }
        return;
    }
    run_iter(chain, data, backward);
}

/// [`run_segment`] on two segments, each with its own chain: where the
/// CPU has AVX2, their lanes are interleaved on this thread.
fn run_segment_pair(
    first: (&mut [Section], &mut [f64]),
    second: (&mut [Section], &mut [f64]),
    backward: bool,
) {
    let ((chain_a, a), (chain_b, b)) = (first, second);
    #[cfg(target_arch = "x86_64")]
    if chain_a.len() >= 4
        && chain_a.len() == chain_b.len()
        && a.len() >= 8
        && b.len() >= 8
        && std::arch::is_x86_feature_detected!("avx2")
    {
        let mut groups_a = chain_a.chunks_exact_mut(4);
        let mut groups_b = chain_b.chunks_exact_mut(4);
        for (ga, gb) in groups_a.by_ref().zip(groups_b.by_ref()) {
            if let (Ok(fa), Ok(fb)) = (
                <&mut [Section; 4]>::try_from(ga),
                <&mut [Section; 4]>::try_from(gb),
            ) {
                // SAFETY: the CPU has AVX2 (asked just above).
                unsafe {
                    if backward {
                        lanes::run4_pair::<true>((fa, a), (fb, b));
                    } else {
                        lanes::run4_pair::<false>((fa, a), (fb, b));
                    }
                }
            }
        }
        let (rest_a, rest_b) = (groups_a.into_remainder(), groups_b.into_remainder());
        if !rest_a.is_empty() {
            run_iter(rest_a, a, backward);
            run_iter(rest_b, b, backward);
        }
        return;
    }
    run_segment(chain_a, a, backward);
    run_segment(chain_b, b, backward);
}

fn run_iter(chain: &mut [Section], data: &mut [f64], backward: bool) {
    if backward {
        run_chain(chain, data.iter_mut().rev());
    } else {
        run_chain(chain, data.iter_mut());
    }
}

/// Every sample of `samples`, in their order, through the chain, in place.
fn run_chain<'a>(chain: &mut [Section], samples: impl Iterator<Item = &'a mut f64>) {
    match chain.len() {
        1 => run_fixed::<1>(chain, samples),
        2 => run_fixed::<2>(chain, samples),
        3 => run_fixed::<3>(chain, samples),
        4 => run_fixed::<4>(chain, samples),
        5 => run_fixed::<5>(chain, samples),
        6 => run_fixed::<6>(chain, samples),
        7 => run_fixed::<7>(chain, samples),
        MAX_INLINE_SECTIONS => run_fixed::<MAX_INLINE_SECTIONS>(chain, samples),
        _ => {
            for x in samples {
                *x = chain.iter_mut().fold(*x, |v, s| s.step(v));
            }
        }
    }
}

/// [`run_chain`] for a chain of exactly `N` sections, copied into locals.
fn run_fixed<'a, const N: usize>(
    chain: &mut [Section],
    samples: impl Iterator<Item = &'a mut f64>,
) {
    let Ok(chain) = <&mut [Section; N]>::try_from(chain) else {
        return;
    };
    let mut local = *chain;
    for x in samples {
        let mut v = *x;
        for s in local.iter_mut() {
            v = s.step(v);
        }
        *x = v;
    }
    *chain = local;
}

#[cfg(target_arch = "x86_64")]
mod lanes {
    use std::arch::x86_64::*;

    use super::Section;

    /// Four sections in the four lanes of AVX2 vectors, lane `k` holding
    /// section `k` one sample behind lane `k - 1`, over one signal (from
    /// its last sample to its first when `REV`).
    struct Skewed<const REV: bool> {
        b0: __m256d,
        b1: __m256d,
        b2: __m256d,
        a1: __m256d,
        a2: __m256d,
        z0: __m256d,
        z1: __m256d,
        y: __m256d,
    }

    /// The signal's `i`-th sample in the order of the pass.
    #[inline(always)]
    fn at<const REV: bool>(n: usize, i: usize) -> usize {
        if REV {
            n - 1 - i
        } else {
            i
        }
    }

    fn lanes_of(v: __m256d) -> [f64; 4] {
        let mut out = [0.0; 4];
        // SAFETY: `out` holds four f64, the store is unaligned.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
        out
    }

    impl<const REV: bool> Skewed<REV> {
        /// The first three steps, where the skew leaves lanes without a
        /// sample, section by section; `data` holds at least 4 samples.
        #[target_feature(enable = "avx2")]
        fn start(chain: &mut [Section; 4], data: &[f64]) -> Self {
            let n = data.len();
            let mut last = [0.0f64; 4];
            for i in 0..3 {
                for k in (0..=i).rev() {
                    let x = if k == 0 {
                        data[at::<REV>(n, i)]
                    } else {
                        last[k - 1]
                    };
                    last[k] = chain[k].step(x);
                }
            }
            let lane = |f: fn(&Section) -> f64| {
                _mm256_set_pd(f(&chain[3]), f(&chain[2]), f(&chain[1]), f(&chain[0]))
            };
            Self {
                b0: lane(|s| s.b[0]),
                b1: lane(|s| s.b[1]),
                b2: lane(|s| s.b[2]),
                a1: lane(|s| s.a1),
                a2: lane(|s| s.a2),
                z0: lane(|s| s.z0),
                z1: lane(|s| s.z1),
                y: _mm256_set_pd(last[3], last[2], last[1], last[0]),
            }
        }

        /// Step `i` (3 <= i < n): sample `i` into lane 0, lane `k - 1`'s
        /// output into lane `k`, and the chain's output for sample `i - 3`
        /// written back.
        #[inline]
        #[target_feature(enable = "avx2")]
        fn step(&mut self, data: &mut [f64], i: usize) {
            let n = data.len();
            let shifted = _mm256_permute4x64_pd::<0b10_01_00_00>(self.y);
            let x = _mm256_blend_pd::<0b0001>(shifted, _mm256_set1_pd(data[at::<REV>(n, i)]));
            self.y = _mm256_add_pd(_mm256_mul_pd(self.b0, x), self.z0);
            self.z0 = _mm256_add_pd(
                _mm256_sub_pd(_mm256_mul_pd(self.b1, x), _mm256_mul_pd(self.a1, self.y)),
                self.z1,
            );
            self.z1 = _mm256_sub_pd(_mm256_mul_pd(self.b2, x), _mm256_mul_pd(self.a2, self.y));
            let high = _mm256_extractf128_pd::<1>(self.y);
            data[at::<REV>(n, i - 3)] = _mm_cvtsd_f64(_mm_unpackhi_pd(high, high));
        }

        /// The last three steps section by section, and the states back
        /// into the chain.
        #[target_feature(enable = "avx2")]
        fn finish(self, chain: &mut [Section; 4], data: &mut [f64]) {
            let n = data.len();
            let mut last = lanes_of(self.y);
            for (s, (z0, z1)) in chain
                .iter_mut()
                .zip(lanes_of(self.z0).into_iter().zip(lanes_of(self.z1)))
            {
                s.z0 = z0;
                s.z1 = z1;
            }
            // Step i: lane k still has sample i - k when i - k < n.
            for i in n..n + 3 {
                for k in ((i + 1 - n)..4).rev() {
                    last[k] = chain[k].step(last[k - 1]);
                }
                data[at::<REV>(n, i - 3)] = last[3];
            }
        }
    }

    /// Four sections over `data` (at least 4 samples).
    #[target_feature(enable = "avx2")]
    pub(super) fn run4<const REV: bool>(chain: &mut [Section; 4], data: &mut [f64]) {
        let mut lanes = Skewed::<REV>::start(chain, data);
        for i in 3..data.len() {
            lanes.step(data, i);
        }
        lanes.finish(chain, data);
    }

    /// [`run4`] on two signals at once, each with its own chain: the two
    /// recursions interleaved, so that one's latency hides the other's (the
    /// same operations on each, so the same bits as one after the other).
    #[target_feature(enable = "avx2")]
    pub(super) fn run4_pair<const REV: bool>(
        first: (&mut [Section; 4], &mut [f64]),
        second: (&mut [Section; 4], &mut [f64]),
    ) {
        let ((chain_a, a), (chain_b, b)) = (first, second);
        let mut lanes_a = Skewed::<REV>::start(chain_a, a);
        let mut lanes_b = Skewed::<REV>::start(chain_b, b);
        let both = a.len().min(b.len());
        for i in 3..both {
            lanes_a.step(a, i);
            lanes_b.step(b, i);
        }
        for i in both.max(3)..a.len() {
            lanes_a.step(a, i);
        }
        for i in both.max(3)..b.len() {
            lanes_b.step(b, i);
        }
        lanes_a.finish(chain_a, a);
        lanes_b.finish(chain_b, b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain(len: usize) -> Vec<Section> {
        (0..len)
            .map(|k| {
                let k = k as f64;
                Section {
                    b: [0.2 + 0.01 * k, -0.1 * k, -0.2],
                    a1: -1.5 + 0.05 * k,
                    a2: 0.7 - 0.02 * k,
                    z0: 0.1 * k,
                    z1: -0.05,
                }
            })
            .collect()
    }

    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn state_bits(c: &[Section]) -> Vec<(u64, u64)> {
        c.iter().map(|s| (s.z0.to_bits(), s.z1.to_bits())).collect()
    }

    /// The lanes (one signal, or two interleaved of different lengths) give
    /// the scalar loop's outputs and end states to the bit, both ways, for
    /// chains of one to nine sections (lanes for each four, the rest one
    /// by one) and signals from 8 samples up.
    #[test]
    fn emg_lanes_give_the_scalar_loops_bits() {
        for len in 1..=9 {
            for (n_a, n_b) in [(8, 8), (9, 1000), (1000, 11), (4099, 4099)] {
                for backward in [false, true] {
                    let (a, b) = (noise(n_a, 7 + len as u64), noise(n_b, 99));
                    let (mut scalar_a, mut scalar_b) = (a.clone(), b.clone());
                    let (mut ca, mut cb) = (chain(len), chain(len));
                    run_iter(&mut ca, &mut scalar_a, backward);
                    run_iter(&mut cb, &mut scalar_b, backward);

                    let mut lanes_a = a.clone();
                    let mut la = chain(len);
                    run_segment(&mut la, &mut lanes_a, backward);
                    assert_eq!(
                        bits(&lanes_a),
                        bits(&scalar_a),
                        "{len} sections, one signal"
                    );
                    assert_eq!(state_bits(&la), state_bits(&ca));

                    let (mut pair_a, mut pair_b) = (a.clone(), b.clone());
                    let (mut pa, mut pb) = (chain(len), chain(len));
                    run_segment_pair((&mut pa, &mut pair_a), (&mut pb, &mut pair_b), backward);
                    assert_eq!(
                        bits(&pair_a),
                        bits(&scalar_a),
                        "{len} sections, pair {n_a}/{n_b}"
                    );
                    assert_eq!(
                        bits(&pair_b),
                        bits(&scalar_b),
                        "{len} sections, pair {n_a}/{n_b}"
                    );
                    assert_eq!(state_bits(&pa), state_bits(&ca));
                    assert_eq!(state_bits(&pb), state_bits(&cb));
                }
            }
        }
    }

    /// The warm-up is long enough for the slowest pole and refused where a
    /// pole is on or outside the unit circle.
    #[test]
    fn emg_warm_up_follows_the_slowest_pole() {
        let mut slow = chain(1);
        // Poles 0.99 (twice): 0.99^w <= 1e-40 needs w >= 9165.
        slow[0].a1 = -1.98;
        slow[0].a2 = 0.9801;
        let w = warm_up_len(&slow).unwrap();
        assert!((9165..9175).contains(&w), "{w}");
        slow[0].a2 = 1.0;
        slow[0].a1 = 0.0;
        assert_eq!(warm_up_len(&slow), None);
    }
}
