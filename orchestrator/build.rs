fn main() {
    println!("cargo:rerun-if-changed=src/fmu/logger.c");
    cc::Build::new()
        .file("src/fmu/logger.c")
        .warnings(true)
        .compile("fmusyn_logger");
}
