//! The tiling kernels' runner (`inoise_cli::kinds::tiled::render`, what `inoise bake --impl vk`
//! calls) on the suite's device: an image in more than one dispatch equals the CPU mirror pixel
//! by pixel, progress is reported per dispatch, and what cannot be rendered is an error.

use inoise::{Fractal, Ftz32, Noise, Shape};
use inoise_cli::kinds::tiled::{CHUNK, TileSpec, render};
use inoise_conformance::{context, shipped};

/// The kernel's point of pixel `i`, restated from SPEC §12 (not taken from the runner).
fn point(spec: &TileSpec, i: u64) -> [f32; 3] {
    let s = spec.scale();
    let (w, h) = (spec.size[0] as u64, spec.size[1] as u64);
    let c = if spec.dims == 2 { [i % w, i / w, 0] } else { [i % w, (i / w) % h, i / (w * h)] };
    [c[0] as f32 * s[0], c[1] as f32 * s[1], c[2] as f32 * s[2]]
}

/// Whether `got` is pixel `i`'s value: the f32 profile of `Noise::tiled2` / `tiled3`, or its
/// flush-to-zero mirror on a device that flushes subnormals (SPEC §13.1).
fn matches(noise: &Noise, spec: &TileSpec, i: u64, got: f32) -> bool {
    let p = point(spec, i);
    let (f, shape) = (&spec.fractal, spec.shape);
    let (want, flushed) = if spec.dims == 2 {
        let q = [spec.period[0], spec.period[1]];
        let ftz = noise.tiled2([Ftz32::from(p[0]), Ftz32::from(p[1])], f, shape, q).unwrap();
        (noise.tiled2([p[0], p[1]], f, shape, q).unwrap(), f32::from(ftz))
    } else {
        let ftz = noise.tiled3(p.map(Ftz32::from), f, shape, spec.period).unwrap();
        (noise.tiled3(p, f, shape, spec.period).unwrap(), f32::from(ftz))
    };
    got.to_bits() == want.to_bits() || got.to_bits() == flushed.to_bits() || (got == 0.0 && want == 0.0)
}

#[test]
fn an_image_of_two_dispatches_equals_the_mirror() {
    let ctx = context();
    let module = shipped("tiled2");
    let noise = Noise::seeded(9);
    // 1025 rows of 1024: one pixel row more than a dispatch holds, so the second dispatch
    // starts at `first` = CHUNK.
    let fractal = Fractal { octaves: 3, frequency: 1.0, normalize: true, ..Fractal::DEFAULT };
    let spec = TileSpec { fractal, shape: Shape::Fbm, period: [8, 5, 1], size: [1024, 1025, 1], dims: 2 };
    assert!(spec.pixels() > CHUNK);
    let mut calls = Vec::new();
    let got = render(&ctx, &module, &noise, &spec, &mut |done, total| calls.push((done, total))).unwrap();
    assert_eq!(got.len() as u64, spec.pixels());
    assert_eq!(calls, vec![(CHUNK, spec.pixels()), (spec.pixels(), spec.pixels())]);
    // Every 101st pixel, and every pixel from two rows before the dispatch boundary on.
    let sample = (0..spec.pixels()).step_by(101).chain(CHUNK - 2048..spec.pixels());
    for i in sample {
        assert!(matches(&noise, &spec, i, got[i as usize]), "pixel {i} at {:?}: {}", point(&spec, i), got[i as usize]);
    }
}

#[test]
fn a_volume_equals_the_mirror() {
    let ctx = context();
    let module = shipped("tiled3");
    let noise = Noise::seeded(3);
    let fractal = Fractal { octaves: 2, frequency: 0.5, lacunarity: 4.0, gain: 0.4, offset: 0.8, normalize: false };
    let spec = TileSpec { fractal, shape: Shape::Turbulence, period: [8, 4, 2], size: [20, 17, 9], dims: 3 };
    let mut last = (0, 0);
    let got = render(&ctx, &module, &noise, &spec, &mut |done, total| last = (done, total)).unwrap();
    assert_eq!(last, (spec.pixels(), spec.pixels()));
    for (i, &v) in got.iter().enumerate() {
        assert!(matches(&noise, &spec, i as u64, v), "voxel {i}: {v}");
    }
}

#[test]
fn what_cannot_be_rendered_is_an_error() {
    let ctx = context();
    let noise = Noise::PERLIN;
    let ok = TileSpec { fractal: Fractal::DEFAULT, shape: Shape::Ridged, period: [4, 4, 4], size: [8, 8, 8], dims: 2 };
    let mut no_progress = |_: u64, _: u64| panic!("nothing may be rendered");
    let err = |m: &str, s: &TileSpec, p: &mut dyn FnMut(u64, u64)| {
        format!("{:#}", render(&ctx, &shipped(m), &noise, s, p).expect_err("refused"))
    };
    // A volume on the 2-D kernel, an image on the 3-D one, a module without a table buffer.
    assert!(err("tiled2", &TileSpec { dims: 3, ..ok }, &mut no_progress).contains("3-D"));
    assert!(err("tiled3", &ok, &mut no_progress).contains("2-D"));
    assert!(err("fbm_grid", &ok, &mut no_progress).contains("cannot render"));
    // Octave 3 of period 100 would need 800 cells.
    assert!(err("tiled2", &TileSpec { period: [100, 4, 1], ..ok }, &mut no_progress).contains("octave 2"));
}
