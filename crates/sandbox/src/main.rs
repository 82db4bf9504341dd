//! The `sandbox` binary: see `sandbox --help` and [`sandbox::cli`].

fn main() -> std::process::ExitCode {
    sandbox::cli::main()
}
