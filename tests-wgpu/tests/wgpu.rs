//! The WGSL assets on wgpu's Vulkan backend against the f32 profile of `inoise`, bit for bit
//! (a zero of either sign counting as zero): a user's kernel that prepends
//! `inoise_shaders::INOISE_WGSL` and calls the library's public functions, and every
//! WebGPU-core kernel variant of `inoise_shaders::WGSL_KERNELS`. The points are the corpora of
//! `inoise::corpus` (cell faces, lattice points, tiny, near-one, negative, large, random,
//! subnormal coordinates). lavapipe fuses nothing, so exact equality is the expectation here;
//! on a GPU whose compiler contracts, see docs/SHADERS.md.

use inoise::corpus::{CellPoints, corpora};
use inoise::{Fractal, Noise};
use inoise_shaders::{CellFn, Kind, PointFn, Tables};
use inoise_wgpu_conformance::{Binding, Gpu, same};

/// Points per corpus set (8 sets).
const PER_SET: usize = 500;

/// Describes the input of output value `i`, for a mismatch report.
type Describe = Box<dyn Fn(usize) -> String>;
const SEED: u64 = 12;
const PERIOD: [u32; 3] = [16, 32, 256];
const FRACTAL: Fractal = Fractal { octaves: 5, lacunarity: 1.9, gain: 0.55, offset: 1.1, ..Fractal::DEFAULT };

fn points() -> Vec<[f32; 3]> {
    corpora(SEED, PER_SET).into_iter().flat_map(|c| c.points).collect()
}

fn cells(n: usize) -> Vec<([i32; 3], [f32; 3])> {
    CellPoints::new(SEED, n).collect()
}

fn vec4s(points: &[[f32; 3]]) -> Vec<u8> {
    points.iter().flat_map(|p| [p[0], p[1], p[2], 0.0]).flat_map(f32::to_le_bytes).collect()
}

/// Compares `got` with `want` value by value, printing every mismatch (index, input, both
/// values in decimal and hex); returns the number of mismatches.
fn compare(what: &str, got: &[u32], want: &[f32], input: impl Fn(usize) -> String) -> usize {
    assert_eq!(got.len(), want.len(), "{what}: output length");
    let mut bad = 0;
    for (i, (&g, &w)) in got.iter().zip(want).enumerate() {
        let g = f32::from_bits(g);
        if !same(g, w) {
            bad += 1;
            if bad <= 20 {
                eprintln!(
                    "{what}: [{i}] at {}: got {g:e} ({:#010x}), want {w:e} ({:#010x})",
                    input(i),
                    g.to_bits(),
                    w.to_bits()
                );
            }
        }
    }
    bad
}

/// The user kernel: the library prepended, one invocation a point, 19 results each.
const USER_KERNEL: &str = r#"
struct Params { count: u32 }
@group(0) @binding(0) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> results: array<f32>;
@group(0) @binding(2) var<storage, read> cells: array<vec4<i32>>;
@group(0) @binding(3) var<storage, read> fracs: array<vec4<f32>>;
@group(0) @binding(4) var<uniform> params: Params;

fn put4(o: u32, v: vec4<f32>) {
    results[o] = v.x; results[o + 1u] = v.y; results[o + 2u] = v.z; results[o + 3u] = v.w;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= params.count) { return; }
    let p = points[i].xyz;
    let o = i * 19u;
    results[o] = inoise_noise3(p);
    put4(o + 1u, inoise_noise3_grad(p));
    results[o + 5u] = inoise_noise3_periodic(p, vec3<i32>(16, 32, 256));
    results[o + 6u] = inoise_fbm3(p, 5, 1.9, 0.55);
    results[o + 7u] = inoise_turbulence3(p, 5, 1.9, 0.55);
    results[o + 8u] = inoise_ridged3(p, 5, 1.9, 0.55, 1.1);
    results[o + 9u] = inoise_classic3(p);
    put4(o + 10u, inoise_classic3_grad(p));
    results[o + 14u] = inoise_noise3_cell(cells[i].xyz, fracs[i].xyz);
    put4(o + 15u, inoise_noise3_cell_grad(cells[i].xyz, fracs[i].xyz));
}
"#;

/// The reference for one point of the user kernel: the same 19 values in f32.
fn user_reference(p: [f32; 3], cell: [i32; 3], frac: [f32; 3]) -> [f32; 19] {
    let n = Noise::PERLIN;
    let periodic = n.clone().periodic(PERIOD).expect("valid period");
    let mut r = [0.0f32; 19];
    r[0] = n.noise(p);
    r[1..5].copy_from_slice(&n.noise_grad(p));
    r[5] = periodic.noise(p);
    r[6] = n.fbm(p, &FRACTAL);
    r[7] = n.turbulence(p, &FRACTAL);
    r[8] = n.ridged(p, &FRACTAL);
    r[9] = n.classic(p);
    r[10..14].copy_from_slice(&n.classic_grad(p));
    r[14] = n.noise_cell(cell, frac);
    r[15..19].copy_from_slice(&n.noise_cell_grad(cell, frac));
    r
}

#[test]
fn user_kernel_that_prepends_the_library_matches_the_f32_profile() {
    let gpu = Gpu::new();
    let pts = points();
    let cps = cells(pts.len());
    let cell_bytes: Vec<u8> = cps.iter().flat_map(|(c, _)| [c[0], c[1], c[2], 0]).flat_map(i32::to_le_bytes).collect();
    let frac_bytes = vec4s(&cps.iter().map(|(_, f)| *f).collect::<Vec<_>>());
    let count = pts.len() as u32;
    let wgsl = format!("{}\n{USER_KERNEL}", inoise_shaders::INOISE_WGSL);
    let got = gpu.run(
        &wgsl,
        64,
        count,
        &[
            Binding::Storage(0, &vec4s(&pts)),
            Binding::Storage(2, &cell_bytes),
            Binding::Storage(3, &frac_bytes),
            Binding::Uniform(4, &count.to_le_bytes()),
        ],
        1,
        pts.len() * 19,
    );
    let want: Vec<f32> = pts.iter().zip(&cps).flat_map(|(&p, &(c, f))| user_reference(p, c, f)).collect();
    const NAMES: [&str; 19] = [
        "noise3",
        "grad.v",
        "grad.x",
        "grad.y",
        "grad.z",
        "periodic",
        "fbm3",
        "turbulence3",
        "ridged3",
        "classic3",
        "cgrad.v",
        "cgrad.x",
        "cgrad.y",
        "cgrad.z",
        "cell",
        "cell_grad.v",
        "cell_grad.x",
        "cell_grad.y",
        "cell_grad.z",
    ];
    let bad = compare(&format!("user kernel on {}", gpu.adapter.name), &got, &want, |i| {
        let (k, j) = (i / 19, i % 19);
        format!("{} of {:?} / cell {:?} + {:?}", NAMES[j], pts[k], cps[k].0, cps[k].1)
    });
    println!("user kernel on {}: {} passed, {bad} failed", gpu.adapter.name, want.len() - bad);
    assert_eq!(bad, 0, "{bad} of {} values differ from the f32 profile", want.len());
}

#[test]
fn webgpu_kernel_variants_match_the_f32_profile() {
    let gpu = Gpu::new();
    let pts = points();
    let cps = cells(pts.len());
    // The buffer variants read a seeded permutation, so reading the embedded one would show.
    let seeded = Noise::seeded(SEED);
    let table_bytes: Vec<u8> = seeded.perm().gpu_words().iter().flat_map(|w| w.to_le_bytes()).collect();
    let mut failed = Vec::new();
    assert!(!inoise_shaders::WGSL_KERNELS.is_empty(), "no WebGPU kernel variants");
    for &(name, wgsl) in inoise_shaders::WGSL_KERNELS {
        let m = inoise_shaders::module(name).unwrap_or_else(|| panic!("`{name}`: no such module"));
        let noise = if m.tables == Tables::Embedded { Noise::PERLIN } else { seeded.clone() };
        let count = pts.len() as u32;
        // The uniform block is the push-constant block: { count, pad, pad, pad, ivec4 period }.
        let mut uniform: Vec<u8> = [count, 0, 0, 0].iter().flat_map(|w| w.to_le_bytes()).collect();
        uniform.extend([PERIOD[0], PERIOD[1], PERIOD[2], 0].iter().flat_map(|w| w.to_le_bytes()));
        let periodic = noise.clone().periodic(PERIOD).expect("valid period");
        let (input, want, input_of): (Vec<u8>, Vec<f32>, Describe) = match m.kind {
            Kind::Point(f) => {
                let want = pts
                    .iter()
                    .flat_map(|&p| match f {
                        PointFn::Noise => vec![noise.noise(p)],
                        PointFn::NoiseGp => vec![noise.noise_gp(p)],
                        PointFn::NoiseGrad => noise.noise_grad(p).to_vec(),
                        PointFn::NoisePeriodic => vec![periodic.noise(p)],
                        PointFn::Classic => vec![noise.classic(p)],
                        PointFn::ClassicGrad => noise.classic_grad(p).to_vec(),
                        PointFn::Noise2 => vec![noise.noise2([p[0], p[1]])],
                        PointFn::Noise2Grad => noise.noise2_grad([p[0], p[1]]).to_vec(),
                    })
                    .collect();
                let per = match f {
                    PointFn::NoiseGrad | PointFn::ClassicGrad => 4,
                    PointFn::Noise2Grad => 3,
                    _ => 1,
                };
                let pts = pts.clone();
                (vec4s(&pts), want, Box::new(move |i| format!("{:?}", pts[i / per])))
            }
            Kind::Cell(f) => {
                let bytes = cps
                    .iter()
                    .flat_map(|(c, fr)| {
                        let mut b: Vec<u8> = [c[0], c[1], c[2], 0].iter().flat_map(|v| v.to_le_bytes()).collect();
                        b.extend([fr[0], fr[1], fr[2], 0.0].iter().flat_map(|v| v.to_le_bytes()));
                        b
                    })
                    .collect();
                let want = cps
                    .iter()
                    .flat_map(|&(c, fr)| match f {
                        CellFn::Noise => vec![noise.noise_cell(c, fr)],
                        CellFn::NoiseGrad => noise.noise_cell_grad(c, fr).to_vec(),
                    })
                    .collect();
                let per = if f == CellFn::NoiseGrad { 4 } else { 1 };
                let cps = cps.clone();
                (bytes, want, Box::new(move |i| format!("{:?}", cps[i / per])))
            }
            other => panic!("`{name}`: a WebGPU variant of a {other:?} kernel is not tested"),
        };
        let mut bindings = vec![Binding::Storage(0, &input), Binding::Uniform(3, &uniform)];
        if m.tables != Tables::Embedded {
            bindings.push(Binding::Storage(2, &table_bytes));
        }
        let got = gpu.run(wgsl, m.local_size[0], count, &bindings, 1, want.len());
        let bad = compare(name, &got, &want, input_of);
        println!("{name} (WebGPU variant) on {}: {} passed, {bad} failed", gpu.adapter.name, want.len() - bad);
        if bad > 0 {
            failed.push(format!("{name}: {bad} of {}", want.len()));
        }
    }
    assert!(failed.is_empty(), "values differ from the f32 profile: {}", failed.join("; "));
}

/// The library and its Bevy form are the same WGSL but for the import path line, and the
/// Public API names stand in it as plain WGSL functions.
#[test]
fn library_forms_agree() {
    let lib = inoise_shaders::INOISE_WGSL;
    let bevy = inoise_shaders::INOISE_WGSL_BEVY;
    assert!(bevy.contains("\n#define_import_path inoise\n"));
    assert_eq!(bevy.replacen("#define_import_path inoise\n\n", "", 1), lib);
    for sig in ["fn inoise_noise3(p: vec3<f32>) -> f32", "fn inoise_fbm3(", "fn inoise_noise3_cell(cell: vec3<i32>"] {
        assert!(lib.contains(sig), "`{sig}` missing from the library");
    }
    assert!(!lib.contains("var<immediate>"));
}
