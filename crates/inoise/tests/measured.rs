//! The measured figures of `docs/SPEC.md` §10. Each test prints its figures
//! (`cargo test -p inoise --test measured -- --nocapture`) and asserts the ones SPEC states,
//! as SPEC states them: the largest value observed over the named points (at the printed
//! precision), or a bound together with its derivation.

use inoise::corpus::{cell_corpus, corpora, face_pairs};
use inoise::prng::SplitMix64;
use inoise::{Basis, Noise, noise3, noise3_cell, noise3_cell_f32, noise3_f32};

fn rand_point(r: &mut SplitMix64, s: f64) -> [f64; 3] {
    [0; 3].map(|_: i32| (r.next_f64() * 2.0 - 1.0) * s)
}

#[test]
fn analytic_gradient_matches_central_differences() {
    let mut r = SplitMix64::new(21);
    let h = 1e-5;
    let (mut worst, mut worst_classic, mut worst_f32) = (0f64, 0f64, 0f64);
    for _ in 0..100_000 {
        let p = rand_point(&mut r, 50.0);
        let g = Noise::PERLIN.noise_grad(p);
        let gc = Noise::PERLIN.classic_grad(p);
        assert_eq!(g[0].to_bits(), noise3(p[0], p[1], p[2]).to_bits(), "value part is noise3");
        let pf = p.map(|v| v as f32);
        let gf = Noise::PERLIN.noise_grad(pf);
        let gfw = Noise::PERLIN.noise_grad(pf.map(|v| v as f64));
        for a in 0..3 {
            let (mut lo, mut hi) = (p, p);
            lo[a] -= h;
            hi[a] += h;
            // Central differences only within one cell: skip points whose stencil crosses a face.
            if lo[a].floor() != hi[a].floor() {
                continue;
            }
            let fd = (Noise::PERLIN.noise(hi) - Noise::PERLIN.noise(lo)) / (2.0 * h);
            let fdc = (Noise::PERLIN.classic(hi) - Noise::PERLIN.classic(lo)) / (2.0 * h);
            worst = worst.max((fd - g[a + 1]).abs());
            worst_classic = worst_classic.max((fdc - gc[a + 1]).abs());
            worst_f32 = worst_f32.max((gf[a + 1] as f64 - gfw[a + 1]).abs());
        }
    }
    println!("gradient vs central differences (h = 1e-5): improved {worst:.3e}, classic {worst_classic:.3e}");
    println!("f32 gradient vs f64 gradient at the same points: {worst_f32:.3e}");
    // SPEC §10: largest observed over these 100,000 points (seed 21, [-50, 50)^3).
    assert_eq!(format!("{worst:.1e} {worst_classic:.1e}"), "1.9e-9 7.7e-10", "SPEC §10");
    assert_eq!(format!("{worst_f32:.1e}"), "4.2e-6", "SPEC §10");
}

/// Largest jumps of the second and first derivative along the face normal across cell
/// faces: the analytic derivatives at the face (the cell to the right) against one ulp
/// below it (the cell to the left).
fn second_derivative_jump(basis: Basis, samples: usize) -> (f64, f64) {
    let (mut d2_jump, mut d1_jump) = (0f64, 0f64);
    for f in face_pairs(22, samples, 100.0) {
        assert!(f.below[f.axis] < f.on[f.axis] && f.below[f.axis].floor() == f.on[f.axis] - 1.0);
        let rj = Noise::PERLIN.axis_derivatives(basis, f.on, f.axis);
        let lj = Noise::PERLIN.axis_derivatives(basis, f.below, f.axis);
        d1_jump = d1_jump.max((rj[1] - lj[1]).abs());
        d2_jump = d2_jump.max((rj[2] - lj[2]).abs());
    }
    (d2_jump, d1_jump)
}

#[test]
fn c2_continuity_improved_at_rounding_level_classic_not() {
    let (imp2, imp1) = second_derivative_jump(Basis::Improved, 60_000);
    let (cls2, cls1) = second_derivative_jump(Basis::Classic, 60_000);
    println!("largest jump across cell faces of d2n/dx2: improved {imp2:.3e}, classic {cls2:.3e}");
    println!("largest jump across cell faces of dn/dx:   improved {imp1:.3e}, classic {cls1:.3e}");
    // The left sample sits one ulp inside the face, where the quintic's second derivative
    // is 60 * ulp ~ 1e-12: the jump is the size of that offset, not of a discontinuity.
    assert!(imp2 < 1e-10, "improved noise is C2: {imp2}");
    assert!(cls2 > 1.0, "classic noise's second derivative jumps: {cls2}");
    assert!(imp1 < 1e-12 && cls1 < 1e-12, "both are C1");
    // SPEC §10 states the largest jumps over these 60,000 faces.
    assert_eq!(format!("{imp2:.1e} {cls2:.1} {imp1:.1e} {cls1:.1e}"), "1.8e-12 12.4 2.8e-15 1.2e-13", "SPEC §10");
}

/// A figure as docs/SPEC.md prints it: three significant digits.
fn sci(v: f64) -> String {
    format!("{v:.2e}")
}

/// The f32 profile against the f64 reference at the same points, per corpus of
/// `corpora(1, 200_000)` and the cell corpus: the largest |difference| of the value and of
/// any component of the analytic gradient. These are the figures of the table in
/// docs/SPEC.md §10, which states them as the largest differences observed over these
/// points (no bound is derived): the test holds the table to them.
#[test]
fn f32_profile_differences_from_the_reference_are_the_ones_spec_states() {
    // (corpus, max |value diff|, max |gradient diff|), as in docs/SPEC.md §10.
    const STATED: [(&str, &str, &str); 9] = [
        ("faces", "1.13e-6", "3.84e-6"),
        ("lattice", "0.00e0", "0.00e0"),
        ("tiny", "1.49e-6", "2.86e-6"),
        ("near_one", "1.19e-6", "2.86e-6"),
        ("negative", "1.13e-6", "3.34e-6"),
        ("large", "1.03e-6", "3.47e-6"),
        ("random", "1.10e-6", "3.52e-6"),
        ("subnormal", "1.52e-6", "5.29e-6"),
        ("cell_1e9", "2.44e-6", "7.63e-6"),
    ];
    let grad_diff = |a: [f32; 4], b: [f64; 4]| (1..4).map(|k| (a[k] as f64 - b[k]).abs()).fold(0f64, f64::max);
    let mut measured = Vec::new();
    for c in corpora(1, 200_000) {
        let (mut value, mut gradient) = ((0f64, [0f32; 3]), 0f64);
        for &p in &c.points {
            let a = noise3_f32(p[0], p[1], p[2]) as f64;
            let b = noise3(p[0] as f64, p[1] as f64, p[2] as f64);
            if (a - b).abs() > value.0 {
                value = ((a - b).abs(), p);
            }
            let g = grad_diff(Noise::PERLIN.noise_grad(p), Noise::PERLIN.noise_grad(p.map(|v| v as f64)));
            gradient = gradient.max(g);
        }
        println!("f32 vs f64 on {:>9}: value {:.3e} at {:?}, gradient {gradient:.3e}", c.name, value.0, value.1);
        measured.push((c.name.to_string(), sci(value.0), sci(gradient)));
    }
    let cells = cell_corpus(1, 200_000);
    let (mut value, mut gradient) = (0f64, 0f64);
    for &(c, f) in &cells.points {
        let a = noise3_cell_f32(c, f) as f64;
        let b = noise3_cell(c, f.map(|v| v as f64));
        value = value.max((a - b).abs());
        let g = grad_diff(Noise::PERLIN.noise_cell_grad(c, f), Noise::PERLIN.noise_cell_grad(c, f.map(|v| v as f64)));
        gradient = gradient.max(g);
    }
    println!("f32 vs f64 on {:>9}: value {value:.3e}, gradient {gradient:.3e}", cells.name);
    measured.push((cells.name.to_string(), sci(value), sci(gradient)));
    let stated: Vec<(String, String, String)> =
        STATED.iter().map(|(c, v, g)| (c.to_string(), v.to_string(), g.to_string())).collect();
    assert_eq!(measured, stated, "docs/SPEC.md §10's table is not what these points give");
}

#[test]
fn plain_f32_entry_point_loses_precision_as_coordinates_grow() {
    // The input quantisation, not the arithmetic: compare noise at x + 0.3 evaluated from
    // the f32-rounded coordinate with the exact point through the cell entry point.
    let mut r = SplitMix64::new(23);
    let mut stated = Vec::new();
    for mag in [1e2f64, 1e4, 1e6] {
        let mut worst = 0f64;
        for _ in 0..20_000 {
            let base = (mag * (1.0 + r.next_f64())).floor();
            let f = [r.next_f64(), r.next_f64(), r.next_f64()];
            let exact = noise3_cell([base as i32; 3], f);
            let rounded = [0, 1, 2].map(|k: usize| (base + f[k]) as f32);
            let v = noise3_f32(rounded[0], rounded[1], rounded[2]) as f64;
            worst = worst.max((v - exact).abs());
        }
        println!("plain f32 entry at |x| ~ {mag:e}: max |error| {worst:.3e}");
        assert!(worst > 1e-7, "{mag}");
        stated.push(format!("{worst:.1e}"));
    }
    // SPEC §10: largest observed over 20,000 points per magnitude (seed 23).
    assert_eq!(stated, ["3.0e-5", "3.1e-3", "2.1e-1"], "SPEC §10");
}

#[test]
fn range_stays_within_the_published_maximum() {
    let mut r = SplitMix64::new(24);
    let mut top: Vec<(f64, [f64; 3])> = Vec::new();
    let mut max = 0f64;
    let n = 2_000_000;
    for _ in 0..n {
        let p = rand_point(&mut r, 256.0);
        let v = noise3(p[0], p[1], p[2]).abs();
        max = max.max(v);
        if v > 0.95 {
            top.push((v, p));
        }
    }
    // Local search from the highest samples: gradient ascent on |n| with the analytic gradient.
    top.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut best = max;
    for &(_, start) in top.iter().take(300) {
        let mut p = start;
        let mut step = 0.01;
        for _ in 0..400 {
            let g = Noise::PERLIN.noise_grad(p);
            let s = g[0].signum();
            let q = [p[0] + step * s * g[1], p[1] + step * s * g[2], p[2] + step * s * g[3]];
            if noise3(q[0], q[1], q[2]).abs() > g[0].abs() {
                p = q;
            } else {
                step *= 0.5;
            }
        }
        best = best.max(noise3(p[0], p[1], p[2]).abs());
    }
    println!("max |noise3| over {n} random points: {max:.6}; after local search: {best:.7}");
    assert!(max <= 1.0363538 && best <= 1.0363538, "{max} {best}");
    // SPEC §10 states both as observed figures of Perlin's table.
    assert_eq!(format!("{max:.6} {best:.7}"), "0.989020 1.0176379", "SPEC §10");
}

/// The largest |noise| over every choice of the eight corner gradients (`12^8` of
/// them). For a fixed point the noise is `sum_c w_c (g_c . d_c)` with weights
/// `w_c >= 0`, so the best choice is separable: each corner takes the gradient that
/// maximises `g . d_c`. What remains is a 3-D maximisation over the cell, done by a
/// grid and a pattern search from its best points.
#[test]
fn exhaustive_gradient_choice_confirms_the_published_maximum() {
    let fade = |t: f64| inoise::Fade::Quintic.value(t);
    let grads = &inoise::tables::GRAD16[..12];
    let envelope = |p: [f64; 3]| -> f64 {
        let w = p.map(fade);
        let mut sum = 0.0;
        for c in 0..8 {
            let o = [c & 1, (c >> 1) & 1, (c >> 2) & 1].map(|b| b as f64);
            let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
            let weight: f64 = (0..3).map(|k| if o[k] == 1.0 { w[k] } else { 1.0 - w[k] }).product();
            let best = grads
                .iter()
                .map(|g| g[0] as f64 * d[0] + g[1] as f64 * d[1] + g[2] as f64 * d[2])
                .fold(f64::MIN, f64::max);
            sum += weight * best;
        }
        sum
    };
    let steps = 40;
    let mut starts: Vec<(f64, [f64; 3])> = Vec::new();
    for i in 0..=steps {
        for j in 0..=steps {
            for k in 0..=steps {
                let p = [i, j, k].map(|v| v as f64 / steps as f64);
                starts.push((envelope(p), p));
            }
        }
    }
    starts.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut best = (0f64, [0f64; 3]);
    for &(v0, p0) in starts.iter().take(24) {
        let (mut v, mut p, mut step) = (v0, p0, 1.0 / steps as f64);
        while step > 1e-9 {
            let mut moved = false;
            for a in 0..3 {
                for s in [-1.0, 1.0] {
                    let mut q = p;
                    q[a] = (q[a] + s * step).clamp(0.0, 1.0);
                    let vq = envelope(q);
                    if vq > v {
                        (v, p, moved) = (vq, q, true);
                    }
                }
            }
            if !moved {
                step *= 0.5;
            }
        }
        if v > best.0 {
            best = (v, p);
        }
    }
    println!("max over all 12^8 gradient choices: {:.7} at {:?}", best.0, best.1);
    assert!((best.0 - 1.03635).abs() < 5e-5, "published: about 1.03635; found {}", best.0);
    // SPEC §10 states the search's result and where it is.
    assert_eq!(format!("{:.7}", best.0), "1.0363538", "SPEC §10");
    assert_eq!(format!("{:.5} {:.1} {:.5}", best.1[0], best.1[1], best.1[2]), "0.35526 0.5 0.51851", "SPEC §10");
}
