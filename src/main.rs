//! The `wavrad` command line: parse → validate → call the library → exit code.
//!
//! Exit codes: 0 success, 2 bad input (a scene, an option, a size), 1 any
//! other failure.

mod cli;

use std::process::ExitCode;

use clap::Parser;

/// Joins `--opt -4` and `--tol -1e-6` into `--opt=-4`, so that a negative
/// number is read as the option's value and refused by that option's own
/// check (naming it), not taken for an unknown flag `-4`.
fn join_negative_values(args: impl Iterator<Item = std::ffi::OsString>) -> Vec<std::ffi::OsString> {
    let mut out: Vec<std::ffi::OsString> = Vec::new();
    for a in args {
        let negative_number = a
            .to_str()
            .is_some_and(|s| s.starts_with('-') && s.parse::<f64>().is_ok());
        let joins = out.len() > 1
            && out
                .last()
                .and_then(|p| p.to_str())
                .is_some_and(|p| p.starts_with("--") && p.len() > 2 && !p.contains('='));
        if negative_number && joins {
            let mut prev = out.pop().unwrap_or_default();
            prev.push("=");
            prev.push(&a);
            out.push(prev);
        } else {
            out.push(a);
        }
    }
    out
}

fn main() -> ExitCode {
    let args = match cli::Cli::try_parse_from(join_negative_values(std::env::args_os())) {
        Ok(a) => a,
        Err(e) if e.use_stderr() => {
            // One line: clap's message without its usage hint.
            let text = e.render().to_string();
            let line: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
                .filter(|l| !l.is_empty())
                .collect();
            eprintln!("{}", line.join(" "));
            return ExitCode::from(2);
        }
        Err(e) => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {}", cli::unstage_paths(&format!("{err:#}")));
            if err.downcast_ref::<cli::InputError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
