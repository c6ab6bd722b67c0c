use clap::Parser;

fn main() {
    let cli = flexdyn::cli::Cli::parse();
    if let Err(e) = flexdyn::cli::run(cli) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
