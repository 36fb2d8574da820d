//! Which muscle is under the cursor: every muscle polyline is projected with
//! the camera's world-to-clip transform into the viewport's pixels and the
//! nearest segment within a few pixels wins.
//!
//! Pure geometry on the [`Scene`]'s polylines, so it is tested without a GPU
//! and always agrees with what the renderer draws from the same scene and
//! camera (the app draws the viewport without the renderer's legend strip, so
//! the renderer's projection is exactly `camera.view_proj(width / height)`).

use glam::{Mat4, Vec2, Vec3, Vec4};

use crate::scene::Scene;

/// Default pick radius around a muscle's centre line, in pixels.
pub const PICK_RADIUS_PX: f32 = 6.0;

/// The muscle nearest to a point of the viewport.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pick {
    /// Index into [`Scene::muscles`] (the model's muscle order).
    pub muscle: usize,
    /// Distance from the cursor to the projected centre line minus the
    /// projected tube radius (0 inside the tube), in pixels.
    pub distance_px: f32,
    /// Depth of the nearest point in normalised device coordinates (0 near,
    /// 1 far), to prefer the front muscle among overlapping ones.
    pub depth: f32,
}

/// A projected point: pixel position (origin top left, y down) and depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenPoint {
    /// Pixel position in the viewport.
    pub px: Vec2,
    /// Depth 0..1 in normalised device coordinates.
    pub depth: f32,
}

/// Projects a world point to viewport pixels; `None` behind the eye or
/// outside the near/far range.
pub fn project(clip_from_world: &Mat4, p: Vec3, size_px: Vec2) -> Option<ScreenPoint> {
    let c: Vec4 = *clip_from_world * p.extend(1.0);
    if !(c.w.is_finite() && c.w > 1e-6) {
        return None;
    }
    let ndc = c.truncate() / c.w;
    if !(0.0..=1.0).contains(&ndc.z) {
        return None;
    }
    Some(ScreenPoint {
        px: Vec2::new(
            (ndc.x + 1.0) * 0.5 * size_px.x,
            (1.0 - ndc.y) * 0.5 * size_px.y,
        ),
        depth: ndc.z,
    })
}

/// Distance from `p` to the segment `a`-`b` and the parameter (0 at `a`, 1
/// at `b`) of the nearest point.
pub fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> (f32, f32) {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((a + ab * t - p).length(), t)
}

/// The muscle whose projected tube passes within `radius_px` of `cursor_px`
/// (viewport pixels, origin top left). Among candidates the nearest wins;
/// ties within a pixel go to the one in front.
pub fn pick_muscle(
    scene: &Scene,
    clip_from_world: &Mat4,
    size_px: Vec2,
    cursor_px: Vec2,
    radius_px: f32,
) -> Option<Pick> {
    let mut best: Option<Pick> = None;
    for (i, m) in scene.muscles.iter().enumerate() {
        let projected: Vec<Option<(ScreenPoint, f32)>> = m
            .points_world
            .iter()
            .map(|&p| {
                let s = project(clip_from_world, p, size_px)?;
                // The tube's on-screen half width: project a point one radius
                // away along the camera-independent x axis; good enough for
                // a pick tolerance.
                let r = project(clip_from_world, p + Vec3::X * m.radius_m, size_px)
                    .map_or(0.0, |q| (q.px - s.px).length());
                Some((s, r))
            })
            .collect();
        for pair in projected.windows(2) {
            let (Some((a, ra)), Some((b, rb))) = (pair[0], pair[1]) else {
                continue;
            };
            let (d, t) = distance_to_segment(cursor_px, a.px, b.px);
            let tube = ra + (rb - ra) * t;
            let distance_px = (d - tube).max(0.0);
            if distance_px > radius_px {
                continue;
            }
            let depth = a.depth + (b.depth - a.depth) * t;
            let better = match best {
                None => true,
                Some(prev) => {
                    distance_px < prev.distance_px - 1.0
                        || (distance_px <= prev.distance_px + 1.0 && depth < prev.depth)
                }
            };
            if better {
                best = Some(Pick {
                    muscle: i,
                    distance_px,
                    depth,
                });
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::OrbitCamera;
    use crate::scene::MuscleDraw;

    fn muscle(name: &str, points: &[Vec3]) -> MuscleDraw {
        MuscleDraw {
            name: name.into(),
            points_world: points.to_vec(),
            radius_m: 0.0,
            value: 0.0,
            color: [1.0; 4],
            highlighted: false,
        }
    }

    /// The point at the camera's target projects to the centre of the
    /// viewport, and a point above it to a smaller pixel row (y grows down).
    #[test]
    fn target_projects_to_the_viewport_centre() {
        let cam = OrbitCamera::default();
        let size = Vec2::new(400.0, 300.0);
        let vp = cam.view_proj(size.x / size.y);
        let c = project(&vp, cam.target, size).expect("in front");
        assert!((c.px - size * 0.5).length() < 1e-3, "{:?}", c.px);
        let up = project(&vp, cam.target + Vec3::Y * 0.1, size).expect("in front");
        assert!(up.px.y < c.px.y);
        let behind = cam.eye() + (cam.eye() - cam.target);
        assert!(project(&vp, behind, size).is_none());
    }

    /// Distance to a segment: perpendicular inside it, to the end point
    /// beyond it, exact for a degenerate segment (3-4-5 triangles).
    #[test]
    fn distance_to_segment_is_euclidean() {
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0));
        let (d, t) = distance_to_segment(Vec2::new(4.0, 3.0), a, b);
        assert!((d - 3.0).abs() < 1e-6 && (t - 0.4).abs() < 1e-6);
        let (d, t) = distance_to_segment(Vec2::new(13.0, 4.0), a, b);
        assert!((d - 5.0).abs() < 1e-6 && t == 1.0);
        let (d, _) = distance_to_segment(Vec2::new(3.0, 4.0), a, a);
        assert!((d - 5.0).abs() < 1e-6);
    }

    /// Of two muscles, the one whose projected line passes under the cursor
    /// is picked; a cursor far from both picks nothing; the pick follows the
    /// cursor to the other muscle.
    #[test]
    fn the_muscle_under_the_cursor_is_picked() {
        let cam = OrbitCamera::default();
        let size = Vec2::new(640.0, 480.0);
        let vp = cam.view_proj(size.x / size.y);
        let t = cam.target;
        let mut scene = Scene::default();
        // Two vertical lines in the image plane (front view: +Z is the
        // image's left), 0.2 m apart.
        scene.muscles.push(muscle(
            "left",
            &[t + Vec3::new(0.0, -0.2, 0.1), t + Vec3::new(0.0, 0.2, 0.1)],
        ));
        scene.muscles.push(muscle(
            "right",
            &[
                t + Vec3::new(0.0, -0.2, -0.1),
                t + Vec3::new(0.0, 0.0, -0.1),
                t + Vec3::new(0.0, 0.2, -0.1),
            ],
        ));
        for (k, name) in [(0usize, "left"), (1, "right")] {
            let z = if k == 0 { 0.1 } else { -0.1 };
            let on = project(&vp, t + Vec3::new(0.0, 0.05, z), size).expect("visible");
            let pick = pick_muscle(&scene, &vp, size, on.px + Vec2::new(2.0, 0.0), 6.0)
                .unwrap_or_else(|| panic!("nothing picked near {name}"));
            assert_eq!(scene.muscles[pick.muscle].name, name);
            assert!((pick.distance_px - 2.0).abs() < 0.05, "{pick:?}");
        }
        let centre = project(&vp, t, size).expect("visible").px;
        assert!(pick_muscle(&scene, &vp, size, centre, 6.0).is_none());
    }

    /// Where two muscles cross on screen, the one nearer the eye wins.
    #[test]
    fn overlapping_muscles_pick_the_front_one() {
        let cam = OrbitCamera::default();
        let size = Vec2::new(640.0, 480.0);
        let vp = cam.view_proj(size.x / size.y);
        let t = cam.target;
        let mut scene = Scene::default();
        // Same screen line, the second 0.3 m nearer the eye (eye on +X).
        scene.muscles.push(muscle(
            "back",
            &[
                t + Vec3::new(-0.3, -0.2, 0.0),
                t + Vec3::new(-0.3, 0.2, 0.0),
            ],
        ));
        scene.muscles.push(muscle(
            "front",
            &[t + Vec3::new(0.3, -0.2, 0.0), t + Vec3::new(0.3, 0.2, 0.0)],
        ));
        let centre = project(&vp, t, size).expect("visible").px;
        let pick = pick_muscle(&scene, &vp, size, centre, 6.0).expect("picked");
        assert_eq!(scene.muscles[pick.muscle].name, "front");
    }
}
