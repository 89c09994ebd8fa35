//! Speed-against-accuracy tables, printed by `cargo xtask tradeoff [AREA]`
//! (`shapes`, `bvolume`, or `all`). Run in release: the timings mean nothing otherwise.

fn main() {
    let area = std::env::args().nth(1).unwrap_or_else(|| "all".into());
    type Table = (&'static str, fn() -> String);
    let tables: [Table; 2] = [
        ("shapes", raycast::shapes::tradeoff::table),
        ("bvolume", raycast::mesh::bvolume::tradeoff_table),
    ];
    let mut printed = false;
    for (name, table) in tables {
        if area == "all" || area == name {
            println!("## {name}\n\n{}", table());
            printed = true;
        }
    }
    if !printed {
        eprintln!("unknown area `{area}`: expected one of shapes, bvolume, all");
        std::process::exit(2);
    }
}
