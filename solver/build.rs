//! Links SUNDIALS' KLU linear solver, which `sundials-sys` links only with its `klu` feature
//! (that feature builds SuiteSparse from source through another crate). Debian's
//! `libsundials-dev` ships `libsundials_sunlinsolklu` and `libsuitesparse-dev` the KLU it calls
//! (`scripts/ensure-deps` installs both). They are linked statically: the dynamic versions add
//! six shared libraries (KLU and its orderings AMD, COLAMD, BTF, SuiteSparse_config) for the
//! loader to map at every start of `fairway`, about 1 ms per process, which a command that
//! simulates a small model for a millisecond would pay in full.
fn main() {
    for var in ["SUNDIALS_LIBRARY_DIR", "KLU_LIBRARY_DIR"] {
        println!("cargo:rerun-if-env-changed={var}");
        if let Ok(dir) = std::env::var(var) {
            println!("cargo:rustc-link-search=native={dir}");
        }
    }
    // Debian's multiarch directory, where both packages put their static archives.
    for dir in [
        "/usr/lib/x86_64-linux-gnu",
        "/usr/lib/aarch64-linux-gnu",
        "/usr/lib",
    ] {
        if std::path::Path::new(dir).join("libklu.a").exists() {
            println!("cargo:rustc-link-search=native={dir}");
            break;
        }
    }
    // Users first: the integrators call the solvers, KLU its orderings, everything the config.
    for lib in [
        "sundials_ida",
        "sundials_cvode",
        "sundials_sunlinsolklu",
        "sundials_sunlinsolband",
        "sundials_sunlinsoldense",
        "sundials_sunnonlinsolfixedpoint",
        "sundials_sunnonlinsolnewton",
        "sundials_sunmatrixsparse",
        "sundials_sunmatrixband",
        "sundials_sunmatrixdense",
        "sundials_nvecserial",
        "klu",
        "amd",
        "colamd",
        "btf",
        "suitesparseconfig",
    ] {
        println!("cargo:rustc-link-lib=static={lib}");
    }
}
