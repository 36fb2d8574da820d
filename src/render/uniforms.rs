//! What the shaders and the renderer agree on: the uniform structs (their
//! layout mirrors the WGSL), the bind-group layouts and bind groups that
//! carry them, the depth format and the vertex strides. Both `pipelines.rs`
//! and `renderer.rs` use this module, so neither needs the other's
//! internals.

use bytemuck::{Pod, Zeroable};
use glam::Mat4;

use super::camera::OrbitCamera;
use super::draw_list::{srgb_to_linear, InstanceRaw, LineVertex};
use super::{Lighting, RenderStyle};

/// Depth buffer format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Size of one instance in bytes, for the vertex layout.
pub(crate) const INSTANCE_STRIDE: u64 = std::mem::size_of::<InstanceRaw>() as u64;
/// Size of one line vertex in bytes.
pub(crate) const LINE_STRIDE: u64 = std::mem::size_of::<LineVertex>() as u64;

/// Uniforms shared by the scene shaders (layout of `Globals` in the WGSL).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct Globals {
    view_proj: [[f32; 4]; 4],
    camera_pos: [f32; 4],
    key_light: [f32; 4],
    fill_light: [f32; 4],
    sky_color: [f32; 4],
    ground_color: [f32; 4],
    bg_top: [f32; 4],
    bg_bottom: [f32; 4],
    params: [f32; 4],
}

impl Globals {
    /// The uniforms of one frame; `encode_srgb_in_shader` when the target
    /// format does not encode sRGB itself.
    pub(crate) fn new(
        view_proj: Mat4,
        camera: &OrbitCamera,
        style: &RenderStyle,
        encode_srgb_in_shader: bool,
    ) -> Self {
        let (right, up, forward) = camera.basis();
        // Lights ride with the camera: key from the upper left, fill from
        // the right, both somewhat from the front.
        let key = (-0.45 * right + 0.75 * up - 0.6 * forward).normalize();
        let fill = (0.7 * right - 0.1 * up - 0.5 * forward).normalize();
        let lin = |c: [f32; 4]| srgb_to_linear(c);
        Self {
            view_proj: view_proj.to_cols_array_2d(),
            camera_pos: camera.eye().extend(1.0).to_array(),
            key_light: key.extend(style.key_light).to_array(),
            fill_light: fill.extend(style.fill_light).to_array(),
            sky_color: lin(style.sky_ambient),
            ground_color: lin(style.ground_ambient),
            bg_top: lin(style.background_top),
            bg_bottom: lin(style.background_bottom),
            params: [
                if style.lighting == Lighting::Unlit {
                    1.0
                } else {
                    0.0
                },
                style.specular,
                flag(encode_srgb_in_shader),
                0.0,
            ],
        }
    }
}

/// Uniforms of the overlay shader.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct OverlayUniform {
    rect: [f32; 4],
    params: [f32; 4],
}

impl OverlayUniform {
    /// The overlay's rectangle in normalised device coordinates (x0, y0,
    /// x1, y1).
    pub(crate) fn new(rect: [f32; 4], encode_srgb_in_shader: bool) -> Self {
        Self {
            rect,
            params: [flag(encode_srgb_in_shader), 0.0, 0.0, 0.0],
        }
    }
}

/// A boolean as the shaders read it.
fn flag(on: bool) -> f32 {
    if on {
        1.0
    } else {
        0.0
    }
}

fn uniform_entry(binding: u32, size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size),
        },
        count: None,
    }
}

/// Layout of bind group 0 of the scene shaders: [`Globals`].
pub(crate) fn globals_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("globals"),
        entries: &[uniform_entry(0, std::mem::size_of::<Globals>() as u64)],
    })
}

/// Layout of the overlay shader's bind group: [`OverlayUniform`], the
/// legend texture and its sampler.
pub(crate) fn overlay_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("overlay"),
        entries: &[
            uniform_entry(0, std::mem::size_of::<OverlayUniform>() as u64),
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
        ],
    })
}

/// The buffer for [`Globals`] and its bind group on `layout`.
pub(crate) fn globals_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
) -> (wgpu::Buffer, wgpu::BindGroup) {
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("globals"),
        size: std::mem::size_of::<Globals>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("globals"),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }],
    });
    (buffer, bind_group)
}

/// A buffer for one [`OverlayUniform`].
pub(crate) fn overlay_uniform_buffer(device: &wgpu::Device) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("legend rect"),
        size: std::mem::size_of::<OverlayUniform>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// The overlay's bind group: its uniform, the legend texture and sampler.
pub(crate) fn overlay_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    uniform: &wgpu::Buffer,
    view: &wgpu::TextureView,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("legend"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(view),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
        ],
    })
}
