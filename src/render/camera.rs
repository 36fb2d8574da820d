//! An orbit camera around a target point.
//!
//! Directions come from the scene's [`ViewFrame`] (up and anterior; +Y and
//! +X by default, the subject's right is anterior x up). Yaw turns the eye
//! about up starting in front of the subject (eye on anterior), pitch lifts
//! it above the horizontal; presets are relative to that frame, so a Z-up
//! model stands upright like a Y-up one.

use std::f32::consts::FRAC_PI_2;

use glam::{Mat4, Vec3};

use crate::scene::{Bounds, ViewFrame};

/// Named viewpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CameraPreset {
    /// Facing the subject, slightly from above.
    Front,
    /// From the subject's right side (anterior to the image's right).
    Side,
    /// From behind.
    Back,
    /// From above, anterior towards the top of the image.
    Top,
}

impl CameraPreset {
    /// Every preset, for menus and tests.
    pub const ALL: [CameraPreset; 4] = [
        CameraPreset::Front,
        CameraPreset::Side,
        CameraPreset::Back,
        CameraPreset::Top,
    ];

    /// Yaw and pitch of this viewpoint [rad].
    pub fn yaw_pitch_rad(self) -> (f32, f32) {
        let elevation = 12f32.to_radians();
        match self {
            CameraPreset::Front => (0.0, elevation),
            CameraPreset::Side => (FRAC_PI_2, elevation),
            CameraPreset::Back => (std::f32::consts::PI, elevation),
            CameraPreset::Top => (std::f32::consts::PI, FRAC_PI_2),
        }
    }

    /// Lower-case name, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            CameraPreset::Front => "front",
            CameraPreset::Side => "side",
            CameraPreset::Back => "back",
            CameraPreset::Top => "top",
        }
    }
}

impl std::str::FromStr for CameraPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        CameraPreset::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("unknown camera '{s}' (expected front, side, back or top)"))
    }
}

/// Orbit camera: an eye on a sphere around `target`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// Point looked at [m].
    pub target: Vec3,
    /// Eye distance from the target [m].
    pub distance_m: f32,
    /// Rotation of the eye about up, 0 = in front (on anterior) [rad].
    pub yaw_rad: f32,
    /// Elevation of the eye, clamped to +-90 degrees [rad].
    pub pitch_rad: f32,
    /// Vertical field of view [rad].
    pub fov_y_rad: f32,
    /// Up and front of the world the camera looks at.
    pub frame: ViewFrame,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            target: Vec3::new(0.0, 1.0, 0.0),
            distance_m: 2.5,
            yaw_rad: 0.0,
            pitch_rad: 12f32.to_radians(),
            fov_y_rad: 30f32.to_radians(),
            frame: ViewFrame::default(),
        }
    }
}

impl OrbitCamera {
    /// A camera at `preset` that frames `bounds` in a view of `aspect`
    /// (width / height).
    pub fn from_preset(preset: CameraPreset, bounds: &Bounds, aspect: f32) -> Self {
        Self::from_preset_in(preset, bounds, aspect, ViewFrame::default())
    }

    /// As [`OrbitCamera::from_preset`] in a world whose up and front are
    /// `frame` (a scene's [`crate::scene::Scene::frame`]).
    pub fn from_preset_in(
        preset: CameraPreset,
        bounds: &Bounds,
        aspect: f32,
        frame: ViewFrame,
    ) -> Self {
        let mut cam = Self {
            frame,
            ..Self::default()
        };
        cam.set_preset(preset);
        cam.fit(bounds, aspect);
        cam
    }

    /// Turns the eye to a preset viewpoint, keeping target and distance.
    pub fn set_preset(&mut self, preset: CameraPreset) {
        let (yaw, pitch) = preset.yaw_pitch_rad();
        self.yaw_rad = yaw;
        self.pitch_rad = pitch;
    }

    /// Aims at the centre of `bounds` from a distance at which the sphere
    /// around them fills the narrower field of view with a small margin.
    /// Empty bounds leave the camera as it is.
    pub fn fit(&mut self, bounds: &Bounds, aspect: f32) {
        let radius = bounds.radius();
        if bounds.is_empty() || !(radius.is_finite() && radius > 0.0) {
            return;
        }
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        let tan_v = (0.5 * self.fov_y_rad).tan();
        let tan_h = tan_v * aspect;
        self.target = bounds.center();
        // The eye sits at target - forward * d; a corner c (relative to the
        // target) is at depth d + c.f and must satisfy |c.r| <= depth * tan_h
        // and |c.u| <= depth * tan_v. Take the smallest d that fits all eight
        // corners with a margin, but keep the eye outside the bounding sphere.
        let (r, u, f) = self.basis();
        let margin = 1.08;
        let mut d: f32 = 1.1 * radius;
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 {
                    bounds.min.x
                } else {
                    bounds.max.x
                },
                if i & 2 == 0 {
                    bounds.min.y
                } else {
                    bounds.max.y
                },
                if i & 4 == 0 {
                    bounds.min.z
                } else {
                    bounds.max.z
                },
            ) - self.target;
            let depth_offset = corner.dot(f);
            d = d.max(margin * corner.dot(r).abs() / tan_h - depth_offset);
            d = d.max(margin * corner.dot(u).abs() / tan_v - depth_offset);
        }
        self.distance_m = d;
    }

    /// Turns the eye by the given angles [rad]; pitch stays within +-90 deg.
    pub fn orbit(&mut self, d_yaw_rad: f32, d_pitch_rad: f32) {
        self.yaw_rad = (self.yaw_rad + d_yaw_rad).rem_euclid(std::f32::consts::TAU);
        self.pitch_rad = (self.pitch_rad + d_pitch_rad).clamp(-FRAC_PI_2, FRAC_PI_2);
    }

    /// Moves the eye towards (factor < 1) or away from the target.
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance_m = (self.distance_m * factor).clamp(1e-3, 1e4);
        }
    }

    /// Shifts the target within the image plane, by fractions of the
    /// distance (right and up as seen on screen).
    pub fn pan(&mut self, right: f32, up: f32) {
        let (r, u, _) = self.basis();
        self.target += (r * right + u * up) * self.distance_m;
    }

    /// Unit vector from the target to the eye.
    pub fn eye_direction(&self) -> Vec3 {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        let f = &self.frame;
        f.anterior * (cp * cy) + f.up * sp + f.right() * (cp * sy)
    }

    /// Eye position [m].
    pub fn eye(&self) -> Vec3 {
        self.target + self.eye_direction() * self.distance_m
    }

    /// Screen right, screen up and forward (eye to target) in world
    /// coordinates. Right depends on yaw only, so straight top and bottom
    /// views stay well defined.
    pub fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let right = self.frame.anterior * sy - self.frame.right() * cy;
        let forward = -self.eye_direction();
        let up = right.cross(forward).normalize_or(self.frame.up);
        (right, up, forward)
    }

    /// World to view transform.
    pub fn view(&self) -> Mat4 {
        let (_, up, forward) = self.basis();
        Mat4::look_to_rh(self.eye(), forward, up)
    }

    /// Perspective projection for `aspect` (width / height) with depth
    /// 0..1, near and far planes set from the distance.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        let near = (0.02 * self.distance_m).max(1e-3);
        let far = 20.0 * self.distance_m + 10.0;
        Mat4::perspective_rh(self.fov_y_rad, aspect, near, far)
    }

    /// World to clip transform.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ndc(cam: &OrbitCamera, p: Vec3) -> Vec3 {
        cam.view_proj(1.0).project_point3(p)
    }

    /// In the front view the subject's right (+Z) appears on the image's
    /// left and up stays up; in the side view anterior (+X) is on the right.
    #[test]
    fn presets_put_anatomical_directions_where_expected() {
        let b = Bounds {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let front = OrbitCamera::from_preset(CameraPreset::Front, &b, 1.0);
        assert!(ndc(&front, Vec3::Z * 0.5).x < -0.05);
        assert!(ndc(&front, Vec3::Y * 0.5).y > 0.05);
        let side = OrbitCamera::from_preset(CameraPreset::Side, &b, 1.0);
        assert!(ndc(&side, Vec3::X * 0.5).x > 0.05);
        let back = OrbitCamera::from_preset(CameraPreset::Back, &b, 1.0);
        assert!(ndc(&back, Vec3::Z * 0.5).x > 0.05);
        let top = OrbitCamera::from_preset(CameraPreset::Top, &b, 1.0);
        assert!(ndc(&top, Vec3::X * 0.5).y > 0.05, "anterior up in top view");
        assert!(
            ndc(&top, Vec3::Z * 0.5).x > 0.05,
            "right on the right in top view"
        );
    }

    /// After fitting, every corner of the bounds projects inside the image
    /// for wide and tall aspects, and the box is not tiny (it spans at least
    /// half of the narrower image side).
    #[test]
    fn fit_keeps_bounds_inside_the_image() {
        let b = Bounds {
            min: Vec3::new(-0.2, 0.8, -0.1),
            max: Vec3::new(0.3, 1.6, 0.25),
        };
        for preset in CameraPreset::ALL {
            for aspect in [0.5f32, 1.0, 16.0 / 9.0] {
                let cam = OrbitCamera::from_preset(preset, &b, aspect);
                let vp = cam.view_proj(aspect);
                let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
                for i in 0..8 {
                    let c = Vec3::new(
                        if i & 1 == 0 { b.min.x } else { b.max.x },
                        if i & 2 == 0 { b.min.y } else { b.max.y },
                        if i & 4 == 0 { b.min.z } else { b.max.z },
                    );
                    let p = vp.project_point3(c);
                    assert!(
                        p.x.abs() < 1.0 && p.y.abs() < 1.0,
                        "{preset:?} {aspect}: {p}"
                    );
                    assert!(p.z > 0.0 && p.z < 1.0, "{preset:?} {aspect}: depth {p}");
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
                let span = (hi.x - lo.x).max(hi.y - lo.y);
                assert!(span > 0.5, "{preset:?} {aspect}: span {span}");
            }
        }
    }

    /// In a Z-up world facing -Y (MyoSuite's), the presets put up, right
    /// and anterior where they are in the default frame.
    #[test]
    fn presets_follow_the_frame() {
        let b = Bounds {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let frame = ViewFrame::new(Vec3::Z, -Vec3::Y);
        let right = frame.right();
        assert!((right - -Vec3::X).length() < 1e-6, "{right}");
        let cam = |p| OrbitCamera::from_preset_in(p, &b, 1.0, frame);
        let front = cam(CameraPreset::Front);
        assert!(ndc(&front, Vec3::Z * 0.5).y > 0.05, "up stays up");
        assert!(ndc(&front, right * 0.5).x < -0.05, "right on the left");
        let side = cam(CameraPreset::Side);
        assert!(ndc(&side, -Vec3::Y * 0.5).x > 0.05, "anterior on the right");
        assert!(ndc(&side, Vec3::Z * 0.5).y > 0.05);
        let back = cam(CameraPreset::Back);
        assert!(ndc(&back, right * 0.5).x > 0.05);
        let top = cam(CameraPreset::Top);
        assert!(
            ndc(&top, -Vec3::Y * 0.5).y > 0.05,
            "anterior up in top view"
        );
    }

    /// Pitch is clamped at the poles and the basis stays orthonormal there.
    #[test]
    fn orbit_clamps_pitch_and_keeps_basis_orthonormal() {
        let mut cam = OrbitCamera::default();
        cam.orbit(0.3, 10.0);
        assert!((cam.pitch_rad - FRAC_PI_2).abs() < 1e-6);
        let (r, u, f) = cam.basis();
        assert!(r.dot(u).abs() < 1e-5 && r.dot(f).abs() < 1e-5 && u.dot(f).abs() < 1e-5);
        assert!((u.length() - 1.0).abs() < 1e-5);
    }

    /// Preset names parse case-insensitively and unknown names are errors.
    #[test]
    fn preset_names_parse() {
        assert_eq!("SIDE".parse::<CameraPreset>(), Ok(CameraPreset::Side));
        assert!("diagonal".parse::<CameraPreset>().is_err());
    }
}
