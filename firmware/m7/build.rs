//! Puts the memory map of the chosen target (QEMU mps2-an500 by default, STM32H743 with the
//! `stm32h743` feature) where cortex-m-rt's `link.x` looks for `memory.x`.
use std::path::PathBuf;

fn main() {
    let source = if std::env::var_os("CARGO_FEATURE_STM32H743").is_some() {
        "memory-stm32h743.x"
    } else {
        "memory-mps2-an500.x"
    };
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR is set by cargo"));
    std::fs::copy(source, out.join("memory.x")).expect("copy the memory map");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory-mps2-an500.x");
    println!("cargo:rerun-if-changed=memory-stm32h743.x");
    println!("cargo:rerun-if-changed=build.rs");
}
