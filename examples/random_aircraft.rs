//! Writes the deterministic random aircraft of `flexdyn::testing` as a TOML
//! file, to run the CLI on large models (README "Performance"):
//!
//! `cargo run --release --example random_aircraft -- 100 1 /tmp/random-100.toml`
//! (modes, seed, path).

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [modes, seed, path] = args.as_slice() else {
        return Err("usage: random_aircraft MODES SEED PATH".into());
    };
    let modes: usize = modes.parse()?;
    if modes == 0 {
        return Err("MODES must be at least 1".into());
    }
    std::fs::write(
        path,
        flexdyn::testing::random_aircraft_toml(modes, seed.parse()?),
    )?;
    println!("wrote {path}");
    Ok(())
}
