//! Holes as the scan lines find them, against closed forms and an exact reference.

use super::*;

/// Scan lines that meet no disc are passed in one step: discs far apart and a range so
/// short beside the window that its lines are capped lose nothing the exact share has, and
/// the ground between them is one hole.
#[test]
fn lines_that_meet_no_disc_are_passed_without_losing_ground() {
    let window = (0.0, 0.0, 100.0, 100.0);
    for r in [3.0, 1e-3, 1e-6] {
        let pts = [(50.0, 10.0), (20.0, 60.0), (80.0, 60.5), (70.0, 95.0)];
        let s = scan(&pts, r, window);
        let exact = covered_in(&pts, r, window)[0] * s.area;
        let want = 4.0 * PI * r * r;
        assert!((exact - want).abs() < 1e-9 * want, "r {r}: {exact}");
        let scanned = s.covered[0];
        assert!(
            (scanned - exact).abs() <= 1e-3 * s.area,
            "r {r}: {scanned} against {exact}"
        );
        let roots: Vec<f64> = (0..s.holes.parent.len())
            .filter(|&i| s.holes.parent[i] == i)
            .map(|i| s.holes.area[i])
            .filter(|&a| a > 0.0)
            .collect();
        assert_eq!(roots.len(), 1, "r {r}: {roots:?}");
        let hole = s.area - exact;
        assert!(
            (roots[0] - hole).abs() <= 2e-3 * hole,
            "r {r}: {roots:?} against {hole}"
        );
    }
}

/// Holes are the uncovered ground's, as Shapely's exact union of the discs finds them
/// (each a 1024-gon): a passage 8 cm wide between two discs joins the ground either side,
/// a sliver 5 mm high between a disc and the domain's top side joins the corner it would
/// cut off, and a corner a disc cuts off, 12 cm deep and wholly below the last line, is a
/// hole of its own.
#[test]
fn holes_are_the_uncovered_ground_s_pieces_however_thin_what_joins_them() {
    let scn = scenario(10, 10, 10.0, "sensing_range_m = 9.0\n", 0);
    for (pts, holes) in [
        (
            vec![
                (7.177514099545446, 38.57971030988813),
                (38.963603665391446, 30.41182187261774),
                (26.49304657510071, 98.8022754555764),
                (42.869965824302305, 12.761009898428577),
            ],
            1,
        ),
        (
            vec![
                (59.225772036338874, 0.3656253999381409),
                (3.0301702624801474, 9.05344338646138),
            ],
            1,
        ),
        (
            vec![
                (19.89070340501995, 78.21518967266971),
                (21.189050404028787, 81.2722776088469),
                (92.60479781475539, 94.67305425124037),
                (11.157359604540872, 28.325306593643027),
                (65.75108311478076, 15.26092002957149),
            ],
            2,
        ),
    ] {
        let c = coverage(&scn, &pts);
        assert_eq!(c.holes, holes, "{pts:?}");
        let uncovered = c.uncovered_per_cell_m2 * 100.0;
        if holes == 1 {
            // All the uncovered ground in the one hole, within the scan's bound.
            assert!(
                (c.largest_hole_m2 - uncovered).abs() < 1e-3 * 1e4,
                "{pts:?}"
            );
        }
    }
}
