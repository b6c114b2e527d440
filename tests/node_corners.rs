//! Corners on mesh nodes, end to end: `meshc solve --format json` on the examples whose loops
//! have fewer than four usable vertices.

use serde_json::Value;
use std::process::Command;

fn solve(example: &str) -> Value {
    let path = format!("{}/examples/{example}", env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(env!("CARGO_BIN_EXE_meshc"))
        .args(["solve", "--format", "json", &path])
        .output()
        .expect("meshc runs");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("json")
}

fn intervals(doc: &Value, curve: &str) -> i64 {
    doc["curves"]
        .as_array()
        .expect("curves")
        .iter()
        .find(|c| c["name"] == curve)
        .and_then(|c| c["intervals"].as_i64())
        .expect("curve intervals")
}

/// Side sums, after checking every piece is a real stretch of nodes of its curve.
fn side_sums(doc: &Value, surface: usize) -> Vec<i64> {
    let s = &doc["surfaces"][surface];
    s["sides"]
        .as_array()
        .expect("sides")
        .iter()
        .map(|side| {
            let sum: i64 = side["pieces"]
                .as_array()
                .expect("pieces")
                .iter()
                .map(|p| {
                    let n = intervals(doc, p["curve"].as_str().expect("name"));
                    let (a, b) = (
                        p["from_node"].as_i64().unwrap(),
                        p["to_node"].as_i64().unwrap(),
                    );
                    assert!((0..=n).contains(&a) && (0..=n).contains(&b), "{p}");
                    assert!(a != b, "empty piece {p}");
                    (b - a).abs()
                })
                .sum();
            assert_eq!(side["intervals"], sum);
            sum
        })
        .collect()
}

#[test]
fn the_disk_maps_with_four_node_corners_a_quarter_apart() {
    let doc = solve("disk.mesh");
    let rim = intervals(&doc, "rim");
    assert_eq!(rim % 2, 0, "total {rim}");
    let s = &doc["surfaces"][0];
    assert_eq!(s["scheme"], "map");
    let corners = s["corners"].as_array().expect("corners");
    assert_eq!(corners.len(), 4);
    assert!(corners.iter().all(|c| c["curve"] == "rim"));
    let nodes: Vec<i64> = corners
        .iter()
        .map(|c| c["node"].as_i64().unwrap())
        .collect();
    for k in 0..4 {
        let gap = (nodes[(k + 1) % 4] - nodes[k]).rem_euclid(rim);
        assert!((gap - rim / 4).abs() <= 1, "corners {nodes:?} on {rim}");
    }
    let sides = side_sums(&doc, 0);
    assert_eq!(sides.iter().sum::<i64>(), rim);
    assert_eq!((sides[0], sides[1]), (sides[2], sides[3]), "{sides:?}");
    // Every rotation is as good; the tie goes to the circle's own vertex (node 0) in the
    // middle of the side that runs over it.
    assert_eq!(rim, 38);
    assert_eq!(sides, [9, 10, 9, 10]);
    assert_eq!(nodes, [5, 14, 24, 33]);
}

#[test]
fn the_union_of_circles_maps_with_node_corners_away_from_its_reflex_vertices() {
    let doc = solve("circle-union.mesh");
    let s = &doc["surfaces"][0];
    assert_eq!(s["scheme"], "map");
    let corners = s["corners"].as_array().expect("corners");
    assert_eq!(corners.len(), 4);
    for c in corners {
        // On a mesh node strictly inside its arc, so never at the two reflex vertices.
        let n = intervals(&doc, c["curve"].as_str().expect("node corner"));
        let node = c["node"].as_i64().expect("node");
        assert!(0 < node && node < n, "{c} on {n}");
        assert!(c.get("vertex").is_none());
    }
    let sides = side_sums(&doc, 0);
    assert_eq!((sides[0], sides[1]), (sides[2], sides[3]), "{sides:?}");
    // Each reflex vertex sits in the middle of its side, 9 and 10 nodes from its corners (a
    // corner one node from a reflex vertex folds the grid: `tests/exports.rs`).
    let at: Vec<(String, i64)> = corners
        .iter()
        .map(|c| {
            (
                c["curve"].as_str().unwrap().to_string(),
                c["node"].as_i64().unwrap(),
            )
        })
        .collect();
    let arc = |name: &str, node: i64| (name.to_string(), node);
    assert_eq!(
        at,
        [
            arc("west_arc", 9),
            arc("west_arc", 25),
            arc("east_arc", 9),
            arc("east_arc", 25)
        ]
    );
    assert_eq!(sides, [16, 19, 16, 19]);
}
