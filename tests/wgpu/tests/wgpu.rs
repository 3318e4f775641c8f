//! The WGSL library on wgpu's Vulkan backend against the f32 profile of `inoise`, bit for bit
//! (a zero of either sign counting as zero): a user's kernel that prepends
//! `inoise_shaders::INOISE_WGSL` and calls every public function of the library, every
//! WebGPU-core kernel (`inoise_shaders::wgsl_kernels`), and a user shader that imports the
//! Bevy form through naga_oil, the composer Bevy uses. The points are the corpora of
//! `inoise::corpus` (cell faces, lattice points, tiny, near-one, negative, large, random,
//! subnormal coordinates). lavapipe fuses nothing, so exact equality is the expectation here;
//! on a GPU whose compiler contracts, see docs/SHADERS.md.

use inoise::corpus::{CellPoints, corpora};
use inoise::{Fractal, Noise, Shape};
use inoise_shaders::{Kind, Tables};
use inoise_wgpu_conformance::{Binding, gpu, same, wgpu};

/// Points per corpus set (8 sets).
const PER_SET: usize = 500;

/// Describes the input of output value `i`, for a mismatch report.
type Describe = Box<dyn Fn(usize) -> String>;
const SEED: u64 = 12;
const PERIOD: [u32; 3] = [16, 32, 256];
/// The fractal of the plain forms (frequency 1, not normalised), as the user kernel spells it.
const FRACTAL: Fractal = Fractal { octaves: 5, lacunarity: 1.9, gain: 0.55, offset: 1.1, ..Fractal::DEFAULT };
/// The fractal of the scaled forms: another frequency, normalised (the norm from the host).
const SCALED: Fractal = Fractal { frequency: 0.8, normalize: true, ..FRACTAL };
/// The tiling fractal: lacunarity 2 from these periods keeps every octave's period whole.
const TILED: Fractal = Fractal { octaves: 4, frequency: 1.0, lacunarity: 2.0, gain: 0.5, offset: 1.0, normalize: true };
const TILE_PERIOD: [u32; 3] = [8, 16, 32];

fn points() -> Vec<[f32; 3]> {
    corpora(SEED, PER_SET).into_iter().flat_map(|c| c.points).collect()
}

fn cells(n: usize) -> Vec<([i32; 3], [f32; 3])> {
    CellPoints::new(SEED, n).collect()
}

fn vec4s(points: &[[f32; 3]]) -> Vec<u8> {
    points.iter().flat_map(|p| [p[0], p[1], p[2], 0.0]).flat_map(f32::to_le_bytes).collect()
}

fn words(w: &[u32]) -> Vec<u8> {
    w.iter().flat_map(|w| w.to_le_bytes()).collect()
}

/// Compares `got` with `want` value by value, printing every mismatch (index, input, both
/// values in decimal and hex, ULP distance); returns the number of mismatches.
fn compare(what: &str, got: &[u32], want: &[f32], input: impl Fn(usize) -> String) -> usize {
    assert_eq!(got.len(), want.len(), "{what}: output length");
    let mut bad = 0;
    for (i, (&g, &w)) in got.iter().zip(want).enumerate() {
        let g = f32::from_bits(g);
        if !same(g, w) {
            bad += 1;
            if bad <= 20 {
                eprintln!(
                    "{what}: [{i}] at {}: got {g:e} ({:#010x}), want {w:e} ({:#010x}), {} ULP",
                    input(i),
                    g.to_bits(),
                    w.to_bits(),
                    ulps(g, w)
                );
            }
        }
    }
    bad
}

/// The distance of two floats in units in the last place (on the ordered integer line).
fn ulps(a: f32, b: f32) -> u64 {
    let key = |x: f32| {
        let i = x.to_bits() as i32;
        i64::from(if i < 0 { i32::MIN - i } else { i })
    };
    key(a).abs_diff(key(b))
}

/// What the user kernel writes per point: every public function of the library.
const NAMES: [&str; 33] = [
    "noise3",
    "noise3_grad.v",
    "noise3_grad.x",
    "noise3_grad.y",
    "noise3_grad.z",
    "noise3_periodic",
    "fbm3",
    "turbulence3",
    "ridged3",
    "fractal3",
    "fractal3_scaled",
    "classic3",
    "classic3_grad.v",
    "classic3_grad.x",
    "classic3_grad.y",
    "classic3_grad.z",
    "noise3_cell",
    "noise3_cell_grad.v",
    "noise3_cell_grad.x",
    "noise3_cell_grad.y",
    "noise3_cell_grad.z",
    "noise2",
    "noise2_grad.v",
    "noise2_grad.x",
    "noise2_grad.y",
    "noise2_periodic",
    "fractal2",
    "fbm2",
    "turbulence2",
    "ridged2",
    "tiled2",
    "tiled3",
    "fractal_norm",
];
/// The index of fractal_norm, checked against its own contract (a division: 2.5 ULP).
const NORM: usize = 32;

/// The user kernel: the library prepended, one invocation a point, NAMES.len() results each.
const USER_KERNEL: &str = r#"
struct Params { count: u32, scaled_norm: f32, tiled_norm: f32, pad: u32 }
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
    let q = p.xy;
    let o = i * 33u;
    results[o] = inoise_noise3(p);
    put4(o + 1u, inoise_noise3_grad(p));
    results[o + 5u] = inoise_noise3_periodic(p, vec3<i32>(16, 32, 256));
    results[o + 6u] = inoise_fbm3(p, 5, 1.9, 0.55);
    results[o + 7u] = inoise_turbulence3(p, 5, 1.9, 0.55);
    results[o + 8u] = inoise_ridged3(p, 5, 1.9, 0.55, 1.1);
    results[o + 9u] = inoise_fractal3(p, 5, 1.9, 0.55, 1.1, INOISE_FRACTAL_RIDGED);
    results[o + 10u] = inoise_fractal3_scaled(p, 5, 0.8, 1.9, 0.55, 1.1, INOISE_FRACTAL_FBM, params.scaled_norm);
    results[o + 11u] = inoise_classic3(p);
    put4(o + 12u, inoise_classic3_grad(p));
    results[o + 16u] = inoise_noise3_cell(cells[i].xyz, fracs[i].xyz);
    put4(o + 17u, inoise_noise3_cell_grad(cells[i].xyz, fracs[i].xyz));
    results[o + 21u] = inoise_noise2(q);
    let g2 = inoise_noise2_grad(q);
    results[o + 22u] = g2.x; results[o + 23u] = g2.y; results[o + 24u] = g2.z;
    results[o + 25u] = inoise_noise2_periodic(q, vec2<i32>(16, 32));
    results[o + 26u] = inoise_fractal2(q, 5, 0.8, 1.9, 0.55, 1.1, INOISE_FRACTAL_TURBULENCE, params.scaled_norm);
    results[o + 27u] = inoise_fbm2(q, 5, 1.9, 0.55);
    results[o + 28u] = inoise_turbulence2(q, 5, 1.9, 0.55);
    results[o + 29u] = inoise_ridged2(q, 5, 1.9, 0.55, 1.1);
    results[o + 30u] = inoise_tiled2(q, 4, 1.0, 2.0, 0.5, 1.0, INOISE_FRACTAL_FBM, params.tiled_norm, vec2<i32>(8, 16));
    results[o + 31u] = inoise_tiled3(p, 4, 1.0, 2.0, 0.5, 1.0, INOISE_FRACTAL_RIDGED, params.tiled_norm,
                                     vec3<i32>(8, 16, 32));
    results[o + 32u] = inoise_fractal_norm(5, 0.55);
}
"#;

/// The reference for one point of the user kernel: the same values in f32, from `inoise`.
fn user_reference(p: [f32; 3], cell: [i32; 3], frac: [f32; 3]) -> [f32; 33] {
    let n = Noise::PERLIN;
    let periodic = n.clone().periodic(PERIOD).expect("valid period");
    let q = [p[0], p[1]];
    let mut r = [0.0f32; 33];
    r[0] = n.noise(p);
    r[1..5].copy_from_slice(&n.noise_grad(p));
    r[5] = periodic.noise(p);
    r[6] = n.fbm(p, &FRACTAL);
    r[7] = n.turbulence(p, &FRACTAL);
    r[8] = n.ridged(p, &FRACTAL);
    r[9] = n.fractal(p, &FRACTAL, Shape::Ridged);
    r[10] = n.fractal(p, &SCALED, Shape::Fbm);
    r[11] = n.classic(p);
    r[12..16].copy_from_slice(&n.classic_grad(p));
    r[16] = n.noise_cell(cell, frac);
    r[17..21].copy_from_slice(&n.noise_cell_grad(cell, frac));
    r[21] = n.noise2(q);
    r[22..25].copy_from_slice(&n.noise2_grad(q));
    r[25] = periodic.noise2(q);
    r[26] = n.fractal2(q, &SCALED, Shape::Turbulence);
    r[27] = n.fbm2(q, &FRACTAL);
    r[28] = n.turbulence2(q, &FRACTAL);
    r[29] = n.ridged2(q, &FRACTAL);
    r[30] = n.tiled2(q, &TILED, Shape::Fbm, [TILE_PERIOD[0], TILE_PERIOD[1]]).expect("valid tiling");
    r[31] = n.tiled3(p, &TILED, Shape::Ridged, TILE_PERIOD).expect("valid tiling");
    r[NORM] = FRACTAL.norm::<f32>();
    r
}

#[test]
fn user_kernel_that_prepends_the_library_matches_the_f32_profile() {
    let gpu = gpu();
    let pts = points();
    let cps = cells(pts.len());
    let cell_bytes: Vec<u8> = cps.iter().flat_map(|(c, _)| [c[0], c[1], c[2], 0]).flat_map(i32::to_le_bytes).collect();
    let frac_bytes = vec4s(&cps.iter().map(|(_, f)| *f).collect::<Vec<_>>());
    let count = pts.len() as u32;
    let params = words(&[count, SCALED.norm::<f32>().to_bits(), TILED.norm::<f32>().to_bits(), 0]);
    let wgsl = format!("{}\n{USER_KERNEL}", inoise_shaders::INOISE_WGSL);
    let got = gpu
        .run(
            &wgsl,
            64,
            count,
            &[
                Binding::Storage(0, &vec4s(&pts)),
                Binding::Storage(2, &cell_bytes),
                Binding::Storage(3, &frac_bytes),
                Binding::Uniform(4, &params),
            ],
            1,
            pts.len() * NAMES.len(),
        )
        .unwrap_or_else(|e| panic!("user kernel: {e}"));
    let want: Vec<f32> = pts.iter().zip(&cps).flat_map(|(&p, &(c, f))| user_reference(p, c, f)).collect();
    let per = NAMES.len();
    // fractal_norm divides in the shader: its contract is 2.5 ULP of the correctly rounded factor.
    let norm_off: Vec<u64> =
        (0..pts.len()).map(|k| ulps(f32::from_bits(got[k * per + NORM]), want[k * per + NORM])).collect();
    let exact: Vec<usize> = (0..want.len()).filter(|i| i % per != NORM).collect();
    let (got_exact, want_exact): (Vec<u32>, Vec<f32>) = exact.iter().map(|&i| (got[i], want[i])).unzip();
    let bad = compare(&format!("user kernel on {}", gpu.adapter.name), &got_exact, &want_exact, |j| {
        let i = exact[j];
        let (k, f) = (i / per, i % per);
        format!("{} of {:?} / cell {:?} + {:?}", NAMES[f], pts[k], cps[k].0, cps[k].1)
    });
    println!(
        "user kernel on {}: {} functions, {} passed, {bad} failed; fractal_norm within {} ULP",
        gpu.adapter.name,
        NAMES.len(),
        want_exact.len() - bad,
        norm_off.iter().max().unwrap_or(&0)
    );
    assert_eq!(bad, 0, "{bad} of {} values differ from the f32 profile", want_exact.len());
    assert!(norm_off.iter().all(|&d| d <= 2), "fractal_norm off by more than 2.5 ULP: {norm_off:?}");
}

/// The WebGPU kernels: the point and cell modules, but for the shared-table ones.
const WEBGPU_KERNELS: [&str; 15] = [
    "noise_hash",
    "noise_hash_buffer",
    "noise_expanded",
    "noise_expanded_buffer",
    "noise_grad",
    "noise_grad_buffer",
    "noise_cell",
    "noise_cell_grad",
    "noise_periodic",
    "classic",
    "classic_grad",
    "noise2",
    "noise2_buffer",
    "noise2_grad",
    "noise2_grad_buffer",
];

#[test]
fn webgpu_kernels_match_the_f32_profile() {
    let gpu = gpu();
    let pts = points();
    let cps = cells(pts.len());
    // The buffer kernels read a seeded permutation, so reading the embedded one would show.
    let seeded = Noise::seeded(SEED);
    let table_bytes = words(&seeded.perm().gpu_words());
    let names: Vec<&str> = inoise_shaders::wgsl_kernels().map(|(n, _)| n).collect();
    assert_eq!(names, WEBGPU_KERNELS, "the modules with a WebGPU form");
    let mut failed = Vec::new();
    for (name, kernel) in inoise_shaders::wgsl_kernels() {
        let m = inoise_shaders::module(name).unwrap_or_else(|| panic!("`{name}`: no such module"));
        let noise = if m.tables == Tables::Embedded { Noise::PERLIN } else { seeded.clone() };
        let count = pts.len() as u32;
        // The uniform block is the push-constant block: { count, pad, pad, pad, ivec4 period }.
        let uniform = words(&[count, 0, 0, 0, PERIOD[0], PERIOD[1], PERIOD[2], 0]);
        let (input, want, input_of): (Vec<u8>, Vec<f32>, Describe) = match m.kind {
            Kind::Point(f) => {
                let noise = match f {
                    inoise_shaders::PointFn::NoisePeriodic => noise.periodic(PERIOD).expect("valid period"),
                    _ => noise,
                };
                let per = f.outputs();
                let want = pts
                    .iter()
                    .flat_map(|&p| f.f32_profile::<f32>(&noise, [p[0], p[1], p[2], 0.0])[..per].to_vec())
                    .collect();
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
                let per = if f == inoise_shaders::CellFn::NoiseGrad { 4 } else { 1 };
                let want =
                    cps.iter().flat_map(|&(c, fr)| f.f32_profile::<f32>(&noise, c, fr)[..per].to_vec()).collect();
                let cps = cps.clone();
                (bytes, want, Box::new(move |i| format!("{:?}", cps[i / per])))
            }
            other => panic!("`{name}`: a WebGPU form of a {other:?} kernel is not tested"),
        };
        let mut bindings = vec![Binding::Storage(0, &input), Binding::Uniform(3, &uniform)];
        if m.tables != Tables::Embedded {
            bindings.push(Binding::Storage(2, &table_bytes));
        }
        let wgsl = kernel.to_string();
        // The workgroup size the entry point declares (the SPIR-V module's default one).
        let parsed = wgpu::naga::front::wgsl::parse_str(&wgsl).unwrap_or_else(|e| panic!("{name}: {e}"));
        let local_size = parsed.entry_points[0].workgroup_size[0];
        let got = gpu.run(&wgsl, local_size, count, &bindings, 1, want.len()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let bad = compare(name, &got, &want, input_of);
        println!(
            "{name} (WebGPU, {}, {:?} tables, {:?} gradients, {} bytes) on {}: {} passed, {bad} failed",
            kernel.entry_file,
            kernel.tables,
            kernel.gradient,
            wgsl.len(),
            gpu.adapter.name,
            want.len() - bad
        );
        if bad > 0 {
            failed.push(format!("{name}: {bad} of {}", want.len()));
        }
    }
    assert!(failed.is_empty(), "values differ from the f32 profile: {}", failed.join("; "));
}

/// A Bevy user's shader: the library imported by path, two of its functions by name.
const BEVY_USER: &str = r#"
#import inoise::{inoise_noise3, inoise_fbm3}

struct Params { count: u32 }
@group(0) @binding(0) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> results: array<f32>;
@group(0) @binding(4) var<uniform> params: Params;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= params.count) { return; }
    results[2u * i] = inoise_noise3(points[i].xyz);
    results[2u * i + 1u] = inoise_fbm3(points[i].xyz, 5, 1.9, 0.55);
}
"#;

#[test]
fn bevy_form_composes_with_naga_oil_and_matches_the_f32_profile() {
    let module = compose_with_bevy_form(BEVY_USER, "user.wgsl");
    let gpu = gpu();
    let pts = points();
    let count = pts.len() as u32;
    let got = gpu
        .run_source(
            wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(module)),
            64,
            count,
            &[Binding::Storage(0, &vec4s(&pts)), Binding::Uniform(4, &words(&[count, 0, 0, 0]))],
            1,
            pts.len() * 2,
        )
        .unwrap_or_else(|e| panic!("Bevy import: {e}"));
    let n = Noise::PERLIN;
    let want: Vec<f32> = pts.iter().flat_map(|&p| [n.noise(p), n.fbm(p, &FRACTAL)]).collect();
    let bad = compare(&format!("Bevy import on {}", gpu.adapter.name), &got, &want, |i| {
        format!("{} of {:?}", ["noise3", "fbm3"][i % 2], pts[i / 2])
    });
    println!("Bevy import (naga_oil) on {}: {} passed, {bad} failed", gpu.adapter.name, want.len() - bad);
    assert_eq!(bad, 0, "{bad} of {} values differ from the f32 profile", want.len());
}

/// The public functions of the WGSL library are the Public API of the GLSL include: the same
/// names (read from the GLSL's prototypes), nothing more; the Bevy form is the library after
/// its import path; no kernel needs push constants.
#[test]
fn library_has_the_glsl_public_api() {
    let lib = inoise_shaders::INOISE_WGSL;
    assert_eq!(inoise_shaders::INOISE_WGSL_BEVY, format!("#define_import_path inoise\n\n{lib}"));
    let glsl: Vec<&str> = inoise_shaders::INOISE_GLSL
        .lines()
        .filter(|l| !l.starts_with(' ') && l.ends_with(");") && !l.contains('='))
        .filter_map(|l| l.split_once(" inoise_").map(|(_, rest)| rest.split('(').next().unwrap_or("")))
        .filter(|name| !name.starts_with("i_") && !name.starts_with("tables_"))
        .collect();
    assert!(glsl.len() >= 20, "the GLSL prototypes were not found: {glsl:?}");
    let module = wgpu::naga::front::wgsl::parse_str(lib).unwrap_or_else(|e| panic!("{}", e.emit_to_string(lib)));
    let mut wgsl: Vec<&str> = module
        .functions
        .iter()
        .filter_map(|(_, f)| f.name.as_deref()?.strip_prefix("inoise_"))
        .filter(|name| !name.starts_with("i_"))
        .collect();
    let mut sorted = glsl.clone();
    sorted.sort_unstable();
    wgsl.sort_unstable();
    assert_eq!(wgsl, sorted, "WGSL public functions vs the GLSL Public API");
    for (name, kernel) in inoise_shaders::wgsl_kernels() {
        assert!(!kernel.to_string().contains("var<immediate>"), "{name} uses push constants");
    }
}

/// The README's WGSL quick start: the fragment shader composes with the Bevy form through
/// naga_oil and validates with no capabilities (plain WebGPU).
#[test]
fn readme_wgsl_example_composes_and_validates() {
    let readme = include_str!("../../../README.md");
    let section = readme.split("## Quick start: WGSL and Bevy").nth(1).expect("the README's WGSL section");
    let block = section.split("```wgsl\n").nth(1).and_then(|s| s.split("```").next()).expect("a wgsl block");
    assert!(block.contains("#import inoise::"), "{block}");
    compose_with_bevy_form(block, "README.md");
}

/// `source` composed by naga_oil (Bevy's composer) with the library's Bevy form registered as
/// the module `inoise`, and validated with no capabilities (what plain WebGPU offers).
fn compose_with_bevy_form(source: &str, file_path: &str) -> wgpu::naga::Module {
    use naga_oil::compose::{ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderLanguage, ShaderType};
    use wgpu::naga::valid::{Capabilities, ValidationFlags, Validator};
    let mut composer = Composer::default();
    if let Err(e) = composer.add_composable_module(ComposableModuleDescriptor {
        source: inoise_shaders::INOISE_WGSL_BEVY,
        file_path: "inoise.wgsl",
        language: ShaderLanguage::Wgsl,
        ..Default::default()
    }) {
        panic!("naga_oil refuses the Bevy form: {}", e.emit_to_string(&composer));
    }
    let module = composer
        .make_naga_module(NagaModuleDescriptor {
            source,
            file_path,
            shader_type: ShaderType::Wgsl,
            ..Default::default()
        })
        .unwrap_or_else(|e| panic!("naga_oil cannot compose {file_path}: {}", e.emit_to_string(&composer)));
    Validator::new(ValidationFlags::all(), Capabilities::empty())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{file_path} composed does not validate: {e:?}"));
    module
}
