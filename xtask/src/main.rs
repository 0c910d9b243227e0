//! `cargo xtask <command>`: `tidy` checks the architecture invariants.

use std::process::ExitCode;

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
        _ => {
            eprintln!("usage: cargo xtask tidy");
            ExitCode::FAILURE
        }
    }
}
