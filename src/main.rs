use clap::Parser;

fn main() {
    let cli = argos::cli::Cli::parse();
    match argos::cli::run(&cli) {
        Ok(out) => print!("{out}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
