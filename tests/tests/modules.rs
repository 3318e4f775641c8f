//! Every shipped module, one test each (nextest runs each in its own process, so each
//! test's validation messages are its own).

use inoise_cli::kernels::Target;
use inoise_conformance::check;

macro_rules! modules {
    ($($name:ident),* $(,)?) => {
        const TESTED: &[&str] = &[$(stringify!($name)),*];
        $(
            #[test]
            fn $name() {
                let m = inoise_shaders::module(stringify!($name)).expect("module is in the manifest");
                let row = check(&Target::shipped(m).expect("known kernel"));
                assert_eq!(row.validation_messages, 0, "validation messages while running {}", stringify!($name));
                assert!(row.tally.values > 0);
                assert_eq!(row.tally.exact, row.tally.values, "{}: not bit-exact with the f32 mirror", stringify!($name));
            }
        )*
    };
}

modules!(
    noise_hash,
    noise_hash_buffer,
    noise_gp,
    noise_gp_buffer,
    noise_grad,
    noise_grad_buffer,
    noise_cell,
    noise_cell_grad,
    noise_periodic,
    classic,
    classic_grad,
    fbm_grid,
    paper_fig2,
    noise_hash_shared,
    noise_gp_shared,
    noise_grid,
    noise_gp_grid,
);

/// Figure 1 shades with sqrt and pow (not correctly rounded in Vulkan): tests/paper.rs
/// compares it with the CPU within a bound instead.
const COMPARED_WITH_A_BOUND: &[&str] = &["paper_fig1"];

/// Peers are not Perlin's function: `inoise bench` times them, nothing checks them.
const PEERS: &[&str] = &["peer_mod289"];

#[test]
fn every_shipped_module_has_a_test() {
    let shipped: Vec<&str> = inoise_shaders::MODULES
        .iter()
        .map(|m| m.name)
        .filter(|n| !COMPARED_WITH_A_BOUND.contains(n) && !PEERS.contains(n))
        .collect();
    assert_eq!(shipped, TESTED, "add the new module to the list in tests/tests/modules.rs");
}
