//! Grid fills, one thread unless the name says `par`: every benchmark of a group evaluates
//! the same grid, `origin + (i, j) * step` (x fastest) at `z = 0` for the 2-D rows and
//! at `z = Z` for the 3-D ones, into an output slice. Criterion reports elements/s =
//! points/s, so rows of one group compare per point.
//!
//! Groups: `grid_256` (256 x 256, step 1/32: 8 x 8 cells, 32 points a cell along a row),
//! `grid_1024` (1024 x 1024, the same step), `grid_sparse` (256 x 256, step 1.37: a cell
//! boundary between almost every two points, the worst case for per-cell hashing).
//!
//! `cargo bench -p inoise --features rayon --bench grid` (without `rayon`: no `_par` row).
//!
//! FastNoise2 (C++, SIMD; crate `fastnoise2` 0.3.2, FastNoise2 0.10.0) joins every group
//! under `RUSTFLAGS="--cfg inoise_fastnoise2"`, one thread: its uniform-grid calls, whose
//! point `(i, j, k)` is `(start + [i, j, k]) as f32 * frequency`, with start 0 and frequency
//! `step`: the same f32 points as ours in 2-D. Its grid has no fractional start, so the 3-D
//! row puts a DomainOffset node `(0, 0, Z)` in front of Perlin (one more node call per SIMD
//! vector, three adds of which two add 0): the same points again. Its gradients are hashed
//! with multiplies, not Perlin's permutation, so its values differ from Improved Noise's:
//! the rows compare speed only.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkGroup, Criterion, SamplingMode, Throughput, measurement::WallTime};
use fastnoise_lite::{FastNoiseLite, NoiseType};
use inoise::batch::Isa;
use inoise::grid::{fill_grid_2d_with, fill_grid_3d_with};
use inoise::{Noise, noise2_batch_f32};
use noise::NoiseFn;
use noise::utils::{NoiseMapBuilder, PlaneMapBuilder};

/// The 3-D rows' z: not a lattice plane, so all eight corners matter.
const Z: f32 = 0.37;

fn bench_fn(g: &mut BenchmarkGroup<WallTime>, name: &str, mut f: impl FnMut()) {
    g.bench_function(name, |b| b.iter(&mut f));
}

fn group(c: &mut Criterion, name: &str, size: usize, step: f32, full: bool) {
    let (w, h) = (size, size);
    let n = w * h;
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(n as u64))
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    let perlin = Noise::PERLIN;
    let mut out = vec![0.0f32; n];
    let o = [0.0f32; 2];
    let s = [step; 2];

    let copies = [("", Isa::best()), ("_avx512", Isa::Avx512), ("_avx2", Isa::Avx2), ("_portable", Isa::Portable)];
    // A copy this processor lacks would run the next one down under its name.
    for (label, isa) in copies.into_iter().filter(|(_, isa)| isa.available()) {
        if !full && !label.is_empty() {
            continue;
        }
        bench_fn(&mut g, &format!("inoise_fill_grid_2d{label}"), || {
            fill_grid_2d_with(isa, &perlin, black_box(o), s, [w, h], &mut out).unwrap();
            black_box(&out);
        });
        bench_fn(&mut g, &format!("inoise_fill_grid_3d{label}"), || {
            fill_grid_3d_with(isa, &perlin, black_box([0.0, 0.0, Z]), [step, step, 1.0], [w, h, 1], &mut out).unwrap();
            black_box(&out);
        });
    }
    #[cfg(feature = "rayon")]
    {
        bench_fn(&mut g, "inoise_fill_grid_2d_par", || {
            inoise::fill_grid_2d_par(&perlin, black_box(o), s, [w, h], &mut out).unwrap();
            black_box(&out);
        });
        bench_fn(&mut g, "inoise_fill_grid_3d_par", || {
            inoise::fill_grid_3d_par(&perlin, black_box([0.0, 0.0, Z]), [step, step, 1.0], [w, h, 1], &mut out)
                .unwrap();
            black_box(&out);
        });
    }

    // The same points through the point-wise paths.
    let xs: Vec<f32> = (0..w).map(|i| (i as f32) * step).collect();
    let ys: Vec<f32> = (0..h).map(|j| (j as f32) * step).collect();
    if full {
        let pts: Vec<[f32; 2]> = ys.iter().flat_map(|&y| xs.iter().map(move |&x| [x, y])).collect();
        bench_fn(&mut g, "inoise_noise2_batch_f32", || {
            noise2_batch_f32(&perlin, black_box(&pts), &mut out).unwrap();
            black_box(&out);
        });
        bench_fn(&mut g, "inoise_noise2_f32_loop", || {
            for (o, p) in out.iter_mut().zip(&pts) {
                *o = perlin.noise2(black_box(*p));
            }
            black_box(&out);
        });
        bench_fn(&mut g, "inoise_noise3_f32_fn_loop", || {
            for (o, p) in out.iter_mut().zip(&pts) {
                let q = black_box([p[0], p[1], Z]);
                *o = inoise::noise3_f32(q[0], q[1], q[2]);
            }
            black_box(&out);
        });
        bench_fn(&mut g, "inoise_noise3_f32_loop", || {
            for (o, p) in out.iter_mut().zip(&pts) {
                *o = perlin.noise(black_box([p[0], p[1], Z]));
            }
            black_box(&out);
        });
    }

    // noise-rs 0.9: its plane builder (3-D noise at z = 0, f64) over the same bounds.
    let extent = step as f64 * size as f64;
    let mut map = |source: &dyn Fn() -> noise::utils::NoiseMap, name: &str| {
        g.bench_function(name, |b| b.iter(|| black_box(source())));
    };
    let np = noise::Perlin::new(0);
    map(
        &|| PlaneMapBuilder::<_, 3>::new(np).set_size(w, h).set_x_bounds(0.0, extent).set_y_bounds(0.0, extent).build(),
        "noise_0.9_planemap_perlin",
    );
    if full {
        map(
            &|| {
                PlaneMapBuilder::<_, 3>::new(Noise::PERLIN)
                    .set_size(w, h)
                    .set_x_bounds(0.0, extent)
                    .set_y_bounds(0.0, extent)
                    .build()
            },
            "noise_0.9_planemap_inoise_noisefn",
        );
        map(
            &|| {
                PlaneMapBuilder::new_fn(|p: [f64; 2]| np.get(p))
                    .set_size(w, h)
                    .set_x_bounds(0.0, extent)
                    .set_y_bounds(0.0, extent)
                    .build()
            },
            "noise_0.9_planemap_fn_perlin_2d",
        );
    }

    // fastnoise-lite: its Perlin (frequency 1, so the same points) in a loop over the grid.
    let mut fnl = FastNoiseLite::new();
    fnl.set_noise_type(Some(NoiseType::Perlin));
    fnl.set_frequency(Some(1.0));
    bench_fn(&mut g, "fastnoise_lite_perlin_2d", || {
        for (r, &y) in out.chunks_exact_mut(w).zip(&ys) {
            for (o, &x) in r.iter_mut().zip(&xs) {
                *o = fnl.get_noise_2d(black_box(x), y);
            }
        }
        black_box(&out);
    });
    bench_fn(&mut g, "fastnoise_lite_perlin_3d", || {
        for (r, &y) in out.chunks_exact_mut(w).zip(&ys) {
            for (o, &x) in r.iter_mut().zip(&xs) {
                *o = fnl.get_noise_3d(black_box(x), y, Z);
            }
        }
        black_box(&out);
    });

    #[cfg(inoise_fastnoise2)]
    {
        use fastnoise2::generator::{Generator, perlin::perlin};
        const SEED: i32 = 1337;
        let (wi, hi) = (i32::try_from(w).unwrap(), i32::try_from(h).unwrap());
        let fn2 = perlin().build();
        bench_fn(&mut g, "fastnoise2_perlin_grid_2d", || {
            fn2.gen_uniform_grid_2d(&mut out, black_box(0), 0, wi, hi, step, SEED);
            black_box(&out);
        });
        let fn2_z = perlin().domain_offset(0.0, 0.0, Z, 0.0).build();
        bench_fn(&mut g, "fastnoise2_perlin_grid_3d", || {
            fn2_z.gen_uniform_grid_3d(&mut out, black_box(0), 0, 0, wi, hi, 1, step, SEED);
            black_box(&out);
        });
    }
    g.finish();
}

fn main() {
    #[cfg(not(inoise_fastnoise2))]
    eprintln!(
        "grid: for FastNoise2's rows, RUSTFLAGS=\"--cfg inoise_fastnoise2\" cargo bench -p inoise (needs cmake, libclang-dev)"
    );
    let mut c = Criterion::default().configure_from_args();
    group(&mut c, "grid_256", 256, 1.0 / 32.0, true);
    group(&mut c, "grid_1024", 1024, 1.0 / 32.0, false);
    group(&mut c, "grid_sparse", 256, 1.37, false);
    c.final_summary();
}
