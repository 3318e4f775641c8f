//! The paper's figures on the device against the CPU, and its defects as numbers
//! against thresholds measured here (docs/PAPER.md has the full-size figures).

use inoise::Noise;
use inoise_cli::figures::{self, Panel};
use inoise_cli::paper::{FIG1_LEVELS_BOUND, compare, render_cpu, render_device};
use inoise_conformance::context;
use inoise_shaders::Figure;

#[test]
fn device_figures_match_the_cpu_figures() {
    let ctx = context();
    let size = 160;
    for panel in Panel::BOTH {
        for fig in [Figure::Fig1, Figure::Fig2] {
            let cpu = render_cpu(&Noise::PERLIN, fig, panel, size, &|_| {});
            let dev = render_device(&ctx, fig, panel, size).expect("render on the device");
            let d = compare(fig, panel, &dev, &cpu);
            if fig == Figure::Fig2 {
                assert_eq!(d.exact, d.pixels, "figure 2{}: noise values are exact", panel.letter());
            } else {
                // sqrt and pow are not correctly rounded in Vulkan: measured 4.3e-6, 1 grey level.
                assert!(d.max_abs < 1e-4 && d.max_levels <= FIG1_LEVELS_BOUND, "figure 1{}: {d:?}", panel.letter());
                assert!(d.exact * 2 > d.pixels, "most pixels are bit-identical: {d:?}");
            }
        }
    }
    assert!(ctx.take_messages().is_empty());
}

#[test]
fn the_two_defects_as_numbers() {
    let (a, b) = (
        figures::defects(&Noise::PERLIN, Panel::Classic, 1_000_000, 2002),
        figures::defects(&Noise::PERLIN, Panel::Improved, 1_000_000, 2002),
    );
    println!("classic {a:?}\nimproved {b:?}");
    // Second-order discontinuity (measured: classic 12.4, improved 1.7e-12; the bump
    // normal's derivative 1.11 against 7.5e-6, the finite-difference resolution).
    assert!(a.d2_jump > 5.0 && b.d2_jump < 1e-10, "{} {}", a.d2_jump, b.d2_jump);
    assert!(a.normal_derivative_jump > 0.3 && b.normal_derivative_jump < 1e-4);
    // Clumping: heavier tails for the random gradients, in units of each noise's own
    // sigma (measured at 2M samples: 4.6e-4 vs 2.7e-4 beyond 3 sigma; kurtosis 2.64 vs 2.55;
    // max 4.1 vs 3.7 sigma).
    assert!(a.share_high > 1.3 * b.share_high, "{} vs {}", a.share_high, b.share_high);
    assert!(a.kurtosis > b.kurtosis + 0.05, "{} vs {}", a.kurtosis, b.kurtosis);
    assert!(a.max_abs > b.max_abs, "{} vs {}", a.max_abs, b.max_abs);
    // Both are below a Gaussian's tails: noise is bounded.
    assert!(a.kurtosis < 3.0 && b.kurtosis < 3.0);
}
