//! The soilbag command-line tool: the lab tests, experiment files, the validation campaign,
//! the convergence study, the bench and the engine comparison (`soilbag --help`).

fn main() -> std::process::ExitCode {
    soilbag::cli::main(std::env::args_os())
}
