//! The `srem` binary: a thin shell over `srem::cli`.

fn main() -> std::process::ExitCode {
    srem::cli::main()
}
