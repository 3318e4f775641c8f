//! The batch API against the scalar f32 profile: the same bits at every point.

use inoise::batch::{Isa, noise2_batch_f32_with, noise3_batch_f32_with};
use inoise::corpus::corpora;
use inoise::prng::SplitMix64;
use inoise::{BatchError, Noise, noise2_batch_f32, noise3_batch_f32, noise3_batch_soa_f32, noise3_f32};

/// Equal bits, or both NaN.
fn same(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Both entry points (AoS and SoA) at `points` equal `noise.noise` bit for bit.
fn check(noise: &Noise, points: &[[f32; 3]], what: &str) {
    let mut out = vec![f32::from_bits(0x7fc0_dead); points.len()];
    noise3_batch_f32(noise, points, &mut out).unwrap();
    let (xs, ys, zs): (Vec<f32>, Vec<f32>, Vec<f32>) = (
        points.iter().map(|p| p[0]).collect(),
        points.iter().map(|p| p[1]).collect(),
        points.iter().map(|p| p[2]).collect(),
    );
    let mut soa = vec![f32::from_bits(0x7fc0_dead); points.len()];
    noise3_batch_soa_f32(noise, &xs, &ys, &zs, &mut soa).unwrap();
    // Each kernel copy this processor can run (the others fall back to one it can).
    let copies: Vec<Vec<f32>> = [Isa::Portable, Isa::Avx2Loads, Isa::Avx2, Isa::Avx512]
        .into_iter()
        .map(|isa| {
            let mut o = vec![f32::from_bits(0x7fc0_dead); points.len()];
            noise3_batch_f32_with(isa, noise, points, &mut o).unwrap();
            o
        })
        .collect();
    for (i, p) in points.iter().enumerate() {
        let s = noise.noise(*p);
        for (c, o) in copies.iter().enumerate() {
            assert!(same(o[i], s), "{what} #{i} {p:?}: copy {c} {:e} vs {s:e}", o[i]);
        }
        assert!(same(out[i], s), "{what} #{i} {p:?}: batch {:e} vs scalar {s:e}", out[i]);
        assert!(same(soa[i], s), "{what} #{i} {p:?}: soa {:e} vs scalar {s:e}", soa[i]);
    }
    #[cfg(feature = "rayon")]
    {
        let mut par = vec![0.0f32; points.len()];
        inoise::batch::noise3_batch_f32_par(noise, points, &mut par).unwrap();
        let mut par_soa = vec![0.0f32; points.len()];
        inoise::batch::noise3_batch_soa_f32_par(noise, &xs, &ys, &zs, &mut par_soa).unwrap();
        for (i, p) in points.iter().enumerate() {
            assert!(same(par[i], out[i]), "{what} #{i} {p:?}: par");
            assert!(same(par_soa[i], out[i]), "{what} #{i} {p:?}: par soa");
        }
    }
}

fn uniform(r: &mut SplitMix64, n: usize) -> Vec<[f32; 3]> {
    (0..n)
        .map(|i| {
            let s = [1.0f32, 16.0, 256.0, 65536.0, 1e7][i % 5];
            [0; 3].map(|_: i32| (r.next_f64() as f32 * 2.0 - 1.0) * s)
        })
        .collect()
}

#[test]
fn bit_identical_over_the_corpora_and_uniform_points() {
    let mut total = 0;
    for c in corpora(1, 400_000) {
        check(&Noise::PERLIN, &c.points, c.name);
        total += c.points.len();
    }
    let mut r = SplitMix64::new(6);
    let points = uniform(&mut r, 4_194_304 - total.min(2_000_000));
    check(&Noise::PERLIN, &points, "uniform");
    total += points.len();
    assert!(total >= 4_000_000, "{total}");
    // Also the free function, on a slice of them.
    let mut out = vec![0.0; 1000];
    noise3_batch_f32(&Noise::PERLIN, &points[..1000], &mut out).unwrap();
    for (p, v) in points.iter().zip(out) {
        assert!(same(v, noise3_f32(p[0], p[1], p[2])));
    }
}

/// A way of writing the reference walk in f32 (Perlin's Java code transcribed, as
/// `tests/reference.rs` does in f64, period 256): `order[0]` is the axis interpolated
/// innermost; `flip` negates the corner contribution of one gradient slot; `lerp`
/// interpolates. Only the reference's own way is Improved Noise's f32 profile.
struct Walk {
    order: [usize; 3],
    flip: Option<u8>,
    lerp: fn(f32, f32, f32) -> f32,
}

const REFERENCE: Walk = Walk { order: [0, 1, 2], flip: None, lerp: |t, a, b| a + t * (b - a) };

impl Walk {
    fn at(&self, p: [f32; 3]) -> f32 {
        fn grad(h: u8, x: f32, y: f32, z: f32) -> f32 {
            let h = h & 15;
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
        let perm = |i: usize| inoise::tables::P[i] as usize;
        let cell = p.map(|v| (v.floor() as i32 & 255) as usize);
        let f = p.map(|v| v - v.floor());
        let w = f.map(|t| t * t * t * (t * (t * 6.0 - 15.0) + 10.0));
        // Corner k is the far one along axis a where bit a of k is set.
        let mut c = [0.0f32; 8];
        for (k, c) in c.iter_mut().enumerate() {
            let far = |a: usize| (k >> a) & 1;
            let h = perm(perm(perm(cell[0] + far(0)) + cell[1] + far(1)) + cell[2] + far(2)) as u8;
            let d = [0, 1, 2].map(|a| f[a] - far(a) as f32);
            let g = grad(h, d[0], d[1], d[2]);
            *c = if self.flip == Some(h & 15) { -g } else { g };
        }
        let mut done = 0;
        for &a in &self.order {
            for k in 0..8 {
                if k & (1 << a) == 0 && k & done == 0 {
                    c[k] = (self.lerp)(w[a], c[k], c[k | 1 << a]);
                }
            }
            done |= 1 << a;
        }
        c[0]
    }
}

/// Both f32 walks (the batch's and `Noise::noise`'s) against an independent
/// transcription of the reference, on points where a change of interpolation order, of
/// the lerp's formula or of any one gradient slot changes some results (checked here).
/// So a change to what the batch writes again (its `grad`, its cell split, the order in
/// which it hands corners to `trilinear`) or to the walk both share fails this test.
#[test]
fn both_walks_equal_a_transcription_that_notices_a_changed_nesting_or_grad() {
    let mut r = SplitMix64::new(11);
    let mut points: Vec<[f32; 3]> = corpora(3, 50_000)
        .into_iter()
        .flat_map(|c| c.points)
        .filter(|p| p.iter().all(|v| v.abs() < 16_777_216.0))
        .collect();
    points.extend(uniform(&mut r, 200_000));
    let mut out = vec![0.0f32; points.len()];
    noise3_batch_f32(&Noise::PERLIN, &points, &mut out).unwrap();
    for (i, (p, &v)) in points.iter().zip(&out).enumerate() {
        let t = REFERENCE.at(*p);
        assert!(same(v, t), "#{i} {p:?}: batch {v:e} vs transcription {t:e}");
        assert!(same(noise3_f32(p[0], p[1], p[2]), t), "#{i} {p:?}: scalar vs transcription {t:e}");
    }
    let mut changes: Vec<(String, Walk)> = [[0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]]
        .into_iter()
        .map(|order| (format!("order {order:?}"), Walk { order, ..REFERENCE }))
        .collect();
    changes.push(("lerp (1-t)a + tb".into(), Walk { lerp: |t, a, b| (1.0 - t) * a + t * b, ..REFERENCE }));
    changes.push(("lerp b - (1-t)(b-a)".into(), Walk { lerp: |t, a, b| b - (1.0 - t) * (b - a), ..REFERENCE }));
    for h in 0..16 {
        changes.push((format!("grad slot {h} negated"), Walk { flip: Some(h), ..REFERENCE }));
    }
    for (what, walk) in &changes {
        let differ = points.iter().zip(&out).filter(|(p, v)| !same(walk.at(**p), **v)).count();
        eprintln!("{what}: {differ} of {} points differ", points.len());
        assert!(differ >= 100, "{what}: only {differ} points tell it from the reference");
    }
}

#[test]
fn seeded_and_periodic_noise() {
    let mut r = SplitMix64::new(7);
    let points = uniform(&mut r, 300_000);
    let faces = &corpora(2, 50_000)[0].points;
    for noise in [
        Noise::seeded(1),
        Noise::seeded(0xdead_beef),
        Noise::PERLIN.periodic([16, 32, 256]).unwrap(),
        Noise::PERLIN.periodic([5, 7, 256]).unwrap(),
        Noise::seeded(3).periodic([1, 255, 100]).unwrap(),
        Noise::seeded(4).periodic([128, 3, 1]).unwrap(),
    ] {
        check(&noise, &points, "uniform");
        check(&noise, faces, "faces");
    }
}

#[test]
fn every_length_and_every_lane() {
    let mut r = SplitMix64::new(8);
    let points = uniform(&mut r, 100);
    for n in 0..=points.len() {
        check(&Noise::PERLIN, &points[..n], "prefix");
        check(&Noise::PERLIN, &points[points.len() - n..], "suffix");
    }
}

#[test]
fn nan_infinities_huge_and_signed_zeros() {
    let specials = [
        0.0f32,
        -0.0,
        f32::NAN,
        -f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::MAX,
        f32::MIN,
        f32::MIN_POSITIVE,
        -f32::MIN_POSITIVE,
        f32::from_bits(1),
        -f32::from_bits(1),
        2_147_483_648.0,
        -2_147_483_648.0,
        (2_147_483_648.0f32).next_down(),
        (-2_147_483_648.0f32).next_up(),
        16_777_216.0,
        8_388_608.0,
        (8_388_608.0f32).next_down(),
        -(8_388_608.0f32).next_down(),
        -8_388_607.5,
        1e9,
        -1e9,
        3e38,
        0.5,
        -0.5,
        (1.0f32).next_down(),
        -(1.0f32).next_down(),
        (0.0f32).next_down(),
        -256.0,
        255.99998,
        1e-30,
        -1e-30,
    ];
    let mut points = Vec::new();
    for &a in &specials {
        for &b in &specials {
            points.push([a, b, 0.25]);
            points.push([0.7, a, b]);
            points.push([b, -3.3, a]);
        }
    }
    // One special lane among ordinary ones, at every lane position.
    let mut r = SplitMix64::new(9);
    for &s in &specials {
        for lane in 0..8 {
            for axis in 0..3 {
                let mut chunk = uniform(&mut r, 8);
                chunk[lane][axis] = s;
                points.extend(chunk);
            }
        }
    }
    for noise in
        [Noise::PERLIN, Noise::seeded(5).periodic([7, 256, 3]).unwrap(), Noise::PERLIN.periodic([64, 64, 64]).unwrap()]
    {
        check(&noise, &points, "specials");
    }
    let mut out = [0.0f32; 1];
    noise3_batch_f32(&Noise::PERLIN, &[[f32::NAN, 0.0, 0.0]], &mut out).unwrap();
    assert!(out[0].is_nan());
}

#[test]
fn length_mismatch_is_an_error_and_writes_nothing() {
    let points = [[0.5f32; 3]; 10];
    let mut out = [7.0f32; 9];
    let e = noise3_batch_f32(&Noise::PERLIN, &points, &mut out).unwrap_err();
    assert_eq!(e, BatchError { input: 10, output: 9 });
    assert_eq!(out, [7.0; 9]);
    assert_eq!(e.to_string(), "batch length mismatch: 10 input points, 9 output slots");
    let err: &dyn std::error::Error = &e;
    assert!(err.source().is_none());

    let xs = [0.5f32; 9];
    let ys = [0.5f32; 8];
    let e = noise3_batch_soa_f32(&Noise::PERLIN, &xs, &ys, &xs, &mut out).unwrap_err();
    assert_eq!(e, BatchError { input: 8, output: 9 });
    assert_eq!(out, [7.0; 9]);
    #[cfg(feature = "rayon")]
    {
        let e = inoise::batch::noise3_batch_f32_par(&Noise::PERLIN, &points, &mut out);
        assert_eq!(e.unwrap_err().input, 10);
        let e = inoise::batch::noise3_batch_soa_f32_par(&Noise::PERLIN, &xs, &ys, &xs, &mut out);
        assert_eq!(e.unwrap_err().input, 8);
        assert_eq!(out, [7.0; 9]);
    }
    // Empty is fine.
    noise3_batch_f32(&Noise::PERLIN, &[], &mut []).unwrap();
}

#[test]
fn kernel_copies() {
    assert!(Isa::Portable.available());
    assert!(Isa::best().available());
    let p128 = Noise::PERLIN.periodic([128, 256, 256]).unwrap();
    for noise in [&Noise::PERLIN, &p128] {
        let two = Isa::best_2d(noise);
        assert!(two.available());
        // The 2-D choice differs from the 3-D one only in giving up AVX-512F for the scalar loads.
        assert!(two == Isa::best() || (Isa::best(), two) == (Isa::Avx512, Isa::Avx2Loads));
    }
    // Where the register kernel runs, period 256 keeps it in 2-D.
    #[cfg(target_arch = "x86_64")]
    let vbmi = is_x86_feature_detected!("avx512vbmi") && is_x86_feature_detected!("avx512bw");
    #[cfg(not(target_arch = "x86_64"))]
    let vbmi = false;
    if Isa::best() == Isa::Avx512 && vbmi {
        assert_eq!(Isa::best_2d(&Noise::PERLIN), Isa::Avx512);
    }
    eprintln!(
        "batch kernel here: {:?}, in 2-D {:?}, with period 128 {:?} (avx2 {}, avx512f {}, vbmi {vbmi})",
        Isa::best(),
        Isa::best_2d(&Noise::PERLIN),
        Isa::best_2d(&p128),
        Isa::Avx2.available(),
        Isa::Avx512.available()
    );
    let mut out = [0.0f32; 2];
    let e = noise3_batch_f32_with(Isa::Avx2, &Noise::PERLIN, &[[0.5; 3]], &mut out);
    assert_eq!(e.unwrap_err().input, 1);
}

#[cfg(feature = "rayon")]
#[test]
fn parallel_path_over_several_tasks() {
    let mut r = SplitMix64::new(10);
    let points = uniform(&mut r, 3 * inoise::batch::PAR_CHUNK + 13);
    check(&Noise::PERLIN, &points, "par");
    check(&Noise::seeded(2).periodic([9, 256, 12]).unwrap(), &points, "par periodic");
}

/// The 2-D batch (every copy) equals `noise.noise2` at each point, and `noise.noise` at
/// `z = 0` up to the sign of a zero.
fn check2(noise: &Noise, points: &[[f32; 2]], what: &str) {
    for isa in [Isa::Portable, Isa::Avx2Loads, Isa::Avx2, Isa::Avx512] {
        let mut o = vec![f32::from_bits(0x7fc0_dead); points.len()];
        noise2_batch_f32_with(isa, noise, points, &mut o).unwrap();
        for (i, p) in points.iter().enumerate() {
            let s = noise.noise2(*p);
            assert!(same(o[i], s), "{what} #{i} {p:?}: {isa:?} {:e} vs {s:e}", o[i]);
            let s3 = noise.noise([p[0], p[1], 0.0]);
            assert!(o[i] == s3 || (o[i].is_nan() && s3.is_nan()), "{what} #{i} {p:?}: {:e} vs 3-D {s3:e}", o[i]);
        }
    }
}

#[test]
fn batch_2d_over_uniform_points_odd_values_every_length_seeds_and_periods() {
    let mut r = SplitMix64::new(11);
    let pts: Vec<[f32; 2]> = uniform(&mut r, 200_000).iter().map(|p| [p[0], p[1]]).collect();
    let odd = [
        0.0,
        -0.0,
        0.5,
        -1.0e-45,
        255.5,
        -256.25,
        1.0e9,
        2_147_483_648.0,
        -2_147_483_648.0,
        3.0e38,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
    ];
    let odd: Vec<[f32; 2]> = odd.iter().flat_map(|&a| odd.iter().map(move |&b| [a, b])).collect();
    for noise in [
        Noise::PERLIN,
        Noise::seeded(9),
        Noise::PERLIN.periodic([5, 7, 256]).unwrap(),
        Noise::seeded(3).periodic([256, 1, 3]).unwrap(),
    ] {
        check2(&noise, &pts, "uniform");
        check2(&noise, &odd, "odd");
        for n in 0..40 {
            check2(&noise, &pts[..n], "prefix");
        }
    }
    let mut out = [0.0f32; 3];
    assert_eq!(noise2_batch_f32(&Noise::PERLIN, &pts[..4], &mut out), Err(BatchError { input: 4, output: 3 }));
    assert_eq!(out, [0.0; 3]);
}

/// The reference's `grad`, transcribed.
fn grad_ref(h: u8, x: f32, y: f32, z: f32) -> f32 {
    let h = h & 15;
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

/// [`transcription2`] with its gradient by forward-mode differentiation (docs/SPEC.md
/// §14): each corner is `(grad, slot's x and y)`, each weight `(fade(t), fade'(t) on its
/// own axis, 0 on the other)`, `fade'(t) = t*t*(t*(t*30-60)+30)`, and a lerp of duals is
/// `v = a + t(b - a)`, `d = (a' + t'(b - a)) + t(b' - a')`.
fn transcription2_grad(p: [f32; 2]) -> [f32; 3] {
    let perm = |i: usize| inoise::tables::P[i] as usize;
    let cell = p.map(|v| (v.floor() as i32 & 255) as usize);
    let f = p.map(|v| v - v.floor());
    let w = f.map(|t| t * t * t * (t * (t * 6.0 - 15.0) + 10.0));
    let dw = f.map(|t| t * t * (t * (t * 30.0 - 60.0) + 30.0));
    let c = |i: usize, j: usize| {
        let h = perm(perm(perm(cell[0] + i) + cell[1] + j)) as u8;
        let g = inoise::tables::GRAD16[(h & 15) as usize];
        [grad_ref(h, f[0] - i as f32, f[1] - j as f32, 0.0), g[0] as f32, g[1] as f32]
    };
    let lerp = |t: [f32; 3], a: [f32; 3], b: [f32; 3]| {
        let dv = b[0] - a[0];
        [a[0] + t[0] * dv, (a[1] + t[1] * dv) + t[0] * (b[1] - a[1]), (a[2] + t[2] * dv) + t[0] * (b[2] - a[2])]
    };
    let (wx, wy) = ([w[0], dw[0], 0.0], [w[1], 0.0, dw[1]]);
    lerp(wy, lerp(wx, c(0, 0), c(1, 0)), lerp(wx, c(0, 1), c(1, 1)))
}

/// 2-D Improved Noise transcribed from the reference in f32 (period 256): the four
/// corners of the `z = 0` face, each `grad(P[P[P[x] + y] + 0], dx, dy, 0)`, interpolated
/// over x, then y. Independent of the crate's walks and tables (but `tables::P`).
fn transcription2(p: [f32; 2]) -> f32 {
    let perm = |i: usize| inoise::tables::P[i] as usize;
    let cell = p.map(|v| (v.floor() as i32 & 255) as usize);
    let f = p.map(|v| v - v.floor());
    let w = f.map(|t| t * t * t * (t * (t * 6.0 - 15.0) + 10.0));
    let z = 0.0f32 - 0.0f32.floor();
    let c = |i: usize, j: usize| {
        let h = perm(perm(perm(cell[0] + i) + cell[1] + j)) as u8;
        grad_ref(h, f[0] - i as f32, f[1] - j as f32, z)
    };
    let lerp = |t: f32, a: f32, b: f32| a + t * (b - a);
    lerp(w[1], lerp(w[0], c(0, 0), c(1, 0)), lerp(w[0], c(0, 1), c(1, 1)))
}

/// The scalar 2-D f32 paths (`Noise::noise2` and `noise2_grad`: SSE2 on x86-64 below
/// `2^23`, the generic walk above) and every batch copy equal the transcriptions bit for bit, signed zeros
/// included, at uniform points, lattice points, zeros, the smallest subnormal and both
/// sides of `2^23` (where the scalar path changes) and `2^24`.
#[test]
fn the_2d_paths_equal_a_transcription_of_the_reference_bit_for_bit() {
    let mut r = SplitMix64::new(12);
    let mut pts: Vec<[f32; 2]> = uniform(&mut r, 300_000).iter().map(|p| [p[0], p[1]]).collect();
    let odd = [
        0.0,
        -0.0,
        1.0e-45,
        -1.0e-45,
        0.5,
        -0.5,
        1.0,
        -1.0,
        255.0,
        -256.0,
        8_388_607.5,
        -8_388_607.5,
        8_388_608.0,
        -8_388_608.0,
        8_388_609.0,
        -8_388_609.0,
        16_777_216.0,
        -16_777_218.0,
        1.0e9,
    ];
    pts.extend(odd.iter().flat_map(|&a| odd.iter().map(move |&b| [a, b])));
    for i in -20..=20 {
        for j in -20..=20 {
            pts.push([i as f32 * 0.25, j as f32 * 0.5]);
        }
    }
    let mut zeros = 0;
    for (i, p) in pts.iter().enumerate() {
        let t = transcription2(*p);
        let s = Noise::PERLIN.noise2(*p);
        assert_eq!(s.to_bits(), t.to_bits(), "#{i} {p:?}: noise2 {s:e} vs transcription {t:e}");
        assert_eq!(inoise::noise2_f32(p[0], p[1]).to_bits(), t.to_bits(), "#{i} {p:?}: noise2_f32");
        let (g, tg) = (Noise::PERLIN.noise2_grad(*p), transcription2_grad(*p));
        assert_eq!(g.map(f32::to_bits), tg.map(f32::to_bits), "#{i} {p:?}: noise2_grad {g:?} vs {tg:?}");
        assert_eq!(g[0].to_bits(), t.to_bits(), "#{i} {p:?}: the gradient's value");
        zeros += (t == 0.0 && t.is_sign_negative()) as usize;
    }
    // Some points give -0, so the signs of zeros are really compared.
    assert!(zeros > 0);
    for isa in [Isa::Portable, Isa::Avx2Loads, Isa::Avx2, Isa::Avx512] {
        let mut o = vec![f32::from_bits(0x7fc0_dead); pts.len()];
        noise2_batch_f32_with(isa, &Noise::PERLIN, &pts, &mut o).unwrap();
        for (i, p) in pts.iter().enumerate() {
            let t = transcription2(*p);
            assert_eq!(o[i].to_bits(), t.to_bits(), "#{i} {p:?}: {isa:?} {:e} vs transcription {t:e}", o[i]);
        }
    }
}
