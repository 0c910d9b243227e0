//! `cargo xtask bench [--quick]`: regenerates `docs/bench.md` and `docs/bench/*.png`
//! (docs/conventions.md, Performance targets) by running the CLI's hidden `bench` subcommand in release mode,
//! `cargo run --release -p grasp-cli --bin grasp -- bench --out docs [--quick]`, from
//! the workspace root with the terminal's stdio. xtask does not link grasp-cli: the
//! report is computed by the optimised binary, not by this debug-built tool.

use std::path::Path;
use std::process::Command;

use anyhow::{Context, bail};

/// Options of `cargo xtask bench`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BenchArgs {
    /// `--quick`: the shrunken report (a smoke run, not the reference numbers).
    pub quick: bool,
}

impl BenchArgs {
    /// Parses the arguments after `bench`; only `--quick` is accepted.
    pub fn parse<S: AsRef<str>>(args: &[S]) -> anyhow::Result<Self> {
        let mut out = Self::default();
        for a in args {
            match a.as_ref() {
                "--quick" => out.quick = true,
                other => bail!("unknown argument '{other}' (usage: cargo xtask bench [--quick])"),
            }
        }
        Ok(out)
    }
}

/// The command that computes the report, run from the workspace `root`. Uses the `cargo`
/// that runs xtask (`$CARGO`) when set.
pub fn bench_command(root: &Path, args: &BenchArgs) -> Command {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root).args([
        "run",
        "--release",
        "-p",
        "grasp-cli",
        "--bin",
        "grasp",
        "--",
        "bench",
        "--out",
        "docs",
    ]);
    if args.quick {
        cmd.arg("--quick");
    }
    cmd
}

/// Runs [`bench_command`] with inherited stdio; fails on a spawn error or a non-zero exit.
pub fn run(root: &Path, args: &BenchArgs) -> anyhow::Result<()> {
    let mut cmd = bench_command(root, args);
    let status = cmd
        .status()
        .with_context(|| format!("cannot run {cmd:?}"))?;
    if !status.success() {
        bail!("`grasp bench` failed ({status})");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_quick_and_rejects_anything_else() {
        assert_eq!(
            BenchArgs::parse::<&str>(&[]).unwrap(),
            BenchArgs { quick: false }
        );
        assert_eq!(
            BenchArgs::parse(&["--quick"]).unwrap(),
            BenchArgs { quick: true }
        );
        assert!(BenchArgs::parse(&["--full"]).is_err());
    }

    #[test]
    fn the_command_runs_the_release_cli_from_the_root() {
        let root = Path::new("/some/root");
        let cmd = bench_command(root, &BenchArgs { quick: true });
        assert_eq!(cmd.get_current_dir(), Some(root));
        let args: Vec<_> = cmd
            .get_args()
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            args,
            [
                "run",
                "--release",
                "-p",
                "grasp-cli",
                "--bin",
                "grasp",
                "--",
                "bench",
                "--out",
                "docs",
                "--quick"
            ]
        );
        let plain = bench_command(root, &BenchArgs::default());
        assert_eq!(plain.get_args().count(), 10);
    }
}
