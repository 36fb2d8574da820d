//! Layer `scene`: what to draw, as plain data.
//!
//! A [`Scene`] holds triangle meshes and their placements, muscle polylines
//! with a colour value, force arrows, a ground grid and a colour legend. It
//! knows nothing about the GPU: the `render` layer draws whatever scene it is
//! given, so the same scene can go to a window, a PNG or a test.
//!
//! Frames and units: world coordinates are metres, in the model's own world:
//! a scene's [`ViewFrame`] says which way is up and which way the subject
//! faces (+Y up and +X anterior unless the model says otherwise, e.g. +Z up
//! for an imported MuJoCo model); the subject's right is anterior x up. Colours are sRGB with
//! straight alpha, each channel in 0..1.

pub mod build;
pub mod builtin_meshes;
pub mod colormap;
pub mod demo;
pub mod from_sim;
pub mod legend;
pub mod mesh;
pub mod mesh_file;
pub mod shapes;
pub mod vtp;

pub use build::{build, BoneStyle, BuildOptions, SceneError};
pub use colormap::{ColorMode, Colormap, LegendSpec};
pub use from_sim::{build_from_record, record_values, recorded_loads};
pub use legend::LegendTick;
pub use mesh::Mesh;

use glam::{Mat4, Vec3};

/// Which way is up and which way the subject faces, in world coordinates:
/// cameras, grid and lights are placed in this frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewFrame {
    /// Up (unit vector).
    pub up: Vec3,
    /// The direction the subject faces (unit vector at right angles to up).
    pub anterior: Vec3,
}

impl Default for ViewFrame {
    fn default() -> Self {
        Self {
            up: Vec3::Y,
            anterior: Vec3::X,
        }
    }
}

impl ViewFrame {
    /// A frame from any up and front directions: both made unit vectors and
    /// the front made perpendicular to up; degenerate input falls back to
    /// the default frame (or, for the front alone, a world axis).
    pub fn new(up: Vec3, anterior: Vec3) -> Self {
        let Some(up) = up.try_normalize() else {
            return Self::default();
        };
        let flat = |v: Vec3| (v - v.dot(up) * up).try_normalize();
        let anterior = flat(anterior)
            .or_else(|| flat(Vec3::X))
            .or_else(|| flat(Vec3::Y))
            .unwrap_or(Vec3::X);
        Self { up, anterior }
    }

    /// The subject's right: anterior x up.
    pub fn right(&self) -> Vec3 {
        self.anterior.cross(self.up)
    }
}

/// One placement of a mesh in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshInstance {
    /// Index into [`Scene::meshes`].
    pub mesh: usize,
    /// Transform from the mesh's own frame to world, in metres.
    pub world_from_mesh: Mat4,
    /// sRGB colour with straight alpha.
    pub color: [f32; 4],
}

/// A muscle drawn as a tube along its path.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleDraw {
    /// Muscle name from the model, for labels and picking.
    pub name: String,
    /// Origin, via points and insertion in world coordinates [m].
    pub points_world: Vec<Vec3>,
    /// Tube radius [m].
    pub radius_m: f32,
    /// The value the colour shows: activity (1 = full strength used) or
    /// F_cem/F_max, depending on the scene's [`ColorMode`].
    pub value: f32,
    /// sRGB colour with straight alpha, already mapped from `value`.
    pub color: [f32; 4],
    /// Drawn with a bright rim, e.g. for the muscle under the cursor.
    pub highlighted: bool,
}

/// A force (or any vector) drawn as an arrow.
#[derive(Debug, Clone, PartialEq)]
pub struct Arrow {
    /// Where the arrow starts (the point of application) [m].
    pub origin: Vec3,
    /// Arrow from tail to tip in world coordinates [m]; forces are scaled to
    /// metres by the scene builder.
    pub vector_world: Vec3,
    /// sRGB colour with straight alpha.
    pub color: [f32; 4],
}

/// A square ground grid in the horizontal plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Centre of the grid; the grid lies in the plane through it at right
    /// angles to `frame.up` [m].
    pub center: Vec3,
    /// Up (the grid's normal) and the direction of one family of lines
    /// (anterior); the other runs along the subject's right.
    pub frame: ViewFrame,
    /// Edge length of the square [m].
    pub size_m: f32,
    /// Distance between neighbouring lines [m].
    pub spacing_m: f32,
    /// Every n-th line is drawn stronger (0 = none).
    pub major_every: u32,
    /// sRGB colour with straight alpha of the minor lines.
    pub color: [f32; 4],
}

impl Default for Grid {
    fn default() -> Self {
        Self {
            center: Vec3::ZERO,
            frame: ViewFrame::default(),
            size_m: 2.0,
            spacing_m: 0.1,
            major_every: 5,
            color: [0.35, 0.38, 0.42, 0.35],
        }
    }
}

/// The colour bar that explains muscle colours.
#[derive(Debug, Clone, PartialEq)]
pub struct Legend {
    /// Heading above the bar, e.g. "Activity".
    pub title: String,
    /// Value at the bottom of the bar.
    pub min: f32,
    /// Value at the top of the bar.
    pub max: f32,
    /// Map used between `min` and `max`.
    pub colormap: Colormap,
    /// Colour of values above `max` (overload), shown as a swatch above the
    /// bar; `None` when values above `max` cannot occur.
    pub overload_color: Option<[f32; 4]>,
}

impl Legend {
    /// The legend that explains colours of the given mode.
    pub fn for_mode(mode: ColorMode) -> Self {
        let spec = mode.legend_spec();
        Self {
            title: spec.title.to_string(),
            min: spec.min,
            max: spec.max,
            colormap: spec.colormap,
            overload_color: spec.overload_color,
        }
    }
}

/// Axis-aligned box in world coordinates [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Corner with the smallest coordinates.
    pub min: Vec3,
    /// Corner with the largest coordinates.
    pub max: Vec3,
}

impl Bounds {
    /// A box that contains nothing; growing it by a point gives that point.
    pub const EMPTY: Bounds = Bounds {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// The eight corners of the box.
    pub fn corners(&self) -> [Vec3; 8] {
        std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
    }

    /// True when no point was added.
    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    /// Grows the box to contain `p`; non-finite points are ignored.
    pub fn include(&mut self, p: Vec3) {
        if p.is_finite() {
            self.min = self.min.min(p);
            self.max = self.max.max(p);
        }
    }

    /// Grows the box to contain a sphere.
    pub fn include_sphere(&mut self, c: Vec3, radius: f32) {
        self.include(c - Vec3::splat(radius));
        self.include(c + Vec3::splat(radius));
    }

    /// Centre of the box (origin when empty).
    pub fn center(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            0.5 * (self.min + self.max)
        }
    }

    /// Radius of the sphere around the box (0 when empty).
    pub fn radius(&self) -> f32 {
        if self.is_empty() {
            0.0
        } else {
            0.5 * (self.max - self.min).length()
        }
    }
}

/// Everything one frame shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Triangle meshes in their own frames, referenced by instances.
    pub meshes: Vec<Mesh>,
    /// Placed, coloured meshes (bones, markers).
    pub instances: Vec<MeshInstance>,
    /// Muscle tubes.
    pub muscles: Vec<MuscleDraw>,
    /// Force arrows.
    pub arrows: Vec<Arrow>,
    /// Ground grid, if any.
    pub grid: Option<Grid>,
    /// Colour legend, if any.
    pub legend: Option<Legend>,
    /// Box around the bones, muscles and arrows (not the grid), for fitting
    /// the camera. Kept up to date by [`Scene::update_bounds`].
    pub bounds: Bounds,
    /// Up and front of the model's world (cameras, grid, lights).
    pub frame: ViewFrame,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            meshes: Vec::new(),
            instances: Vec::new(),
            muscles: Vec::new(),
            arrows: Vec::new(),
            grid: None,
            legend: None,
            bounds: Bounds::EMPTY,
            frame: ViewFrame::default(),
        }
    }
}

impl Scene {
    /// Adds a mesh and returns its index for [`MeshInstance::mesh`].
    pub fn add_mesh(&mut self, mesh: Mesh) -> usize {
        self.meshes.push(mesh);
        self.meshes.len() - 1
    }

    /// Recomputes [`Scene::bounds`] from instances, muscles and arrows.
    pub fn update_bounds(&mut self) {
        self.bounds = self.compute_bounds();
    }

    /// Box around instances (their mesh vertices), muscles and arrows.
    pub fn compute_bounds(&self) -> Bounds {
        let mut b = Bounds::EMPTY;
        for inst in &self.instances {
            if let Some(mesh) = self.meshes.get(inst.mesh) {
                let local = mesh.bounds();
                if local.is_empty() {
                    continue;
                }
                for i in 0..8 {
                    let corner = Vec3::new(
                        if i & 1 == 0 { local.min.x } else { local.max.x },
                        if i & 2 == 0 { local.min.y } else { local.max.y },
                        if i & 4 == 0 { local.min.z } else { local.max.z },
                    );
                    b.include(inst.world_from_mesh.transform_point3(corner));
                }
            }
        }
        for m in &self.muscles {
            for &p in &m.points_world {
                b.include_sphere(p, m.radius_m);
            }
        }
        for a in &self.arrows {
            b.include(a.origin);
            b.include(a.origin + a.vector_world);
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bounds of a scene contain every muscle point grown by its radius and
    /// the transformed mesh corners.
    #[test]
    fn bounds_contain_transformed_meshes_and_muscle_tubes() {
        let mut scene = Scene::default();
        let cube = shapes::box_mesh(Vec3::splat(0.5));
        let id = scene.add_mesh(cube);
        scene.instances.push(MeshInstance {
            mesh: id,
            world_from_mesh: Mat4::from_translation(Vec3::new(2.0, 0.0, 0.0)),
            color: [1.0; 4],
        });
        scene.muscles.push(MuscleDraw {
            name: "m".into(),
            points_world: vec![Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.0, 3.0, 0.0)],
            radius_m: 0.1,
            value: 0.5,
            color: [1.0; 4],
            highlighted: false,
        });
        scene.update_bounds();
        let b = scene.bounds;
        assert!((b.max.x - 2.5).abs() < 1e-6, "{b:?}");
        assert!((b.min.y - -1.1).abs() < 1e-6, "{b:?}");
        assert!((b.max.y - 3.1).abs() < 1e-6, "{b:?}");
        assert!((b.min.x - -0.1).abs() < 1e-6, "{b:?}");
    }

    /// An empty scene has empty bounds with a zero radius, so camera fitting
    /// can fall back to a default view.
    #[test]
    fn empty_scene_has_empty_bounds() {
        let scene = Scene::default();
        let b = scene.compute_bounds();
        assert!(b.is_empty());
        assert_eq!(b.radius(), 0.0);
        assert_eq!(b.center(), Vec3::ZERO);
    }
}
