//! `inoise`: evaluate Improved Noise from the command line.

use clap::{Parser, Subcommand};
use inoise_cli::{bake, bench, check, devices, eval, paper_cmd};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "inoise", version, about = "Ken Perlin's Improved Noise: evaluate, check, measure")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Evaluate noise at points read from stdin or a file, one `x y z` (or `x y`) per line.
    Eval(eval::Args),
    /// List the Vulkan devices with the properties and limits that matter here.
    Devices,
    /// Run every module (or one) on a device and compare with the reference, bit for bit.
    Check(check::Args),
    /// Throughput of every kernel and of the CPU paths, as ratios to a baseline.
    Bench(bench::Args),
    /// The paper's Figures 1 and 2 as PNG, rendered on the device, and its defects measured.
    Paper(paper_cmd::Args),
    /// A tileable texture (periodic noise or a tiling fractal) as 16-bit PNG or float EXR.
    Bake(bake::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.cmd {
        Cmd::Eval(args) => eval::run(&args),
        Cmd::Devices => devices::run(),
        Cmd::Check(args) => check::run(&args),
        Cmd::Bench(args) => bench::run(&args),
        Cmd::Paper(args) => paper_cmd::run(&args),
        Cmd::Bake(args) => bake::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) if is_broken_pipe(&f.error) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("inoise: {:#}", f.error);
            ExitCode::from(f.code)
        }
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
}
