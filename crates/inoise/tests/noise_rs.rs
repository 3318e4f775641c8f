//! The `noise` feature: noise-rs's `NoiseFn`, combinators and builders on inoise's functions,
//! each value held to the direct call.
#![allow(clippy::approx_constant, reason = "3.14 is Perlin's published test input, not pi")]

use inoise::{Fractal, FractalNoise, Noise};
use noise::utils::{NoiseMapBuilder, PlaneMapBuilder};
use noise::{NoiseFn, ScalePoint};

#[test]
fn noisefn_gives_the_reference() {
    // Perlin's reference code at (3.14, 42, 7).
    assert_eq!(Noise::PERLIN.get([3.14, 42.0, 7.0]), 0.13691995878400012);
    let n = Noise::seeded(42);
    for p in [[0.1, 0.2, 0.3], [-17.5, 3.25, 1e6], [255.5, 0.0, -0.0]] {
        assert_eq!(NoiseFn::<f64, 3>::get(&n, p).to_bits(), n.noise(p).to_bits());
        assert_eq!(NoiseFn::<f64, 2>::get(&n, [p[0], p[1]]).to_bits(), n.noise2([p[0], p[1]]).to_bits());
    }
    let f = FractalNoise::ridged(Noise::seeded(3), Fractal { octaves: 5, normalize: true, ..Fractal::default() });
    let p = [0.3, -0.7, 2.5];
    assert_eq!(f.get(p), Noise::seeded(3).ridged(p, &f.fractal));
    assert_eq!(f.get([p[0], p[1]]), Noise::seeded(3).ridged2([p[0], p[1]], &f.fractal));
}

#[test]
fn combinators_and_builders_take_them() {
    let scaled = ScalePoint::new(Noise::PERLIN).set_scale(4.0);
    assert_eq!(scaled.get([0.25, 0.5, 0.125]), Noise::PERLIN.noise([1.0, 2.0, 0.5]));
    let fbm = FractalNoise::fbm(Noise::seeded(9), Fractal::default());
    let map = PlaneMapBuilder::new(&fbm).set_size(16, 8).set_x_bounds(-2.0, 2.0).set_y_bounds(-1.0, 1.0).build();
    // PlaneMapBuilder samples x = lower + step * i (step = extent / width), 2-D.
    for j in 0..8 {
        for i in 0..16 {
            let (x, y) = (-2.0 + (4.0 / 16.0) * i as f64, -1.0 + (2.0 / 8.0) * j as f64);
            assert_eq!(map.get_value(i, j), Noise::seeded(9).fbm2([x, y], &Fractal::default()), "({i}, {j})");
        }
    }
}
