//! Layer `render`: draws a [`crate::scene::Scene`] with wgpu.
//!
//! - [`GpuContext`] finds an adapter (any backend, hardware first, then a
//!   software fallback) and logs which one it got.
//! - [`Renderer`] owns pipelines and GPU buffers and draws a scene into any
//!   texture view, so a window and a PNG share all drawing code: a
//!   background gradient, instanced lit meshes (bones, muscle tubes as
//!   cylinder segments with spheres at the path points, arrows), the ground
//!   grid and the colour legend, with depth testing and 4x multisampling
//!   where the adapter allows it.
//! - [`OrbitCamera`] with [`CameraPreset`]s front, side, back and top.
//! - [`OffscreenRenderer`] / [`render_to_png`] read frames back as images
//!   and write PNG files atomically.

pub mod camera;
pub mod cohort_chart;
pub mod draw_list;
pub mod gpu;
pub mod legend;
pub mod offscreen;
mod pipelines;
pub mod renderer;
pub mod text;
mod uniforms;

pub use camera::{CameraPreset, OrbitCamera};
pub use gpu::{AdapterSummary, GpuContext};
pub use offscreen::{
    read_texture, render_to_png, write_png_atomic, OffscreenRenderer, OFFSCREEN_FORMAT,
};
pub use pipelines::SHADERS;
pub use renderer::Renderer;

use std::path::PathBuf;

use crate::scene::MeshError;

/// Errors of the render layer.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// `WGPU_BACKEND` names no backend wgpu knows.
    #[error(
        "WGPU_BACKEND='{given}' names no graphics backend: use vulkan, metal, dx12 or gl (several separated by commas), or unset it to try them all"
    )]
    UnknownBackend {
        /// The variable's value.
        given: String,
    },
    /// No adapter on any backend.
    #[error(
        "no graphics adapter found (backends {backends}; tried: {tried}); on a machine without \
         a GPU install Mesa's software drivers, e.g. the Debian package mesa-vulkan-drivers"
    )]
    NoAdapter {
        /// Backends that were searched.
        backends: String,
        /// What each attempt answered.
        tried: String,
    },
    /// The adapter refused a device.
    #[error("could not open a graphics device: {0}")]
    Device(String),
    /// The GPU reported a validation or internal error.
    #[error("graphics error: {0}")]
    Gpu(String),
    /// Reading a frame back failed.
    #[error("reading the frame back failed: {0}")]
    Readback(String),
    /// A picture of the 3D view was asked for while the view shows none.
    #[error("the 3D view is not shown (nothing recorded yet, or the window is too small)")]
    ViewportHidden,
    /// The frame size is zero or beyond the adapter's texture limit.
    #[error("frame size {width}x{height} is not possible (each side 1..={max} pixels)")]
    Size {
        /// Requested width \[px\].
        width: u32,
        /// Requested height \[px\].
        height: u32,
        /// Largest side the adapter allows \[px\].
        max: u32,
    },
    /// A scene mesh breaks the mesh invariants.
    #[error("scene mesh {index}: {source}")]
    Mesh {
        /// Index in `Scene::meshes`.
        index: usize,
        /// What is wrong.
        source: MeshError,
    },
    /// Encoding the PNG failed.
    #[error("writing PNG {path}")]
    Png {
        /// Destination file.
        path: PathBuf,
        /// Encoder error.
        source: image::ImageError,
    },
    /// File system error while writing.
    #[error("writing {path}")]
    Io {
        /// Destination file.
        path: PathBuf,
        /// I/O error.
        source: std::io::Error,
    },
}

/// How surfaces are shaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Lighting {
    /// Hemisphere ambient plus key and fill lights and a soft highlight.
    #[default]
    Lit,
    /// Flat colours exactly as given (for picking buffers and colour tests).
    Unlit,
}

/// Look of a frame. Colours are sRGB with straight alpha.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderStyle {
    /// Shading model.
    pub lighting: Lighting,
    /// Background colour at the top edge.
    pub background_top: [f32; 4],
    /// Background colour at the bottom edge.
    pub background_bottom: [f32; 4],
    /// Ambient light from above.
    pub sky_ambient: [f32; 4],
    /// Ambient light from below.
    pub ground_ambient: [f32; 4],
    /// Intensity of the key light (upper left of the camera).
    pub key_light: f32,
    /// Intensity of the fill light (right of the camera).
    pub fill_light: f32,
    /// Strength of the specular highlight (0 = matte).
    pub specular: f32,
    /// Draw the scene's legend, if it has one.
    pub show_legend: bool,
}

impl Default for RenderStyle {
    fn default() -> Self {
        Self {
            lighting: Lighting::Lit,
            background_top: [0.97, 0.975, 0.985, 1.0],
            background_bottom: [0.80, 0.83, 0.87, 1.0],
            sky_ambient: [0.55, 0.56, 0.6, 1.0],
            ground_ambient: [0.33, 0.31, 0.3, 1.0],
            key_light: 0.8,
            fill_light: 0.25,
            specular: 0.18,
            show_legend: true,
        }
    }
}
