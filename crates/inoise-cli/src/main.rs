//! `inoise`: evaluate Improved Noise from the command line.

use clap::{Parser, Subcommand};
use inoise_cli::{bake, bench, check, devices, eval, isolate, paper, web};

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
    /// List the devices of an API (Vulkan by default) with the properties and limits that matter here.
    Devices(devices::Args),
    /// Run every module (or one) on a device and compare with the reference, bit for bit.
    Check(check::Args),
    /// Throughput of every kernel and of the CPU paths, as ratios to a baseline.
    Bench(bench::Args),
    /// The paper's Figures 1 and 2 as PNG, rendered on the device, and its defects measured.
    Paper(paper::Args),
    /// Write a static web page that runs the WebGPU conformance check in a browser.
    Web(web::Args),
    /// A tileable texture (periodic noise or a tiling fractal) as 16-bit PNG or float EXR.
    Bake(bake::Args),
    /// What `inoise check` runs for each module, in a process of its own: reads the job on
    /// stdin, reports on stdout (docs/CONFORMANCE.md, "One process a module").
    #[command(hide = true)]
    CheckOne,
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.cmd {
        Cmd::Eval(args) => eval::run(&args),
        Cmd::Devices(args) => devices::run(&args),
        Cmd::Check(args) => check::run(&args),
        Cmd::Bench(args) => bench::run(&args),
        Cmd::Paper(args) => paper::run(&args),
        Cmd::Bake(args) => bake::run(&args),
        Cmd::Web(args) => web::run(&args),
        Cmd::CheckOne => isolate::run_child(),
    };
    let code = match result {
        Ok(()) => 0,
        Err(f) if f.is_stdout_closed() => 0,
        Err(f) => {
            eprintln!("inoise: {:#}", f.error);
            i32::from(f.code)
        }
    };
    // Not a return from main: after a device fault the driver may still be running the work
    // in threads of its own, which the C runtime's exit handlers would tear down under it.
    inoise_vk::exit(code)
}
