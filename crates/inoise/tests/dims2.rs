//! 2-D Improved Noise is the 3-D function at `z = 0` (docs/SPEC.md §14), fractals have a
//! frequency and a normalisation (§8), and the tiling fractals tile. The 2-D functions are
//! held to the 3-D walk, an independent path (it is held to Perlin's code in reference.rs).
#![allow(clippy::approx_constant, reason = "3.14 is Perlin's published test input, not pi")]

use inoise::prng::SplitMix64;
use inoise::{Contracted32, Fractal, Ftz32, Noise, Shape};

/// Equal bits, or both zeros, or both NaN.
fn same64(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0) || (a.is_nan() && b.is_nan())
}

fn same32(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0) || (a.is_nan() && b.is_nan())
}

/// Points of every kind: uniform in a few ranges, lattice points, halves, huge, special.
fn points(n: usize) -> Vec<[f64; 2]> {
    let mut rng = SplitMix64::new(0x2d);
    let mut u = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let mut v: Vec<[f64; 2]> = Vec::new();
    for i in 0..n {
        let scale = [1.0, 16.0, 300.0, 1e5, 1e9][i % 5];
        v.push([(u() - 0.5) * 2.0 * scale, (u() - 0.5) * 2.0 * scale]);
    }
    for i in -4..=4 {
        for j in -4..=4 {
            v.push([i as f64, j as f64]);
            v.push([i as f64 * 0.5, j as f64 * 0.25]);
        }
    }
    let special = [0.0, -0.0, 1e-310, -1e-45, 255.999, 256.0, 1e20, -1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    for &a in &special {
        for &b in &special {
            v.push([a, b]);
        }
    }
    v
}

fn noises() -> Vec<Noise> {
    vec![
        Noise::PERLIN,
        Noise::seeded(1),
        Noise::seeded(0xfeed),
        Noise::seeded(9).periodic([5, 12, 3]).unwrap(),
        Noise::PERLIN.periodic([256, 1, 1]).unwrap(),
    ]
}

#[test]
fn noise2_is_noise3_at_z_0_in_f64_and_f32() {
    let (mut n64, mut n32) = (0, 0);
    for noise in noises() {
        for p in points(4000) {
            for z in [0.0, -0.0] {
                let (a, b) = (noise.noise2(p), noise.noise([p[0], p[1], z]));
                assert!(same64(a, b), "{noise:?} {p:?} z={z}: {a:e} vs {b:e}");
                n64 += 1;
                let q = [p[0] as f32, p[1] as f32];
                let (a, b) = (noise.noise2(q), noise.noise([q[0], q[1], z as f32]));
                assert!(same32(a, b), "{noise:?} {q:?}: {a:e} vs {b:e}");
                n32 += 1;
            }
        }
    }
    assert!(n64 > 40_000 && n32 == n64);
}

#[test]
fn only_the_sign_of_a_zero_may_differ() {
    // The 3-D z step adds `0 * (b - a)`: a -0 face value becomes +0 where b - a > 0.
    let mut differ = 0;
    for noise in noises() {
        for p in points(4000) {
            let (a, b) = (noise.noise2(p), noise.noise([p[0], p[1], 0.0]));
            if a.to_bits() != b.to_bits() && !(a.is_nan() && b.is_nan()) {
                assert_eq!((a, b), (0.0, 0.0));
                differ += 1;
            }
        }
    }
    // Only zeros may differ, and they are rare (tests/batch.rs asserts that -0 results occur).
    assert!(differ < 100, "{differ}");
}

#[test]
fn nan_and_infinity_give_nan_in_both() {
    for p in [[f64::NAN, 0.5], [0.5, f64::INFINITY], [f64::NEG_INFINITY, f64::NAN]] {
        assert!(Noise::PERLIN.noise2(p).is_nan());
        assert!(Noise::PERLIN.noise([p[0], p[1], 0.0]).is_nan());
        assert!(Noise::PERLIN.noise2_grad(p).iter().all(|v| v.is_nan()));
    }
}

#[test]
fn the_gradient_is_the_3d_gradient_without_its_z_component() {
    for noise in noises() {
        for p in points(2000) {
            let g2 = noise.noise2_grad(p);
            let g3 = noise.noise_grad([p[0], p[1], 0.0]);
            for k in 0..3 {
                assert!(same64(g2[k], g3[k]), "{p:?} [{k}]: {:e} vs {:e}", g2[k], g3[k]);
            }
            assert!(same64(g2[0], noise.noise2(p)));
            let q = [p[0] as f32, p[1] as f32];
            let g2 = noise.noise2_grad(q);
            let g3 = noise.noise_grad([q[0], q[1], 0.0]);
            for k in 0..3 {
                assert!(same32(g2[k], g3[k]), "{q:?} [{k}]");
            }
        }
    }
}

/// The 3-D gradient's z component at z = 0 is the bilinear blend of the face corners'
/// gradient z components: from the definition, with Perlin's table and `GRAD16`.
#[test]
fn the_3d_z_component_at_z_0_is_the_blend_of_the_corner_z_gradients() {
    use inoise::tables::{GRAD16, PERM};
    let p = |i: usize| PERM[i & 255] as usize;
    let fade = |t: f64| t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    let mut nonzero = 0;
    for q in points(500).into_iter().filter(|q| q[0].abs() < 1e6 && q[1].abs() < 1e6) {
        let (xi, yi) = (q[0].floor(), q[1].floor());
        let (fx, fy) = (q[0] - xi, q[1] - yi);
        let (x, y) = ((xi as i64).rem_euclid(256) as usize, (yi as i64).rem_euclid(256) as usize);
        let gz = |dx: usize, dy: usize| GRAD16[p(p(p(x + dx) + y + dy)) & 15][2] as f64;
        let lerp = |t: f64, a: f64, b: f64| a + t * (b - a);
        let (u, v) = (fade(fx), fade(fy));
        let want = lerp(v, lerp(u, gz(0, 0), gz(1, 0)), lerp(u, gz(0, 1), gz(1, 1)));
        let got = Noise::PERLIN.noise_grad([q[0], q[1], 0.0])[3];
        assert!(same64(got, want), "{q:?}: {got} vs {want}");
        nonzero += (got != 0.0) as usize;
    }
    assert!(nonzero > 100, "the z component is not 0 in general: {nonzero}");
}

#[test]
fn device_models_agree_in_2d_too() {
    for p in points(1000) {
        let q = [p[0] as f32, p[1] as f32];
        let a: f32 = Noise::PERLIN.noise2(q.map(Ftz32::from)).into();
        let b: f32 = Noise::PERLIN.noise([q[0], q[1], 0.0].map(Ftz32::from)).into();
        assert!(same32(a, b), "{q:?}");
        let a: f32 = Noise::PERLIN.noise2(q.map(Contracted32::from)).into();
        let b: f32 = Noise::PERLIN.noise([q[0], q[1], 0.0].map(Contracted32::from)).into();
        assert!(same32(a, b), "{q:?}");
    }
}

#[test]
fn the_free_functions_are_perlins_table() {
    assert_eq!(inoise::noise2(3.14, 42.0), inoise::noise3(3.14, 42.0, 0.0));
    assert_eq!(inoise::noise2(0.5, 0.5), inoise::noise3(0.5, 0.5, 0.0));
    assert_eq!(inoise::noise2_f32(-7.25, 1.5).to_bits(), inoise::noise3_f32(-7.25, 1.5, 0.0).to_bits());
    let g = inoise::noise2_grad(1.3, 2.7);
    assert_eq!(g[..], inoise::noise3_grad(1.3, 2.7, 0.0)[..3]);
    let g = inoise::noise2_grad_f32(1.3, 2.7);
    assert_eq!(g[..], inoise::noise3_grad_f32(1.3, 2.7, 0.0)[..3]);
    // Hand value from the definition: at (0.5, 0.5) the four corners of the face of cell
    // (0, 0) have hashes P[P[P[x]+y]]; the fades are 0.5, so it is their mean.
    use inoise::tables::PERM;
    let p = |i: usize| PERM[i & 255] as usize;
    let h = |x: usize, y: usize| p(p(p(x) + y)) as u8;
    let c = [
        inoise::grad(h(0, 0), 0.5, 0.5, 0.0),
        inoise::grad(h(1, 0), -0.5, 0.5, 0.0),
        inoise::grad(h(0, 1), 0.5, -0.5, 0.0),
        inoise::grad(h(1, 1), -0.5, -0.5, 0.0),
    ];
    let want = (c[0] + 0.5 * (c[1] - c[0])) + 0.5 * ((c[2] + 0.5 * (c[3] - c[2])) - (c[0] + 0.5 * (c[1] - c[0])));
    assert_eq!(inoise::noise2(0.5, 0.5), want);
}

#[test]
fn fractals_have_a_frequency_and_a_normalisation() {
    let n = Noise::seeded(5);
    let f = Fractal { octaves: 3, frequency: 0.25, lacunarity: 2.0, gain: 0.5, offset: 1.0, normalize: false };
    let p = [1.3, -2.7, 0.4];
    let o = |k: f64| n.noise([p[0] * k, p[1] * k, p[2] * k]);
    let sum = o(0.25) + 0.5 * o(0.5) + 0.25 * o(1.0);
    assert_eq!(n.fbm(p, &f), sum);
    assert_eq!(n.fbm(p, &Fractal { normalize: true, ..f }), sum * (1.0 / 1.75));
    let r = |v: f64| (1.0 - v.abs()) * (1.0 - v.abs());
    let ridged = r(o(0.25)) + 0.5 * r(o(0.5)) + 0.25 * r(o(1.0));
    assert_eq!(n.ridged(p, &Fractal { normalize: true, ..f }), ridged * (1.0 / 1.75));
    let turb = o(0.25).abs() + 0.5 * o(0.5).abs() + 0.25 * o(1.0).abs();
    assert_eq!(n.turbulence(p, &Fractal { normalize: true, ..f }), turb * (1.0 / 1.75));
    // No octaves: 0, normalised or not.
    assert_eq!(n.fbm(p, &Fractal { octaves: 0, normalize: true, ..f }), 0.0);
    // The amplitude sum and its reciprocal, in f64 and in f32.
    assert_eq!(f.amplitude_sum::<f64>(), 1.75);
    assert_eq!(Fractal { gain: 0.6, ..f }.norm::<f64>(), 1.0 / ((1.0 + 0.6) + 0.6 * 0.6));
    let g = 0.6f32;
    assert_eq!(Fractal { gain: 0.6, ..f }.norm::<f32>(), 1.0f32 / ((1.0f32 + g) + g * g));
    // The default: frequency 1, not normalised, so the old sums are unchanged.
    let d = Fractal::default();
    assert_eq!((d.frequency, d.normalize), (1.0, false));
}

#[test]
fn normalised_fbm_stays_in_the_noise_range() {
    // noise-rs's Fbm divides by the amplitude sum too; ours stays within [-1, 1].
    let f = Fractal { octaves: 6, normalize: true, ..Fractal::default() };
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for p in points(20_000).into_iter().filter(|p| p[0].is_finite() && p[1].is_finite()) {
        let v = Noise::PERLIN.fbm2(p, &f);
        lo = lo.min(v);
        hi = hi.max(v);
    }
    assert!(-1.0 <= lo && hi <= 1.0, "{lo} {hi}");
}

#[test]
fn fractals_in_2d_are_the_3d_ones_at_z_0() {
    let f = Fractal { octaves: 5, frequency: 1.7, lacunarity: 1.9, gain: 0.55, offset: 0.9, normalize: true };
    for noise in noises() {
        for p in points(500) {
            for shape in [Shape::Fbm, Shape::Turbulence, Shape::Ridged] {
                let a = noise.fractal2(p, &f, shape);
                let b = noise.fractal([p[0], p[1], 0.0], &f, shape);
                assert!(same64(a, b), "{p:?} {shape:?}");
                let q = [p[0] as f32, p[1] as f32];
                let a = noise.fractal2(q, &f, shape);
                let b = noise.fractal([q[0], q[1], 0.0], &f, shape);
                assert!(same32(a, b), "{q:?} {shape:?}");
            }
        }
    }
}

#[test]
fn tiled_fractals_tile_and_are_periodic_noise_per_octave() {
    let f = Fractal { octaves: 4, ..Fractal::default() };
    let n = Noise::seeded(11);
    for p in points(300).into_iter().filter(|p| p[0].abs() < 100.0 && p[1].abs() < 100.0) {
        // On a 2^-12 grid, so that the shift by a tile below is exact in f32.
        let q = [((p[0] * 4096.0).round() / 4096.0) as f32, ((p[1] * 4096.0).round() / 4096.0) as f32];
        let a = n.tiled2(q, &f, Shape::Fbm, [8, 4]).unwrap();
        // Shifted by one tile along each axis.
        let b = n.tiled2([q[0] + 8.0, q[1] - 4.0], &f, Shape::Fbm, [8, 4]).unwrap();
        assert!(same32(a, b), "{q:?}: {a} vs {b}");
        // Each octave is `Noise::periodic` with period * 2^i.
        let mut want = 0.0f32;
        for i in 0..4 {
            let k = (1u32 << i) as f32;
            let o = n.clone().periodic([8 << i, 4 << i, 256]).unwrap().noise2([q[0] * k, q[1] * k]);
            want += 0.5f32.powi(i) * o;
        }
        assert!(same32(a, want), "{q:?}");
        let v = n.tiled3([q[0], q[1], 0.5], &f, Shape::Ridged, [2, 3, 4]).unwrap();
        let w = n.tiled3([q[0] - 2.0, q[1] + 3.0, 4.5], &f, Shape::Ridged, [2, 3, 4]).unwrap();
        assert!(same32(v, w), "{q:?}");
    }
    // Octave periods that are not whole or exceed 256 are refused, naming the octave.
    let e = n.tiled2([0.0f64, 0.0], &Fractal { lacunarity: 1.5, ..f }, Shape::Fbm, [4, 8]).unwrap_err();
    assert_eq!((e.octave, e.axis, e.period), (3, 0, 13.5));
    let e = n.tiled2([0.0f64, 0.0], &Fractal { lacunarity: 1.9, ..f }, Shape::Fbm, [8, 8]).unwrap_err();
    assert_eq!((e.octave, e.axis), (1, 0));
    let e = n.tiled2([0.0f64, 0.0], &f, Shape::Fbm, [64, 8]).unwrap_err();
    assert_eq!((e.octave, e.period), (3, 512.0));
    assert!(f.check_tiling::<f32, 2>([32, 32]).is_ok());
    assert!(f.check_tiling::<f32, 2>([33, 32]).is_err());
}
