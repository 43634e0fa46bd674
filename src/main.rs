fn main() {
    std::process::exit(bridge::cli::main());
}
