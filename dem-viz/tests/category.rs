//! `category_map`: both files with the legend and marker labels; each category's cells in its own
//! colour; bad input named.

mod common;

use common::*;
use dem_viz::*;

#[test]
fn category_map_draws_cells_legend_and_markers() {
    let dir = fresh_dir("category");
    let names: Vec<String> = ["directional", "transitional", "pulsed"]
        .map(String::from)
        .to_vec();
    let cells: Vec<Cell> = (0..4)
        .flat_map(|i| {
            (0..3).map(move |j| Cell {
                x: i as f64,
                y: j as f64,
                category: (i + j) % 3,
            })
        })
        .collect();
    let markers = [Marker {
        label: "steel-steel".into(),
        x: 1.3,
        y: 0.4,
    }];
    let stem = dir.join("map");
    let axes = Axes::new("Regimes", "log10 mass ratio", "log10 stiffness ratio");
    let paths = category_map(&stem, &axes, &names, &cells, (0.5, 0.5), &markers).unwrap();
    assert_eq!(paths.len(), 2);
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    for label in [
        "directional",
        "transitional",
        "pulsed",
        "steel-steel",
        "log10 mass ratio",
    ] {
        assert!(svg.contains(label), "SVG lacks {label}");
    }
    assert_eq!(png_size(&paths[1]), svg_size(&svg));
    // Bad input: a category without a name, a non-finite cell.
    let bad = [Cell {
        x: 0.0,
        y: 0.0,
        category: 3,
    }];
    let e = category_map(&dir.join("bad"), &axes, &names, &bad, (0.5, 0.5), &[]).unwrap_err();
    assert!(e.to_string().contains("cell.category"), "{e}");
    let nan = [Cell {
        x: f64::NAN,
        y: 0.0,
        category: 0,
    }];
    assert!(category_map(&dir.join("nan"), &axes, &names, &nan, (0.5, 0.5), &[]).is_err());
    assert!(category_map(&dir.join("none"), &axes, &names, &[], (0.5, 0.5), &[]).is_err());
    assert!(!dir.join("bad.svg").exists() && !dir.join("nan.png").exists());
}
