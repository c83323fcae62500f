//! The default object set: 418 objects with a 60 easy + 36 hard test split, generated in well
//! under a minute, identical for the same seed, different for another seed, every object with
//! a valid surface mesh, positive mass, sizes inside the issue's ranges.

use std::time::Instant;

use fastgrasp_core::{Difficulty, Split};
use fastgrasp_objects::{Mesh, default_set, split_counts};

#[test]
fn default_set_is_deterministic_sized_and_valid() {
    let t = Instant::now();
    let a = default_set(7).unwrap();
    let secs = t.elapsed().as_secs_f64();
    eprintln!("default set: {} objects in {secs:.2} s", a.len());
    assert!(
        secs < 60.0,
        "generation takes {secs:.1} s, must be under a minute"
    );
    let c = split_counts(&a);
    assert_eq!((c.objects, c.test_easy, c.test_hard), (418, 60, 36));
    assert_eq!(c.train, 418 - 96);

    let b = default_set(7).unwrap();
    assert_eq!(a, b, "same seed, same set");
    let other = default_set(8).unwrap();
    assert_ne!(
        a[0].dims_m, other[0].dims_m,
        "another seed draws other sizes"
    );

    for o in &a {
        Mesh::new(o.vertices.clone(), o.faces.clone())
            .validate()
            .unwrap_or_else(|e| panic!("{}: {e}", o.id));
        assert!(o.mass_kg > 0.0, "{} mass {} kg", o.id, o.mass_kg);
        let max_ext = o.dims_m.iter().cloned().fold(0.0, f64::max);
        assert!(
            o.dims_m[2] <= 0.251,
            "{} is {} m tall (at most ~25 cm)",
            o.id,
            o.dims_m[2]
        );
        match (o.difficulty, o.category.as_str()) {
            (Difficulty::Easy, _) => {
                assert!(
                    (0.05..=0.5).contains(&o.mass_kg),
                    "{}: easy mass 50-500 g, got {} kg",
                    o.id,
                    o.mass_kg
                );
                let min_xy = o.dims_m[0].min(o.dims_m[1]);
                assert!(
                    (0.039..=0.101).contains(&min_xy),
                    "{}: 4-10 cm across the grasp, got {min_xy} m",
                    o.id
                );
            }
            (Difficulty::Hard, "small") => assert!(
                max_ext < 0.03,
                "{}: small items under 3 cm, got {max_ext} m",
                o.id
            ),
            (Difficulty::Hard, "rod") => assert!(
                max_ext >= 0.15,
                "{}: rods are 15-30 cm long, got {max_ext} m",
                o.id
            ),
            (Difficulty::Hard, "plate" | "disc") => {
                assert!(o.dims_m[2] <= 0.01, "{}: thin, got {} m", o.id, o.dims_m[2])
            }
            _ => {}
        }
        // Origin at the bounding-box centre: the surface spans ±dims/2 and rests rest_z below.
        let b = Mesh::new(o.vertices.clone(), o.faces.clone())
            .aabb()
            .unwrap();
        for k in 0..3 {
            assert!(
                (b.min[k] + o.dims_m[k] / 2.0).abs() < 1e-9,
                "{} centred on axis {k}",
                o.id
            );
        }
        assert!(
            (b.min[2] + o.rest_z).abs() < 1e-9,
            "{} rests on its lowest point",
            o.id
        );
        assert!(o.geoms_xml.contains(r#"contype="2" conaffinity="31""#));
    }
    let test_ids: Vec<_> = a
        .iter()
        .filter(|o| o.split == Split::Test)
        .map(|o| o.id.clone())
        .collect();
    assert_eq!(test_ids.len(), 96);
}
