//! Links SUNDIALS' KLU linear solver, which `sundials-sys` links only with its `klu` feature
//! (that feature builds SuiteSparse from source through another crate). Debian's
//! `libsundials-dev` ships `libsundials_sunlinsolklu`, itself linked against the system's KLU
//! (`libklu`), so naming it is all the sparse solver needs; `scripts/ensure-deps` installs
//! `libsundials-dev`.
fn main() {
    if let Ok(dir) = std::env::var("SUNDIALS_LIBRARY_DIR") {
        println!("cargo:rustc-link-search=native={dir}");
    }
    println!("cargo:rerun-if-env-changed=SUNDIALS_LIBRARY_DIR");
    println!("cargo:rustc-link-lib=dylib=sundials_sunlinsolklu");
}
