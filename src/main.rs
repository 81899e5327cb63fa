//! The `sillywalk` command: parse the arguments, run the subcommand, print
//! its summary line or the error chain on one line, exit.

mod cli;

use clap::Parser;

fn main() {
    // Mesa's Vulkan device-select layer connects to a display server to
    // learn which GPU drives the screen, and where there is none (a headless
    // machine, CI) it prints `error: XDG_RUNTIME_DIR is invalid or not set
    // in the environment` twice on every GPU start. sillywalk draws on no
    // screen and chooses its adapter itself (`gpu::GpuContext::new`: a real
    // GPU before a software one, or `WGPU_ADAPTER_NAME`), so the layer is
    // switched off unless the user has set NODEVICE_SELECT either way. Here,
    // before any thread exists, the environment is safe to change.
    if std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    let args = cli::Cli::parse();
    match cli::dispatch(&args).and_then(|s| s.finish()) {
        Ok(line) => println!("{line}"),
        Err(e) => {
            eprintln!("error: {}", cli::one_line(&e));
            std::process::exit(1);
        }
    }
}
