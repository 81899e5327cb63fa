//! The `sillywalk` command: parse the arguments, run the subcommand, print
//! its summary line or the error chain on one line, exit.

mod cli;

use clap::Parser;

fn main() {
    let args = cli::Cli::parse();
    match cli::dispatch(&args).and_then(|s| s.finish()) {
        Ok(line) => println!("{line}"),
        Err(e) => {
            eprintln!("error: {}", cli::one_line(&e));
            std::process::exit(1);
        }
    }
}
