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
            && same(n.noise_expanded(p), n.noise_expanded(q).get())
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
    // Measured with `inoise check` on SwiftShader (Subzero), an independent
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
const CONTRACTED_VALUE_TOLERANCE: f64 = inoise::profile::CONTRACTED_VALUE_TOLERANCE as f64;
const CONTRACTED_GRADIENT_TOLERANCE: f64 = inoise::profile::CONTRACTED_GRADIENT_TOLERANCE as f64;

/// docs/SPEC.md §13.2's table: per point set, the share of values bit-identical, the largest
/// |value diff|, the share of `noise_grad` results identical in all four, the largest
/// |gradient diff|, all as printed there (largest observed over these points).
const STATED_CONTRACTED: [(&str, &str, &str, &str, &str); 9] = [
    ("faces", "35.8%", "8.3e-7", "8.7%", "3.0e-6"),
    ("lattice", "100%", "0", "100%", "0"),
    ("tiny", "93.8%", "9.5e-7", "92.7%", "2.9e-6"),
    ("near_one", "57.9%", "1.1e-6", "48.9%", "2.1e-6"),
    ("negative", "23.5%", "1.0e-6", "2.1%", "2.7e-6"),
    ("large", "33.0%", "9.1e-7", "4.5%", "3.0e-6"),
    ("random", "23.1%", "1.1e-6", "2.0%", "3.3e-6"),
    ("subnormal", "71.3%", "8.2e-7", "54.3%", "5.5e-6"),
    ("uniform", "22.4%", "1.1e-6", "1.9%", "4.3e-6"),
];

#[test]
fn contracted_mirror_differs_and_stays_within_the_measured_bound() {
    let n = Noise::PERLIN;
    let mut sets: Vec<(&str, Vec<[f32; 3]>)> = corpora(1, 100_000).into_iter().map(|c| (c.name, c.points)).collect();
    sets.push(("uniform", uniform(100_000, 2002)));
    let (mut worst_v, mut worst_g, mut worst_classic) = (0f64, 0f64, 0f64);
    let pct = |share: f64| if share == 100.0 { "100%".to_string() } else { format!("{share:.1}%") };
    let sci = |v: f64| if v == 0.0 { "0".to_string() } else { format!("{v:.1e}") };
    let mut rows = Vec::new();
    let mut classic_uniform_same = 0.0;
    for (name, pts) in &sets {
        let (mut same_v, mut same_g, mut max_v, mut max_g) = (0usize, 0usize, 0f64, 0f64);
        let mut same_classic = 0usize;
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
            let (ce, cc) = (n.classic(*p), n.classic(q).get());
            same_classic += same(ce, cc) as usize;
            worst_classic = worst_classic.max((ce as f64 - cc as f64).abs());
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
            classic_uniform_same = share(same_classic);
        }
        worst_v = worst_v.max(max_v);
        worst_g = worst_g.max(max_g);
        rows.push((name.to_string(), pct(share(same_v)), sci(max_v), pct(share(same_g)), sci(max_g)));
    }
    let stated: Vec<_> = STATED_CONTRACTED
        .iter()
        .map(|r| (r.0.to_string(), r.1.to_string(), r.2.to_string(), r.3.to_string(), r.4.to_string()))
        .collect();
    assert_eq!(rows, stated, "docs/SPEC.md §13.2's table");
    println!("classic: max {worst_classic:.3e}, identical on uniform {classic_uniform_same:.1}%");
    assert_eq!(format!("{worst_v:.3e} {worst_g:.2e}"), "1.103e-6 5.50e-6", "SPEC §13.2: largest observed");
    assert_eq!(format!("{worst_classic:.1e} {classic_uniform_same:.1}%"), "2.1e-7 29.5%", "SPEC §13.2: classic");
    assert!(worst_v > 0.0 && worst_g > 0.0);
    assert!(worst_v <= CONTRACTED_VALUE_TOLERANCE, "{worst_v:e}");
    assert!(worst_g <= CONTRACTED_GRADIENT_TOLERANCE, "{worst_g:e}");
}

#[test]
fn contracted_mirror_is_exact_where_no_product_rounds() {
    // On the lattice every fraction is 0, so every product is exact and fusing changes nothing.
    let n = Noise::PERLIN;
    for p in [[0.0f32, 0.0, 0.0], [3.0, -7.0, 255.0], [0.5, 0.5, 0.5]] {
        assert!(same(n.noise(p), n.noise(p.map(Contracted32::from)).get()), "{p:?}");
    }
}

/// docs/SPEC.md §13.1's figures: over `corpora(1, 100000)`, the points where flushing
/// changes the value or the gradient, and the largest change of each (largest observed over
/// these points), per corpus that has any.
#[test]
fn flushing_changes_the_points_spec_states() {
    let n = Noise::PERLIN;
    let mut rows = Vec::new();
    for c in corpora(1, 100_000) {
        let (mut changed, mut max_v, mut max_g) = (0usize, 0f64, 0f64);
        for p in &c.points {
            let (e, f) = (n.noise_grad(*p), n.noise_grad(p.map(Ftz32::from)).map(f32::from));
            if !e.iter().zip(&f).all(|(a, b)| same(*a, *b)) {
                changed += 1;
            }
            max_v = max_v.max((e[0] as f64 - f[0] as f64).abs());
            for k in 1..4 {
                max_g = max_g.max((e[k] as f64 - f[k] as f64).abs());
            }
        }
        println!("flushing on {:>9}: {changed} points changed, value {max_v:.3e}, gradient {max_g:.3e}", c.name);
        if changed > 0 {
            rows.push(format!("{} {changed} {max_v:.1e} {max_g:.1e}", c.name));
        }
    }
    assert_eq!(
        rows,
        ["faces 30 4.5e-8 1.2e-7", "tiny 5645 1.2e-7 1.2e-7", "subnormal 25133 1.2e-7 4.8e-7"],
        "docs/SPEC.md §13.1"
    );
}
