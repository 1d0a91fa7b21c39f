//! `fuzz-seeds [FOLDER]`: writes every target's seeds into `FOLDER/<target>/` (default
//! `fuzz/targets/corpus`, where `cargo fuzz run` looks), from the checkout it runs in.

use std::path::PathBuf;

fn main() -> std::io::Result<()> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = std::env::args()
        .nth(1)
        .map_or_else(|| root.join("fuzz/targets/corpus"), PathBuf::from);
    for target in srem_fuzz::TARGETS {
        let dir = out.join(target.name);
        std::fs::create_dir_all(&dir)?;
        let seeds = srem_fuzz::seeds::seeds(target.name, &root);
        for (i, seed) in seeds.iter().enumerate() {
            std::fs::write(dir.join(format!("seed-{i:04}")), seed)?;
        }
        println!("{}: {} seeds in {}", target.name, seeds.len(), dir.display());
    }
    Ok(())
}
