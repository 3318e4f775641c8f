//! CPU throughput, one thread unless the name says `par`: every benchmark evaluates the
//! same `N` points (uniform in `[-256, 256)^3`, f32, widened exactly for the f64 ones)
//! into an output slice. Criterion reports elements/s = samples/s.
//!
//! `cargo bench -p inoise` (add `--features rayon` for the parallel batch);
//! `INOISE_BENCH_N=1048576 cargo bench -p inoise` for a smaller set.
//!
//! FastNoise2 (C++, SIMD; crate `fastnoise2` 0.3.2, FastNoise2 0.10.0) joins both groups
//! under `RUSTFLAGS="--cfg inoise_fastnoise2"`: its Perlin node over the same points (its
//! position-array call takes them as x, y, z slices, like `inoise_batch_soa_f32`), one
//! thread. Its gradients are hashed with multiplies, not Perlin's permutation, so its
//! values differ from Improved Noise's: the rows compare speed only.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkGroup, Criterion, SamplingMode, Throughput, measurement::WallTime};
use fastnoise_lite::{FastNoiseLite, NoiseType};
use inoise::batch::{Isa, noise2_batch_f32_with, noise3_batch_f32_with};
use inoise::prng::SplitMix64;
use inoise::{Noise, noise3_batch_f32, noise3_batch_soa_f32};
use noise::NoiseFn;

fn points(n: usize) -> Vec<[f32; 3]> {
    let mut r = SplitMix64::new(2002);
    (0..n).map(|_| [0; 3].map(|_: i32| (r.next_f64() as f32 * 2.0 - 1.0) * 256.0)).collect()
}

fn scalar<T: Copy, R>(g: &mut BenchmarkGroup<WallTime>, name: &str, pts: &[[T; 3]], f: impl Fn([T; 3]) -> R)
where
    R: Default + Clone,
{
    let mut out = vec![R::default(); pts.len()];
    g.bench_function(name, |b| {
        b.iter(|| {
            for (o, p) in out.iter_mut().zip(pts) {
                *o = f(black_box(*p));
            }
            black_box(&out);
        })
    });
}

fn bench(c: &mut Criterion) {
    let n = std::env::var("INOISE_BENCH_N").ok().and_then(|s| s.parse().ok()).unwrap_or(4_194_304usize);
    let p32 = points(n);
    let p64: Vec<[f64; 3]> = p32.iter().map(|p| p.map(f64::from)).collect();
    let (xs, ys, zs): (Vec<f32>, Vec<f32>, Vec<f32>) =
        (p32.iter().map(|p| p[0]).collect(), p32.iter().map(|p| p[1]).collect(), p32.iter().map(|p| p[2]).collect());

    let mut g = c.benchmark_group("noise3");
    g.throughput(Throughput::Elements(n as u64))
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));

    let perlin = Noise::PERLIN;
    scalar(&mut g, "inoise_f64", &p64, |p| inoise::noise3(p[0], p[1], p[2]));
    scalar(&mut g, "inoise_f32", &p32, |p| inoise::noise3_f32(p[0], p[1], p[2]));
    scalar(&mut g, "inoise_expanded_f64", &p64, |p| inoise::noise3_expanded(p[0], p[1], p[2]));
    scalar(&mut g, "inoise_expanded_f32", &p32, |p| inoise::noise3_expanded_f32(p[0], p[1], p[2]));
    scalar(&mut g, "inoise_classic_f64", &p64, |p| inoise::classic3(p[0], p[1], p[2]));
    scalar(&mut g, "inoise_classic_f32", &p32, |p| inoise::classic3_f32(p[0], p[1], p[2]));

    let mut out = vec![0.0f32; n];
    g.bench_function("inoise_batch_f32", |b| {
        b.iter(|| {
            noise3_batch_f32(&perlin, black_box(&p32), &mut out).unwrap();
            black_box(&out);
        })
    });
    g.bench_function("inoise_batch_soa_f32", |b| {
        b.iter(|| {
            noise3_batch_soa_f32(&perlin, black_box(&xs), &ys, &zs, &mut out).unwrap();
            black_box(&out);
        })
    });
    for (name, isa) in [
        ("inoise_batch_f32_avx512", Isa::Avx512),
        ("inoise_batch_f32_avx2", Isa::Avx2),
        ("inoise_batch_f32_avx2_loads", Isa::Avx2Loads),
        ("inoise_batch_f32_portable", Isa::Portable),
    ] {
        // A copy this processor lacks would run the next one down under its name.
        if !isa.available() {
            continue;
        }
        g.bench_function(name, |b| {
            b.iter(|| {
                noise3_batch_f32_with(isa, &perlin, black_box(&p32), &mut out).unwrap();
                black_box(&out);
            })
        });
    }
    // A period other than 256 on one axis: no pair table, the 14 lookups of the walk.
    let p128 = Noise::PERLIN.periodic([128, 256, 256]).unwrap();
    for (name, isa) in
        [("inoise_batch_f32_avx2_period128", Isa::Avx2), ("inoise_batch_f32_avx2_loads_period128", Isa::Avx2Loads)]
    {
        g.bench_function(name, |b| {
            b.iter(|| {
                noise3_batch_f32_with(isa, &p128, black_box(&p32), &mut out).unwrap();
                black_box(&out);
            })
        });
    }
    #[cfg(feature = "rayon")]
    g.bench_function("inoise_batch_f32_par", |b| {
        b.iter(|| {
            inoise::batch::noise3_batch_f32_par(&perlin, black_box(&p32), &mut out).unwrap();
            black_box(&out);
        })
    });

    let np = noise::Perlin::new(0);
    scalar(&mut g, "noise_0.9_perlin_f64", &p64, |p| np.get(p));

    let mut fnl = FastNoiseLite::new();
    fnl.set_noise_type(Some(NoiseType::Perlin));
    fnl.set_frequency(Some(1.0));
    scalar(&mut g, "fastnoise_lite_perlin_f32", &p32, |p| fnl.get_noise_3d(p[0], p[1], p[2]));
    #[cfg(inoise_fastnoise2)]
    {
        let fn2 = fastnoise2_perlin();
        g.bench_function("fastnoise2_perlin_f32", |b| {
            b.iter(|| {
                fn2.gen_position_array_3d(&mut out, black_box(&xs), &ys, &zs, 0.0, 0.0, 0.0, FASTNOISE2_SEED);
                black_box(&out);
            })
        });
    }
    g.finish();

    // 2-D against 3-D at the same (x, y): the 2-D walk is the 3-D one at z = 0 without its
    // far face, so this is what dropping it buys (the 3-D rows take z = 0 too, and random z).
    let mut g = c.benchmark_group("noise2");
    g.throughput(Throughput::Elements(n as u64))
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let q32: Vec<[f32; 2]> = p32.iter().map(|p| [p[0], p[1]]).collect();
    let q64: Vec<[f64; 2]> = q32.iter().map(|p| p.map(f64::from)).collect();
    scalar2(&mut g, "inoise_noise2_f64", &q64, |p| inoise::noise2(p[0], p[1]));
    scalar2(&mut g, "inoise_noise3_z0_f64", &q64, |p| inoise::noise3(p[0], p[1], 0.0));
    scalar2(&mut g, "inoise_noise2_f32", &q32, |p| inoise::noise2_f32(p[0], p[1]));
    scalar2(&mut g, "inoise_noise3_z0_f32", &q32, |p| inoise::noise3_f32(p[0], p[1], 0.0));
    scalar(&mut g, "inoise_noise3_f32", &p32, |p| inoise::noise3_f32(p[0], p[1], p[2]));
    scalar2(&mut g, "inoise_noise2_grad_f32", &q32, |p| inoise::noise2_grad_f32(p[0], p[1]));
    scalar2(&mut g, "inoise_noise3_grad_z0_f32", &q32, |p| inoise::noise3_grad_f32(p[0], p[1], 0.0));
    g.bench_function("inoise_noise2_batch_f32", |b| {
        b.iter(|| {
            inoise::batch::noise2_batch_f32(&perlin, black_box(&q32), &mut out).unwrap();
            black_box(&out);
        })
    });
    g.bench_function("inoise_noise3_batch_f32", |b| {
        b.iter(|| {
            noise3_batch_f32(&perlin, black_box(&p32), &mut out).unwrap();
            black_box(&out);
        })
    });
    // Each kernel copy in 2-D and in 3-D, and a period other than 256 (no pair tables).
    let copies =
        [("avx512", Isa::Avx512), ("avx2", Isa::Avx2), ("avx2_loads", Isa::Avx2Loads), ("portable", Isa::Portable)];
    for (name, isa) in copies.into_iter().filter(|(_, isa)| isa.available()) {
        g.bench_function(format!("inoise_noise2_batch_f32_{name}"), |b| {
            b.iter(|| {
                noise2_batch_f32_with(isa, &perlin, black_box(&q32), &mut out).unwrap();
                black_box(&out);
            })
        });
        g.bench_function(format!("inoise_noise3_batch_f32_{name}"), |b| {
            b.iter(|| {
                noise3_batch_f32_with(isa, &perlin, black_box(&p32), &mut out).unwrap();
                black_box(&out);
            })
        });
    }
    let p128 = Noise::PERLIN.periodic([128, 256, 256]).unwrap();
    g.bench_function("inoise_noise2_batch_f32_period128", |b| {
        b.iter(|| {
            noise2_batch_f32_with(Isa::best_2d(&p128), &p128, black_box(&q32), &mut out).unwrap();
            black_box(&out);
        })
    });
    scalar2(&mut g, "fastnoise_lite_perlin_2d_f32", &q32, |p| fnl.get_noise_2d(p[0], p[1]));
    #[cfg(inoise_fastnoise2)]
    {
        let fn2 = fastnoise2_perlin();
        g.bench_function("fastnoise2_perlin_2d_f32", |b| {
            b.iter(|| {
                fn2.gen_position_array_2d(&mut out, black_box(&xs), &ys, 0.0, 0.0, FASTNOISE2_SEED);
                black_box(&out);
            })
        });
    }
    g.finish();
}

/// FastNoise2's seed for its rows (any: the speed does not depend on it).
#[cfg(inoise_fastnoise2)]
const FASTNOISE2_SEED: i32 = 1337;

/// FastNoise2's Perlin node, at the SIMD level FastNoise2 picks at run time (the widest this
/// processor has).
#[cfg(inoise_fastnoise2)]
fn fastnoise2_perlin() -> fastnoise2::generator::GeneratorWrapper<fastnoise2::SafeNode> {
    use fastnoise2::generator::Generator;
    fastnoise2::generator::perlin::perlin().build()
}

fn scalar2<T: Copy, R>(g: &mut BenchmarkGroup<WallTime>, name: &str, pts: &[[T; 2]], f: impl Fn([T; 2]) -> R)
where
    R: Default + Clone,
{
    let mut out = vec![R::default(); pts.len()];
    g.bench_function(name, |b| {
        b.iter(|| {
            for (o, p) in out.iter_mut().zip(pts) {
                *o = f(black_box(*p));
            }
            black_box(&out);
        })
    });
}

fn main() {
    #[cfg(not(inoise_fastnoise2))]
    eprintln!(
        "noise: for FastNoise2's rows, RUSTFLAGS=\"--cfg inoise_fastnoise2\" cargo bench -p inoise (needs cmake, libclang-dev)"
    );
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
