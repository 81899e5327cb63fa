//! Cameras, checked against the formulas by hand.

use glam::{Vec2, Vec3};
use sillywalk::camera::{Cone, PinholeCamera, ScaledOrthographic};

fn cam() -> PinholeCamera {
    // At z = −4 looking toward +z: camera x is world −x, camera y is world −y.
    PinholeCamera::look_at(Vec3::new(0.0, 0.0, -4.0), Vec3::ZERO, 800.0, 640, 480)
}

#[test]
fn points_project_by_the_pinhole_formula() {
    let c = cam();
    assert!((c.project(Vec3::ZERO).unwrap() - Vec2::new(320.0, 240.0)).length() < 1e-4);
    // World (−0.5, 0.25, 1): camera (0.5, −0.25, 5): u = 320 + 800·0.1, v = 240 − 800·0.05.
    let p = c.project(Vec3::new(-0.5, 0.25, 1.0)).unwrap();
    assert!((p - Vec2::new(400.0, 200.0)).length() < 1e-3, "{p}");
    assert!(c.project(Vec3::new(0.0, 0.0, -5.0)).is_none(), "behind the camera");
}

#[test]
fn a_cylinder_across_the_view_has_its_true_outline() {
    // A cylinder of radius r along world x through the optical axis, at
    // distance D: the outline lines are the tangents from the centre to its
    // circle cross-section, at v = cy ± f·r/√(D² − r²), not the axis offset
    // f·r/D a flat drawing would give.
    let c = cam();
    let (r, d) = (1.0f32, 4.0f32);
    let cone = Cone { a: Vec3::new(-0.3, 0.0, 0.0), b: Vec3::new(0.3, 0.0, 0.0), ra: r, rb: r };
    let lines = c.project_cone(&cone).unwrap();
    let want = 800.0 * r / (d * d - r * r).sqrt();
    let mut offs: Vec<f32> = lines
        .iter()
        .map(|(p, q)| {
            assert!((p.y - q.y).abs() < 1e-3, "the outline is horizontal");
            p.y - 240.0
        })
        .collect();
    offs.sort_by(f32::total_cmp);
    assert!((offs[0] + want).abs() < 1e-2 && (offs[1] - want).abs() < 1e-2, "{offs:?} vs ±{want}");
    assert!((want - 800.0 * r / d).abs() > 5.0, "the test tells the true outline from the naive one");
}

#[test]
fn a_cone_seen_end_on_has_no_outline_lines() {
    let c = cam();
    let cone = Cone { a: Vec3::new(0.0, 0.0, 0.0), b: Vec3::new(0.0, 0.0, 0.5), ra: 0.1, rb: 0.08 };
    assert!(c.project_cone(&cone).is_none());
}

#[test]
fn scaled_orthographic_is_lao_eq_1() {
    let cam = ScaledOrthographic::new(100.0);
    assert_eq!(cam.project(Vec3::new(0.5, -0.25, 7.0)), Vec2::new(50.0, -25.0));
    // A tapered cone along x under parallel projection along z: the outline
    // lines sit at ±r along y at each end (the taper tilts the tangent only
    // out of the image plane), so their images are at ±s·r.
    let cone = Cone { a: Vec3::new(0.0, 0.0, 0.0), b: Vec3::new(1.0, 0.0, 0.0), ra: 0.2, rb: 0.1 };
    let lines = cam.project_cone(&cone).unwrap();
    let mut a: Vec<f32> = lines.iter().map(|l| l.0.y).collect();
    let mut b: Vec<f32> = lines.iter().map(|l| l.1.y).collect();
    a.sort_by(f32::total_cmp);
    b.sort_by(f32::total_cmp);
    assert!((a[0] + 20.0).abs() < 1e-3 && (a[1] - 20.0).abs() < 1e-3, "{a:?}");
    assert!((b[0] + 10.0).abs() < 1e-3 && (b[1] - 10.0).abs() < 1e-3, "{b:?}");
}
