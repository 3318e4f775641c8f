//! The f64 reference against Perlin's published values and against a literal
//! transcription of his 2002 Java reference code (an independent path: it shares
//! nothing with the crate but the permutation table, which the published values pin).
#![allow(clippy::approx_constant, reason = "3.14 is Perlin's published test input, not pi")]

use inoise::prng::SplitMix64;
use inoise::tables::{P, PERM};
use inoise::{Noise, noise3, noise3_cell, noise3_cell_f32, noise3_f32};

/// Perlin's `ImprovedNoise.noise`, transcribed line by line (Java's `(int)` saturates,
/// as Rust's `as i32` does).
fn java_noise(mut x: f64, mut y: f64, mut z: f64) -> f64 {
    fn fade(t: f64) -> f64 {
        t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
    }
    fn lerp(t: f64, a: f64, b: f64) -> f64 {
        a + t * (b - a)
    }
    fn grad(hash: usize, x: f64, y: f64, z: f64) -> f64 {
        let h = hash & 15;
        let u = if h < 8 { x } else { y };
        let v = if h < 4 {
            y
        } else if h == 12 || h == 14 {
            x
        } else {
            z
        };
        (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
    }
    let p = |i: usize| P[i] as usize;
    let xi = (x.floor() as i32 & 255) as usize;
    let yi = (y.floor() as i32 & 255) as usize;
    let zi = (z.floor() as i32 & 255) as usize;
    x -= x.floor();
    y -= y.floor();
    z -= z.floor();
    let (u, v, w) = (fade(x), fade(y), fade(z));
    let a = p(xi) + yi;
    let aa = p(a) + zi;
    let ab = p(a + 1) + zi;
    let b = p(xi + 1) + yi;
    let ba = p(b) + zi;
    let bb = p(b + 1) + zi;
    lerp(
        w,
        lerp(
            v,
            lerp(u, grad(p(aa), x, y, z), grad(p(ba), x - 1.0, y, z)),
            lerp(u, grad(p(ab), x, y - 1.0, z), grad(p(bb), x - 1.0, y - 1.0, z)),
        ),
        lerp(
            v,
            lerp(u, grad(p(aa + 1), x, y, z - 1.0), grad(p(ba + 1), x - 1.0, y, z - 1.0)),
            lerp(u, grad(p(ab + 1), x, y - 1.0, z - 1.0), grad(p(bb + 1), x - 1.0, y - 1.0, z - 1.0)),
        ),
    )
}

fn same_bits(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits()
}

fn uniform(r: &mut SplitMix64, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * r.next_f64()
}

#[test]
fn published_values() {
    assert_eq!(noise3(3.14, 42.0, 7.0), 0.13691995878400012);
    assert_eq!(noise3(0.5, 0.5, 0.5), -0.25);
}

#[test]
fn permutation_is_the_standard_one() {
    let mut seen = [false; 256];
    PERM.iter().for_each(|&v| seen[v as usize] = true);
    assert!(seen.iter().all(|&s| s));
    assert_eq!((PERM[0], PERM[1], PERM[254], PERM[255]), (151, 160, 156, 180));
    assert!((0..256).all(|i| P[i] == P[i + 256]));
}

#[test]
fn bit_identical_to_the_java_reference() {
    let mut r = SplitMix64::new(7);
    let scales = [1.0, 10.0, 300.0, 1e4, 1e6, 2e9];
    for i in 0..400_000 {
        let s = scales[i % scales.len()];
        let (x, y, z) = (uniform(&mut r, -s, s), uniform(&mut r, -s, s), uniform(&mut r, -s, s));
        let (a, b) = (noise3(x, y, z), java_noise(x, y, z));
        assert!(same_bits(a, b), "({x}, {y}, {z}): {a:e} vs reference {b:e}");
    }
    // Faces, lattice points, halves and values just below an integer.
    for k in -20..20 {
        for f in [0.0, 0.5, 1e-300, 1.0 - f64::EPSILON / 2.0, 0.999_999_999] {
            let x = k as f64 + f;
            for (y, z) in [(0.25, 0.75), (-3.5, 100.125), (x, x)] {
                assert!(same_bits(noise3(x, y, z), java_noise(x, y, z)), "({x}, {y}, {z})");
            }
        }
    }
}

#[test]
fn zero_at_every_lattice_point() {
    let mut r = SplitMix64::new(3);
    for _ in 0..10_000 {
        let c = [0; 3].map(|_: i32| (r.next_u64() % 4001) as f64 - 2000.0);
        assert_eq!(noise3(c[0], c[1], c[2]), 0.0, "{c:?}");
        assert_eq!(noise3_f32(c[0] as f32, c[1] as f32, c[2] as f32), 0.0, "{c:?}");
    }
}

#[test]
fn period_256_on_every_axis() {
    let mut r = SplitMix64::new(4);
    for _ in 0..20_000 {
        let p = [0; 3].map(|_: i32| uniform(&mut r, -100.0, 100.0));
        let n = noise3(p[0], p[1], p[2]);
        for a in 0..3 {
            let mut q = p;
            q[a] += 256.0 * (1 + (r.next_u64() % 8)) as f64;
            // Shifting by a multiple of 256 keeps the fraction exact only when the sum is;
            // compare the fraction-exact cell form, which is exact by construction.
            let cell = [0, 1, 2].map(|k: usize| q[k].floor() as i32);
            let frac = [0, 1, 2].map(|k: usize| q[k] - q[k].floor());
            let base = noise3_cell(cell, frac);
            let back = noise3_cell([0, 1, 2].map(|k: usize| cell[k] - if k == a { 256 * 1000 } else { 0 }), frac);
            assert!(same_bits(base, back));
            assert!((base - n).abs() < 1e-9, "{p:?} axis {a}: {base} vs {n}");
        }
    }
}

#[test]
fn cell_entry_point_equals_the_plain_one() {
    let mut r = SplitMix64::new(5);
    for _ in 0..100_000 {
        let p = [0; 3].map(|_: i32| uniform(&mut r, -1e5, 1e5));
        assert!(same_bits(Noise::PERLIN.noise_cell([0; 3], p), noise3(p[0], p[1], p[2])));
        let c = [0, 1, 2].map(|k: usize| p[k].floor() as i32);
        let f = [0, 1, 2].map(|k: usize| p[k] - p[k].floor());
        assert!(same_bits(noise3_cell(c, f), noise3(p[0], p[1], p[2])));
        // An integer part carried in the fraction moves to the cell.
        assert!(same_bits(noise3_cell([c[0] - 3, c[1], c[2]], [f[0] + 3.0, f[1], f[2]]), noise3_cell(c, f)));
    }
    // At 10^9 the cell form keeps the fraction that the plain f32 form loses.
    let frac = [0.3f32, 0.6, 0.9];
    let far = noise3_cell_f32([1_000_000_000; 3], frac);
    let wrapped = noise3_cell_f32([1_000_000_000 % 256; 3], frac);
    assert_eq!(far.to_bits(), wrapped.to_bits());
    assert!(far != 0.0);
    let plain = noise3_f32(1e9 + 0.3, 1e9 + 0.6, 1e9 + 0.9);
    assert_eq!(plain, 0.0, "1e9 + 0.3 rounds to a lattice point in f32");
}

#[test]
fn edge_cases_where_the_reference_is_silent() {
    let n = Noise::PERLIN;
    // NaN and infinities: NaN out.
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(noise3(bad, 0.5, 0.5).is_nan());
        assert!(noise3(0.5, 0.5, bad).is_nan());
        assert!(noise3_f32(bad as f32, 0.5, 0.5).is_nan());
    }
    // Signed zero: -0 is the lattice point 0.
    assert_eq!(noise3(-0.0, -0.0, -0.0), 0.0);
    assert!(same_bits(noise3(-0.0, 0.3, 0.7), noise3(0.0, 0.3, 0.7)));
    // |x| >= 2^31: exact wrapping keeps the period (Java's saturating cast would not).
    for k in [31, 40, 51] {
        let big = 2f64.powi(k);
        assert!(same_bits(noise3(big + 0.5, 0.3, 0.7), noise3(0.5, 0.3, 0.7)), "2^{k}");
        assert!(same_bits(noise3(-big + 3.25, 0.3, 0.7), noise3(3.25, 0.3, 0.7)), "-2^{k}");
    }
    // 2^31 + 5.5: cell 5, where Java's cast would give cell 255.
    let x = 2f64.powi(31) + 5.5;
    assert!(same_bits(noise3(x, 0.3, 0.7), noise3(5.5, 0.3, 0.7)));
    assert!(!same_bits(noise3(x, 0.3, 0.7), java_noise(x, 0.3, 0.7)));
    // Beyond 2^52 every double is an integer, and far enough out a multiple of 256:
    // the point lies on the lattice plane x = 0.
    let on_plane = noise3(0.0, 0.3, 0.7);
    assert_ne!(on_plane, 0.0);
    assert!(same_bits(noise3(1e300, 0.3, 0.7), on_plane));
    assert!(same_bits(n.noise([f64::MAX, 0.3, 0.7]), on_plane));
    assert_eq!(noise3_f32(3e38, 0.3, 0.7).to_bits(), noise3_f32(0.0, 0.3, 0.7).to_bits());
    // The largest values the f64 cell computation meets: beyond 2^63, 2^k mod 256 = 0.
    let periodic = Noise::PERLIN.periodic([3, 256, 256]).unwrap();
    assert!(same_bits(
        periodic.noise([2f64.powi(70) + 0.0, 0.3, 0.7]),
        periodic.noise([(1u128 << 70) as f64 % 3.0, 0.3, 0.7])
    ));
}
