//! Prints the reconstruction-accuracy benchmark (`docs/bench.md`'s table) for the given
//! `n_s` values (default 1500): `cargo run --release -p grasp-bench --example
//! reconstruction_accuracy -- 1500 6000`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let points: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let points = if points.is_empty() {
        vec![1500]
    } else {
        points
    };
    let set = grasp_bench::unseen_object_set(&repo_fixtures::fixture("third_party"))?;
    let rows =
        grasp_bench::reconstruction_accuracy_benchmark(&set, &points, grasp_bench::HULL_GRID)?;
    println!(
        "{:<22} {:>6} {:>7} {:>7} {:>6} {:>7} {:>7} {:>5} {:>5} {:>8} {:>5} {:>6} {:>7}",
        "object",
        "n",
        "chamf",
        "hull",
        "ratio",
        "r-hull",
        "haus",
        "wrap",
        "out",
        "low_mm",
        "below",
        "iters",
        "ms"
    );
    let mut factors = String::new();
    for row in rows {
        let r = match &row.result {
            Ok(r) => r,
            Err(e) => {
                println!(
                    "{:<22} {:>6} refused: {e}",
                    row.object, row.requested_points
                );
                continue;
            }
        };
        println!(
            "{:<22} {:>6} {:>7.3} {:>7.3} {:>6.2} {:>7.3} {:>7.2} {:>5.2} {:>5} {:>8.3} {:>5} {:>6} {:>7.1}",
            row.object,
            r.points,
            r.chamfer_mm,
            r.hull_chamfer_mm,
            r.ratio,
            r.recon_vs_hull_mm,
            r.hausdorff_mm,
            r.wrap_factor,
            r.hull_vertices_outside_preshape,
            r.lowest_above_table_mm,
            r.points_below_table,
            r.iterations,
            r.recon_ms
        );
        factors += &format!(
            "{:<22} silhouette {:.3} containment {:.3} preshape {:.2} ms\n",
            row.object, r.silhouette_factor, r.containment_factor, r.preshape_ms
        );
    }
    print!("{factors}");
    Ok(())
}
