//! `hddas`: the HDD-AS Lab command line and dashboard server.

fn main() -> std::process::ExitCode {
    hddas_server::cli::main()
}
