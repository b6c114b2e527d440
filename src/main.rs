fn main() {
    std::process::exit(meshc::cli::run(std::env::args_os()).code());
}
