//! The device models of `docs/SPEC.md` §13: `Ftz32` (a device that flushes subnormals) and
//! `Contracted32` (a compiler that fuses multiply-adds), held to the exact f32 profile where
//! they must equal it, to a real device's published values, and to the measured bound.

use inoise::corpus::corpora;
use inoise::prng::SplitMix64;
use inoise::{Contracted32, Fractal, Ftz32, Noise};

fn same(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0)
}

fn uniform(n: usize, seed: u64) -> Vec<[f32; 3]> {
    let mut r = SplitMix64::new(seed);
    (0..n).map(|_| [0; 3].map(|_: i32| (r.next_f64() * 512.0 - 256.0) as f32)).collect()
}

/// Points at which no stage of the walk meets a subnormal: uniform points and every corpus
/// but `tiny` and `subnormal`, less the `faces` points on the plane 0 (`±1e-45` is one ulp
/// off it). Elsewhere every fraction is 0 or at least 2^-30 (checked), far above the 2^-42
/// below which the fade underflows, so no fade, product or sum of the walk comes near 2^-126.
fn normal_points() -> Vec<[f32; 3]> {
    let mut pts = uniform(100_000, 7);
    for c in corpora(1, 50_000) {
        if c.name != "tiny" && c.name != "subnormal" {
            pts.extend(c.points.into_iter().filter(|p| !p.iter().any(|v| v.is_subnormal())));
        }
    }
    let frac = |v: f32| v - v.floor();
    assert!(pts.iter().flatten().all(|&v| frac(v) == 0.0 || frac(v) >= 2f32.powi(-30)));
    pts
}

#[test]
fn ftz_mirror_equals_f32_wherever_no_subnormal_appears() {
    let n = Noise::PERLIN;
    let periodic = Noise::seeded(5).periodic([16, 7, 256]).unwrap();
    let fr = Fractal::default();
    for p in normal_points() {
        let q = p.map(Ftz32::from);
        let ok = same(n.noise(p), n.noise(q).get())
            && same(n.noise_gp(p), n.noise_gp(q).get())
            && same(n.classic(p), n.classic(q).get())
            && same(periodic.noise(p), periodic.noise(q).get())
            && same(n.fbm(p, &fr), n.fbm(q, &fr).get())
            && n.noise_grad(p).iter().zip(n.noise_grad(q)).all(|(a, b)| same(*a, b.get()))
            && n.classic_grad(p).iter().zip(n.classic_grad(q)).all(|(a, b)| same(*a, b.get()));
        assert!(ok, "Ftz32 differs from f32 at {p:?}");
        let (cell, frac) = (p.map(|v| v.floor() as i32), p.map(|v| v - v.floor()));
        assert!(same(n.noise_cell(cell, frac), n.noise_cell(cell, frac.map(Ftz32::from)).get()), "{p:?}");
    }
}

#[test]
fn ftz_values_are_never_subnormal_and_differ_where_subnormals_appear() {
    let n = Noise::PERLIN;
    let c = corpora(1, 20_000).into_iter().find(|c| c.name == "subnormal").unwrap();
    let mut differ = 0;
    for p in &c.points {
        let q = p.map(Ftz32::from);
        let v = n.noise_grad(q);
        assert!(v.iter().all(|x| !x.get().is_subnormal()), "{p:?}");
        differ += !same(n.noise(*p), n.noise(q).get()) as usize;
    }
    println!("Ftz32 differs from f32 at {differ} of {} subnormal-corpus points", c.points.len());
    assert!(differ > 100, "{differ}");
}

#[test]
fn ftz_mirror_reproduces_swiftshader() {
    // Published by issue 10 from `inoise check` on SwiftShader (Subzero), an independent
    // implementation: the device's bits, and the exact profile's.
    let n = Noise::PERLIN;
    let tiny = [1.148e-41f32, 3.0092655e-36, 9.1835e-41];
    assert_eq!(n.noise(tiny), 1.03315e-40);
    assert_eq!(n.noise(tiny.map(Ftz32::from)).get().to_bits(), 0);
    // `-1e-45` flushed is `-0`, in cell 0 with fraction 0, not cell -1 (255) with fraction
    // `1 - 1e-45` (= 1.0 after rounding): the same point, rounded differently.
    let face = [-236.69675f32, -128.27658, -1e-45];
    assert_eq!(n.noise(face).to_bits(), 0xbe79c9b8);
    assert_eq!(n.noise(face.map(Ftz32::from)).get().to_bits(), 0xbe79c9ba);
}

/// SPEC §13.2: the largest |Contracted32 - f32| observed over `corpora(1, 100_000)` and
/// 100,000 uniform points, value and gradient components.
const CONTRACTED_VALUE_BOUND: f64 = inoise::profile::CONTRACTED_VALUE_BOUND as f64;
const CONTRACTED_GRADIENT_BOUND: f64 = inoise::profile::CONTRACTED_GRADIENT_BOUND as f64;

#[test]
fn contracted_mirror_differs_and_stays_within_the_measured_bound() {
    let n = Noise::PERLIN;
    let mut sets: Vec<(&str, Vec<[f32; 3]>)> = corpora(1, 100_000).into_iter().map(|c| (c.name, c.points)).collect();
    sets.push(("uniform", uniform(100_000, 2002)));
    let (mut worst_v, mut worst_g) = (0f64, 0f64);
    for (name, pts) in &sets {
        let (mut same_v, mut same_g, mut max_v, mut max_g) = (0usize, 0usize, 0f64, 0f64);
        for p in pts {
            let q = p.map(Contracted32::from);
            let (e, c) = (n.noise_grad(*p), n.noise_grad(q).map(f32::from));
            assert!(same(c[0], n.noise(q).get()), "value part of the gradient walk at {p:?}");
            same_v += same(e[0], c[0]) as usize;
            same_g += e.iter().zip(&c).all(|(a, b)| same(*a, *b)) as usize;
            max_v = max_v.max((e[0] as f64 - c[0] as f64).abs());
            for k in 1..4 {
                max_g = max_g.max((e[k] as f64 - c[k] as f64).abs());
            }
        }
        let share = |k: usize| 100.0 * k as f64 / pts.len() as f64;
        println!(
            "contracted vs f32 on {name:>9}: value identical {:5.1}%, max {max_v:.3e}; all four identical {:5.1}%, gradient max {max_g:.3e}",
            share(same_v),
            share(same_g)
        );
        if *name == "uniform" {
            // A contracting compiler changes most results: the guarantee is lost, not merely weakened.
            assert!(share(same_v) < 50.0, "{}", share(same_v));
        }
        worst_v = worst_v.max(max_v);
        worst_g = worst_g.max(max_g);
    }
    assert!(worst_v > 0.0 && worst_g > 0.0);
    assert!(worst_v <= CONTRACTED_VALUE_BOUND, "{worst_v:e}");
    assert!(worst_g <= CONTRACTED_GRADIENT_BOUND, "{worst_g:e}");
}

#[test]
fn contracted_mirror_is_exact_where_no_product_rounds() {
    // On the lattice every fraction is 0, so every product is exact and fusing changes nothing.
    let n = Noise::PERLIN;
    for p in [[0.0f32, 0.0, 0.0], [3.0, -7.0, 255.0], [0.5, 0.5, 0.5]] {
        assert!(same(n.noise(p), n.noise(p.map(Contracted32::from)).get()), "{p:?}");
    }
}
