//! Grid fills against the scalar f32 profile: at every point of the grid, the bits of
//! `Noise::noise2` / `Noise::noise` at `origin + (i as f32) * step` (computed here, per
//! point, in that form), for every kernel copy, and with rayon.

#![allow(clippy::approx_constant, reason = "3.14 is Perlin's published test input, not pi")]

use inoise::batch::Isa;
use inoise::grid::{fill_grid_2d_with, fill_grid_3d_with};
use inoise::{GridError, Noise, fill_grid_2d, fill_grid_3d};

/// Equal bits, or both NaN.
fn same(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

const COPIES: [Isa; 4] = [Isa::Portable, Isa::Avx2Loads, Isa::Avx2, Isa::Avx512];

/// Every entry point for a 2-D grid equals `noise.noise2` at each point.
fn check2(noise: &Noise, origin: [f32; 2], step: [f32; 2], size: [usize; 2]) -> usize {
    let [w, h] = size;
    let expect: Vec<f32> = (0..w * h)
        .map(|n| {
            let (i, j) = (n % w, n / w);
            noise.noise2([origin[0] + (i as f32) * step[0], origin[1] + (j as f32) * step[1]])
        })
        .collect();
    let mut outs = Vec::new();
    for isa in COPIES {
        let mut o = vec![f32::from_bits(0x7fc0_dead); w * h];
        fill_grid_2d_with(isa, noise, origin, step, size, &mut o).unwrap();
        outs.push((format!("{isa:?}"), o));
    }
    let mut o = vec![f32::from_bits(0x7fc0_dead); w * h];
    fill_grid_2d(noise, origin, step, size, &mut o).unwrap();
    outs.push(("best".into(), o));
    #[cfg(feature = "rayon")]
    {
        let mut o = vec![f32::from_bits(0x7fc0_dead); w * h];
        inoise::fill_grid_2d_par(noise, origin, step, size, &mut o).unwrap();
        outs.push(("par".into(), o));
    }
    for (name, o) in &outs {
        for (n, (&v, &e)) in o.iter().zip(&expect).enumerate() {
            assert!(
                same(v, e),
                "2-D {name} origin {origin:?} step {step:?} size {size:?} point ({}, {}): {v:e} ({:#010x}) vs {e:e} ({:#010x})",
                n % w,
                n / w,
                v.to_bits(),
                e.to_bits()
            );
        }
    }
    w * h
}

/// Every entry point for a 3-D grid equals `noise.noise` at each point.
fn check3(noise: &Noise, origin: [f32; 3], step: [f32; 3], size: [usize; 3]) -> usize {
    let [w, h, d] = size;
    let expect: Vec<f32> = (0..w * h * d)
        .map(|n| {
            let (i, j, k) = (n % w, (n / w) % h, n / (w * h));
            noise.noise([
                origin[0] + (i as f32) * step[0],
                origin[1] + (j as f32) * step[1],
                origin[2] + (k as f32) * step[2],
            ])
        })
        .collect();
    let mut outs = Vec::new();
    for isa in COPIES {
        let mut o = vec![f32::from_bits(0x7fc0_dead); w * h * d];
        fill_grid_3d_with(isa, noise, origin, step, size, &mut o).unwrap();
        outs.push((format!("{isa:?}"), o));
    }
    let mut o = vec![f32::from_bits(0x7fc0_dead); w * h * d];
    fill_grid_3d(noise, origin, step, size, &mut o).unwrap();
    outs.push(("best".into(), o));
    #[cfg(feature = "rayon")]
    {
        let mut o = vec![f32::from_bits(0x7fc0_dead); w * h * d];
        inoise::fill_grid_3d_par(noise, origin, step, size, &mut o).unwrap();
        outs.push(("par".into(), o));
    }
    for (name, o) in &outs {
        for (n, (&v, &e)) in o.iter().zip(&expect).enumerate() {
            assert!(
                same(v, e),
                "3-D {name} origin {origin:?} step {step:?} size {size:?} point {n}: {v:e} ({:#010x}) vs {e:e} ({:#010x})",
                v.to_bits(),
                e.to_bits()
            );
        }
    }
    w * h * d
}

#[test]
fn published_value_at_a_one_point_grid() {
    // Perlin's published noise(3.14, 42, 7) = 0.13691995878400012, in the f32 profile.
    let mut v = [0.0f32];
    fill_grid_3d(&Noise::PERLIN, [3.14, 42.0, 7.0], [1.0; 3], [1, 1, 1], &mut v).unwrap();
    assert!((v[0] as f64 - 0.13691995878400012).abs() < 1e-6, "{}", v[0]);
    // The 2-D grid is the 3-D one at z = 0 (the definition, docs/SPEC.md §14): equal
    // values (the sign of a zero aside, which `==` ignores).
    let (mut a, mut b) = ([0.0f32; 12], [0.0f32; 12]);
    fill_grid_2d(&Noise::PERLIN, [0.5, -2.25], [0.75, 0.5], [4, 3], &mut a).unwrap();
    fill_grid_3d(&Noise::PERLIN, [0.5, -2.25, 0.0], [0.75, 0.5, 1.0], [4, 3, 1], &mut b).unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x, y);
    }
}

#[test]
fn sizes_with_tails_and_tiles() {
    let n = Noise::PERLIN;
    let mut total = 0;
    // Widths around the lane counts (8, 16) and the column tile (256).
    for w in [1, 2, 7, 8, 9, 15, 16, 17, 31, 255, 256, 257, 513] {
        total += check2(&n, [0.1, 0.2], [1.0 / 32.0, 1.0 / 16.0], [w, 3]);
        total += check3(&n, [-0.3, 0.2, 5.5], [1.0 / 32.0, 0.37, 0.61], [w, 2, 2]);
    }
    for h in [0, 1, 5] {
        total += check2(&n, [0.0; 2], [0.5; 2], [19, h]);
        total += check3(&n, [0.0; 3], [0.5; 3], [19, 3, h]);
        total += check3(&n, [0.0; 3], [0.5; 3], [0, 3, h]);
    }
    assert!(total > 10_000, "{total}");
}

#[test]
fn origins_and_steps_of_every_kind() {
    let n = Noise::PERLIN;
    // Small, cell-sized and larger-than-a-cell steps, negative and zero steps, negative
    // origins, cells crossing zero and the 256 wrap.
    let steps = [1.0 / 64.0, 0.1, 0.999, 1.0, 1.37, 17.25, -0.3, 0.0, -2.5];
    let origins = [0.0, -0.0, -3.7, -255.9, 250.0, 1.0e4, -65_536.5];
    for (a, &s) in steps.iter().enumerate() {
        for (b, &o) in origins.iter().enumerate() {
            let t = steps[(a + b) % steps.len()];
            check2(&n, [o, -o * 0.5], [s, t], [37, 9]);
            check3(&n, [o, 1.5 - o, o * 0.25], [s, t, -s], [21, 5, 3]);
        }
    }
}

#[test]
fn huge_nan_and_infinite_origins_and_steps() {
    let n = Noise::PERLIN;
    let odd = [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::MAX,
        -3.0e38,
        2_147_483_648.0,
        -2_147_483_648.0,
        2_147_483_520.0,
        1.0e9,
        -1.0e12,
        8_388_608.5,
        16_777_217.0,
        1.0e-45,
        -1.0e-45,
    ];
    for &v in &odd {
        for &s in &[0.5, 1.0e-3, 1.0e30, f32::INFINITY, f32::NAN, -1.0e9] {
            check2(&n, [v, 0.25], [s, 0.5], [18, 3]);
            check2(&n, [0.25, v], [0.5, s], [18, 3]);
            check2(&n, [v, v], [s, s], [5, 5]);
            check3(&n, [v, 0.5, -0.5], [s, 0.5, 0.5], [17, 2, 2]);
            check3(&n, [0.5, v, 0.5], [0.5, s, 0.5], [17, 2, 2]);
            check3(&n, [0.5, 0.5, v], [0.5, 0.5, s], [17, 2, 2]);
        }
    }
}

#[test]
fn seeded_and_periodic_noises() {
    for seed in [0, 1, 7, 2002, u64::MAX] {
        let n = Noise::seeded(seed);
        check2(&n, [-3.3, 7.1], [0.07, 0.19], [70, 6]);
        check3(&n, [-3.3, 7.1, 0.4], [0.07, 0.19, 0.3], [70, 3, 3]);
    }
    for period in [[1, 1, 1], [2, 3, 5], [5, 7, 3], [256, 1, 13], [8, 8, 8], [255, 256, 129], [100, 16, 256]] {
        for seed in [0, 42] {
            let n = Noise::seeded(seed).periodic(period).unwrap();
            // Across several periods, from negative coordinates, with steps that land on
            // and between cell edges.
            check2(&n, [-20.25, -9.5], [0.25, 0.7], [300, 5]);
            check3(&n, [-20.25, -9.5, -7.0], [0.25, 0.7, 1.3], [130, 4, 4]);
        }
    }
}

#[test]
fn periodic_grid_tiles() {
    // A grid over exactly one period: its last column continues into its first, i.e. the
    // column after the last equals the first (an independent property of the definition).
    let n = Noise::PERLIN.periodic([4, 3, 256]).unwrap();
    let (w, h) = (65, 49);
    let mut o = vec![0.0f32; w * h];
    fill_grid_2d(&n, [0.0, 0.0], [4.0 / 64.0, 3.0 / 48.0], [w, h], &mut o).unwrap();
    for j in 0..h {
        assert_eq!(o[j * w].to_bits(), o[j * w + 64].to_bits(), "row {j}");
    }
    for i in 0..w {
        assert_eq!(o[i].to_bits(), o[48 * w + i].to_bits(), "column {i}");
    }
}

#[test]
fn length_mismatch_and_overflow_are_errors_and_write_nothing() {
    let n = Noise::PERLIN;
    let mut out = vec![7.0f32; 12];
    assert_eq!(
        fill_grid_2d(&n, [0.0; 2], [1.0; 2], [4, 4], &mut out),
        Err(GridError::Length { points: 16, output: 12 })
    );
    assert_eq!(
        fill_grid_3d(&n, [0.0; 3], [1.0; 3], [2, 3, 3], &mut out),
        Err(GridError::Length { points: 18, output: 12 })
    );
    assert_eq!(
        fill_grid_2d(&n, [0.0; 2], [1.0; 2], [usize::MAX, 2], &mut out),
        Err(GridError::TooLarge { size: [usize::MAX, 2, 1] })
    );
    assert_eq!(
        fill_grid_3d(&n, [0.0; 3], [1.0; 3], [1 << 40, 1 << 20, 1 << 10], &mut out),
        Err(GridError::TooLarge { size: [1 << 40, 1 << 20, 1 << 10] })
    );
    #[cfg(feature = "rayon")]
    {
        assert!(inoise::fill_grid_2d_par(&n, [0.0; 2], [1.0; 2], [5, 2], &mut out).is_err());
        assert!(inoise::fill_grid_3d_par(&n, [0.0; 3], [1.0; 3], [usize::MAX, 2, 2], &mut out).is_err());
    }
    assert!(out.iter().all(|&v| v == 7.0));
    let e = GridError::Length { points: 16, output: 12 }.to_string();
    assert!(e.contains("16") && e.contains("12"), "{e}");
    // An empty grid with an empty slice is fine.
    fill_grid_2d(&n, [0.0; 2], [1.0; 2], [0, 9], &mut []).unwrap();
}

#[cfg(feature = "rayon")]
#[test]
fn parallel_fill_over_many_tasks() {
    // More rows than one task holds, widths that do and do not divide the task size.
    let n = Noise::seeded(3);
    check2(&n, [-1.0, 2.0], [1.0 / 40.0, 1.0 / 30.0], [1000, 70]);
    check3(&n, [-1.0, 2.0, 3.0], [1.0 / 40.0, 1.0 / 30.0, 0.2], [333, 40, 5]);
}
