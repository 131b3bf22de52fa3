//! Writes `assets/recorded-dye.csv`, the synthetic contour recording shipped with
//! the `recorded-dye` scenario. See `boundary_fleet::field::recorded::synthetic`.

fn main() -> std::io::Result<()> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/recorded-dye.csv");
    std::fs::write(&path, boundary_fleet::field::recorded::synthetic::csv())?;
    println!("wrote {}", path.display());
    Ok(())
}
