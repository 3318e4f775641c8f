//! Figure kernels (`Kind::Figure`): no input; pixel `i` of a `size`-pixel square, one panel
//! (classic or improved noise) a run, with the scene of `crate::figures`. Figure 2 is checked
//! bit for bit; Figure 1 shades with `sqrt` and `pow`, which Vulkan does not round correctly,
//! so `inoise paper` compares it within a bound.

use super::Checked;
use crate::figures::{self, Panel};
use crate::modules::LoadedModule;
use anyhow::Result;
use inoise::Noise;
use inoise_shaders::Figure;

/// The side of the image Figure 2 is checked on (both panels).
pub const CHECK_SIZE: u32 = 128;

/// The push constants: `count`, `size`, `inv_size` (1/size, as the CPU render uses it) and
/// `basis` (0 classic, 1 improved).
fn push(m: &LoadedModule, size: u32, panel: Panel) -> Result<Vec<u8>> {
    let mut p = m.push();
    p.u32("count", size * size)?.u32("size", size)?.f32("inv_size", 1.0 / size as f32)?;
    p.u32("basis", if panel == Panel::Classic { 0 } else { 1 })?;
    Ok(p.bytes().to_vec())
}

/// Renders one panel of `m` on the device, in one chunk (its pixel index would restart in a
/// second one).
pub fn render(
    ctx: &inoise_vk::Context,
    m: &LoadedModule,
    panel: Panel,
    size: u32,
) -> Result<(Vec<f32>, inoise_vk::RunStats)> {
    super::run_image(ctx, m, &[], &push(m, size, panel)?, &[], size * size)
}

/// The f32 mirror and the f64 reference of a figure's pixel.
fn reference(noise: &Noise, f: Figure, panel: Panel, px: u32, py: u32, size: u32) -> (f32, f64) {
    match f {
        Figure::Fig1 => {
            let v = figures::fig1_pixel(noise, panel, px, py, size);
            (v, v as f64)
        }
        Figure::Fig2 => (figures::fig2_value(noise, panel, px, py), figures::fig2_value_f64(noise, panel, px, py)),
    }
}

/// How many pixels [`check`] evaluates.
pub fn check_len() -> u64 {
    (CHECK_SIZE * CHECK_SIZE * 2) as u64
}

/// Renders both panels of `m` and compares every pixel with the CPU render.
pub fn check(ctx: &inoise_vk::Context, m: &LoadedModule, f: Figure, progress: &dyn Fn(u64)) -> Result<Checked> {
    let noise = Noise::PERLIN;
    let size = CHECK_SIZE;
    let mut r = Checked::new();
    for panel in Panel::BOTH {
        let (got, stats) = render(ctx, m, panel, size)?;
        r.account(&stats);
        for (i, got) in got.into_iter().enumerate() {
            let (px, py) = (i as u32 % size, i as u32 / size);
            let (want, reference) = reference(&noise, f, panel, px, py, size);
            let input = || format!("panel {} pixel ({px}, {py})", panel.letter());
            r.tally.add(i as u64, 0, input, got, want, reference);
        }
        r.points += (size * size) as u64;
        progress((size * size) as u64);
    }
    Ok(r)
}
