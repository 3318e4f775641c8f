//! How throughput is measured, for `bench` and `paper`: the points kernels are timed on,
//! and timed CPU runs (after one warm-up run) in M samples/s.

use inoise::prng::SplitMix64;
use inoise_shaders::Point;
use std::time::Instant;

/// The median of `v` (its upper middle for an even length); `v` must not be empty.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `n` points with x, y, z uniform in [-256, 256) and 0 after, the same for every run (a fixed
/// seed): every point kernel is timed on them, whatever its dimension (a 2-D kernel reads x
/// and y), and the CPU paths on their x, y, z.
pub fn points(n: u64) -> Vec<Point> {
    let mut r = SplitMix64::new(0xbe_c4);
    (0..n)
        .map(|_| {
            let [x, y, z] = [0; 3].map(|_: i32| (r.next_f64() * 512.0 - 256.0) as f32);
            [x, y, z, 0.0]
        })
        .collect()
}

/// The median throughput of `repeat` timed runs of `f` (which returns the samples it made).
pub fn time_cpu(repeat: u64, f: impl FnMut() -> u64) -> f64 {
    median(time_cpu_runs(repeat, f))
}

/// The throughputs (M samples/s) of `repeat` timed runs of `f`, after one untimed run.
pub fn time_cpu_runs(repeat: u64, mut f: impl FnMut() -> u64) -> Vec<f64> {
    let mut v = Vec::new();
    for run in 0..=repeat {
        let t = Instant::now();
        let n = f();
        if run > 0 {
            v.push(n as f64 / t.elapsed().as_secs_f64() / 1e6);
        }
    }
    v
}

/// `pairs` interleaved timed runs of `a` then `b` (after one untimed run of each): each pair's
/// two throughputs (M samples/s), measured back to back, so a load that changes during the
/// measurement weighs on both of a pair alike and their ratio stays meaningful.
pub fn time_cpu_pairs(pairs: u64, mut a: impl FnMut() -> u64, mut b: impl FnMut() -> u64) -> Vec<(f64, f64)> {
    let once = |f: &mut dyn FnMut() -> u64| {
        let t = Instant::now();
        let n = f();
        n as f64 / t.elapsed().as_secs_f64() / 1e6
    };
    once(&mut a);
    once(&mut b);
    (0..pairs).map(|_| (once(&mut a), once(&mut b))).collect()
}
