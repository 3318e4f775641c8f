//! Seeds, periods, the expanded table and the classic noise, each against values
//! computed independently (a Python transcription of `docs/SPEC.md` §5 and §7).
#![allow(clippy::approx_constant, reason = "3.14 is Perlin's published test input, not pi")]

use inoise::prng::SplitMix64;
use inoise::tables::{CLASSIC_GRAD, GP, GRAD16, P};
use inoise::{Fractal, Noise, Perm, grad, noise3, noise3_expanded, noise3_expanded_f32, noise3_f32};

#[test]
fn grad16_is_what_the_reference_grad_picks() {
    for h in 0..16u8 {
        let [x, y, z] = [1.0f64, 10.0, 100.0];
        let g = GRAD16[h as usize].map(|v| v as f64);
        assert_eq!(grad(h, x, y, z), g[0] * x + g[1] * y + g[2] * z, "slot {h}");
        assert_eq!(grad(h + 16, x, y, z), grad(h, x, y, z));
    }
    assert_eq!(&GRAD16[12..], &[[1, 1, 0], [0, -1, 1], [-1, 1, 0], [0, -1, -1]]);
}

#[test]
fn expanded_table_is_grad16_of_p() {
    for n in 0..512 {
        assert_eq!(GP[n], GRAD16[(P[n] & 15) as usize]);
    }
}

#[test]
fn expanded_table_path_is_bit_identical_in_f32_over_millions_of_points() {
    let mut r = SplitMix64::new(11);
    let mut checked = 0u64;
    for i in 0..3_000_000u64 {
        let s = [1.0f32, 16.0, 256.0, 65536.0][(i % 4) as usize];
        let p = [0; 3].map(|_: i32| (r.next_f64() as f32 * 2.0 - 1.0) * s);
        let (a, b) = (noise3_f32(p[0], p[1], p[2]), noise3_expanded_f32(p[0], p[1], p[2]));
        assert!(a == b && (a.to_bits() == b.to_bits() || a == 0.0), "{p:?}: {a:e} vs {b:e}");
        checked += 1;
    }
    let (a, b) = (noise3(3.14, 42.0, 7.0), noise3_expanded(3.14, 42.0, 7.0));
    assert_eq!(a.to_bits(), b.to_bits());
    assert_eq!(checked, 3_000_000);
}

#[test]
fn seeded_permutations_match_an_independent_transcription() {
    // First 16 entries and sum(i * t[i]) from the Python transcription of SPEC §5.
    let cases: [(u64, [u8; 16], u64); 3] = [
        (1, [52, 74, 69, 87, 54, 16, 242, 158, 182, 44, 104, 76, 164, 43, 238, 41], 4290647),
        (42, [104, 89, 155, 1, 39, 36, 128, 92, 131, 57, 148, 18, 69, 130, 10, 91], 4320194),
        (0xdeadbeef, [51, 35, 162, 125, 121, 219, 227, 132, 233, 85, 32, 241, 106, 69, 242, 50], 4189823),
    ];
    for (seed, head, weighted) in cases {
        let t = Perm::seeded(seed).table256();
        assert_eq!(&t[..16], &head, "seed {seed}");
        assert_eq!(t.iter().enumerate().map(|(i, &v)| i as u64 * v as u64).sum::<u64>(), weighted);
        assert!(Perm::from_table(&t).is_ok(), "seed {seed} gives a permutation");
    }
    assert_eq!(Perm::seeded(0), Perm::PERLIN);
    let n = Noise::seeded(42);
    assert_ne!(n.noise([3.14, 42.0, 7.0]), noise3(3.14, 42.0, 7.0));
    assert_eq!(n.noise([3.0, 42.0, 7.0]), 0.0);
}

#[test]
fn a_table_that_is_not_a_permutation_is_refused() {
    let mut t = inoise::tables::PERM;
    t[1] = t[0];
    assert_eq!(Perm::from_table(&t).unwrap_err().repeated, t[0]);
}

#[test]
fn periodic_noise_repeats_with_its_period() {
    let mut r = SplitMix64::new(12);
    for period in [[1, 1, 1], [3, 5, 7], [16, 256, 100], [255, 2, 256]] {
        let n = Noise::seeded(9).periodic(period).unwrap();
        for _ in 0..5_000 {
            let p = [0; 3].map(|_: i32| r.next_f64() * 40.0 - 20.0);
            let f = [0, 1, 2].map(|k: usize| p[k] - p[k].floor());
            let c = [0, 1, 2].map(|k: usize| p[k].floor() as i32);
            let base = n.noise_cell(c, f);
            for a in 0..3 {
                let mut c2 = c;
                c2[a] += period[a] as i32 * 7;
                assert_eq!(base.to_bits(), n.noise_cell(c2, f).to_bits(), "{period:?} axis {a}");
            }
            assert_eq!(base.to_bits(), n.noise(p).to_bits());
        }
        assert_eq!(n.noise([2.0, 5.0, -1.0]), 0.0);
    }
    assert_eq!(Noise::PERLIN.periodic([256; 3]).unwrap(), Noise::PERLIN);
    assert_eq!(Noise::PERLIN.periodic([0, 4, 4]).unwrap_err().period, 0);
    assert_eq!(Noise::PERLIN.periodic([4, 257, 4]).unwrap_err().period, 257);
    // Period 256 is the plain function, and a period that divides 256 agrees with it.
    let p16 = Noise::PERLIN.periodic([256, 256, 256]).unwrap();
    assert_eq!(p16.noise([-7.3f64, 400.1, 9.9]).to_bits(), noise3(-7.3, 400.1, 9.9).to_bits());
}

#[test]
fn classic_gradients_match_an_independent_transcription() {
    // From Python's math.sqrt over the SplitMix64 draws of SPEC §7.
    assert_eq!(CLASSIC_GRAD[0], [0.8358007777332419, -0.5283998517768533, -0.14909948552126967]);
    assert_eq!(CLASSIC_GRAD[1], [0.3889504781369327, 0.6891207882720616, 0.6114164413297569]);
    assert_eq!(CLASSIC_GRAD[255], [-0.2841980376100127, 0.6912103521421425, 0.6644243557472536]);
    assert_eq!(CLASSIC_GRAD.iter().map(|g| g[0]).sum::<f64>(), 9.660954667829305);
    for g in CLASSIC_GRAD {
        assert!((g[0] * g[0] + g[1] * g[1] + g[2] * g[2] - 1.0).abs() < 1e-15);
    }
}

#[test]
fn classic_noise_is_the_1985_construction() {
    // Written out directly: cubic fade, G[P[P[P[i]+j]+k]] . (p - corner), trilinear.
    let s = |t: f64| t * t * (3.0 - 2.0 * t);
    let mut r = SplitMix64::new(13);
    for _ in 0..20_000 {
        let p = [0; 3].map(|_: i32| r.next_f64() * 100.0 - 50.0);
        let c = p.map(|v| v.floor());
        let f = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        let mut expect = 0.0;
        for corner in 0..8 {
            let o = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let idx = |k: usize| ((c[k] as i64 + o[k] as i64).rem_euclid(256)) as usize;
            let g = CLASSIC_GRAD[P[P[P[idx(0)] as usize + idx(1)] as usize + idx(2)] as usize];
            let d = [f[0] - o[0] as f64, f[1] - o[1] as f64, f[2] - o[2] as f64];
            let wgt: f64 = (0..3).map(|k| if o[k] == 1 { s(f[k]) } else { 1.0 - s(f[k]) }).product();
            expect += wgt * (g[0] * d[0] + g[1] * d[1] + g[2] * d[2]);
        }
        let got = Noise::PERLIN.classic(p);
        assert!((got - expect).abs() < 1e-14, "{p:?}: {got} vs {expect}");
    }
}

#[test]
fn fractals_sum_their_octaves() {
    let n = Noise::PERLIN;
    let f = Fractal { octaves: 3, lacunarity: 2.0, gain: 0.5, offset: 1.0, ..Fractal::DEFAULT };
    let p = [1.3, -2.7, 0.4];
    let o = |k: f64| n.noise([p[0] * k, p[1] * k, p[2] * k]);
    assert_eq!(n.fbm(p, &f), o(1.0) + 0.5 * o(2.0) + 0.25 * o(4.0));
    assert_eq!(n.turbulence(p, &f), o(1.0).abs() + 0.5 * o(2.0).abs() + 0.25 * o(4.0).abs());
    let r = |v: f64| (1.0 - v.abs()) * (1.0 - v.abs());
    assert_eq!(n.ridged(p, &f), r(o(1.0)) + 0.5 * r(o(2.0)) + 0.25 * r(o(4.0)));
    assert_eq!(n.fbm(p, &Fractal { octaves: 0, ..f }), 0.0);
    assert_eq!(n.fbm(p, &Fractal { octaves: 1, ..f }), o(1.0));
}

#[test]
fn gpu_words_decode_to_the_tables() {
    let perm = Perm::seeded(77);
    let w = perm.gpu_words();
    for n in 0..512 {
        let byte = |base: usize| (w[base + (n >> 2)] >> (8 * (n & 3))) & 255;
        assert_eq!(byte(0) as u8, perm.table()[n]);
        let code = byte(128) as i8;
        let g = [(code & 3) - 1, ((code >> 2) & 3) - 1, ((code >> 4) & 3) - 1];
        assert_eq!(g, GRAD16[(perm.table()[n] & 15) as usize]);
    }
}
