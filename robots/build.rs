//! Generates one module per description in `descriptions/`, in sorted file-name order, with
//! the registry `robots.rs`, through [`eldyn_codegen::Builder`]. Bound constants come from
//! each description's `<stem>.bounds.toml`; a stale one is reported as a warning. A bad
//! description stops the build with its rendered diagnostic (no panic, no backtrace).

fn main() {
    let built = eldyn_codegen::Builder::new()
        .folder("descriptions")
        .display_prefix("robots/descriptions")
        .registry("robots.rs")
        .compile();
    if let Err(e) = built {
        eprintln!("{e}");
        std::process::exit(1);
    }
}
