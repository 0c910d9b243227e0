//! `cargo xtask <command>`: `tidy` checks the architecture invariants; `bench [--quick]`
//! regenerates `docs/bench.md` (see `bench.rs`).

use std::process::ExitCode;

mod bench;

fn main() -> ExitCode {
    let command = std::env::args().nth(1);
    match command.as_deref() {
        Some("tidy") => {
            let root = xtask::tidy::workspace_root();
            match xtask::tidy::check_all(&root) {
                Ok(v) if v.is_empty() => {
                    println!("tidy: all architecture invariants hold");
                    ExitCode::SUCCESS
                }
                Ok(violations) => {
                    for v in &violations {
                        eprintln!("tidy: {v}");
                    }
                    eprintln!("tidy: {} violation(s)", violations.len());
                    ExitCode::FAILURE
                }
                Err(e) => {
                    eprintln!("tidy: {e:#}");
                    ExitCode::FAILURE
                }
            }
        }
        Some("bench") => {
            let args: Vec<String> = std::env::args().skip(2).collect();
            let result = bench::BenchArgs::parse(&args)
                .and_then(|a| bench::run(&xtask::tidy::workspace_root(), &a));
            match result {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("bench: {e:#}");
                    ExitCode::FAILURE
                }
            }
        }
        _ => {
            eprintln!("usage: cargo xtask tidy | cargo xtask bench [--quick]");
            ExitCode::FAILURE
        }
    }
}
