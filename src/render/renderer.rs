//! The [`Renderer`]: pipelines, GPU meshes and per-frame buffers; draws a
//! [`Scene`] into any texture view (a window's surface texture or an
//! offscreen texture), so every output shares this code.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec4};
use wgpu::util::DeviceExt;

use super::camera::OrbitCamera;
use super::draw_list::{srgb_to_linear, DrawList, InstanceRaw, LineVertex, MeshRef};
use super::pipelines::{self, Pipelines};
use super::{legend, RenderError, RenderStyle};
use crate::scene::{shapes, Legend, Mesh, Scene};

/// Depth buffer format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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

/// Uniforms of the overlay shader.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct OverlayUniform {
    rect: [f32; 4],
    params: [f32; 4],
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

impl GpuMesh {
    fn upload(device: &wgpu::Device, mesh: &Mesh, label: &str) -> Self {
        let interleaved: Vec<[f32; 6]> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(p, n)| [p.x, p.y, p.z, n.x, n.y, n.z])
            .collect();
        // Zero-sized buffers are not allowed; an empty mesh gets one vertex.
        let vertex_bytes: &[u8] = if interleaved.is_empty() {
            &[0u8; 24]
        } else {
            bytemuck::cast_slice(&interleaved)
        };
        let index_bytes: &[u8] = if mesh.indices.is_empty() {
            &[0u8; 12]
        } else {
            bytemuck::cast_slice(&mesh.indices)
        };
        Self {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: vertex_bytes,
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: index_bytes,
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: mesh.indices.len() as u32,
        }
    }
}

struct CachedMesh {
    source: Mesh,
    gpu: GpuMesh,
}

struct Targets {
    size: (u32, u32),
    color_msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

struct OverlayCache {
    key: (Legend, u32),
    size: (u32, u32),
    bind_group: wgpu::BindGroup,
    uniform: wgpu::Buffer,
}

/// Draws scenes; one per target format and sample count.
pub struct Renderer {
    format: wgpu::TextureFormat,
    sample_count: u32,
    encode_srgb_in_shader: bool,
    pipelines: Pipelines,
    globals: wgpu::Buffer,
    globals_bind_group: wgpu::BindGroup,
    sampler: wgpu::Sampler,
    sphere: GpuMesh,
    cylinder: GpuMesh,
    tube: GpuMesh,
    cone: GpuMesh,
    scene_meshes: Vec<CachedMesh>,
    instances: Option<(wgpu::Buffer, u64)>,
    lines: Option<(wgpu::Buffer, u64)>,
    targets: Option<Targets>,
    overlay: Option<OverlayCache>,
}

/// Fraction of the frame width the legend strip takes, so the scene can be
/// centred in the rest: legend width plus both margins over the frame width.
fn legend_fraction(legend_width_px: u32, frame: (u32, u32)) -> f32 {
    let m = legend::margin_px(frame.1);
    ((legend_width_px + 2 * m) as f32 / frame.0.max(1) as f32).clamp(0.0, 0.5)
}

impl Renderer {
    /// Creates pipelines for targets of `format`, multisampled with
    /// `sample_count` (1 = off; see [`super::GpuContext::sample_count`]).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, sample_count: u32) -> Self {
        let encode_srgb_in_shader = !format.is_srgb();
        let pipelines = Pipelines::new(device, format, sample_count);
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &pipelines.globals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("overlay"),
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Nearest,
            ..Default::default()
        });
        Self {
            format,
            sample_count,
            encode_srgb_in_shader,
            // Muscle joints and tube segments are a few pixels to a few tens
            // of pixels across; 12 facets around keep them round at that size
            // at a fraction of the triangles (they dominate large scenes).
            sphere: GpuMesh::upload(device, &shapes::sphere(12, 6), "sphere"),
            tube: GpuMesh::upload(device, &shapes::open_cylinder(12), "tube"),
            cylinder: GpuMesh::upload(device, &shapes::cylinder(16), "cylinder"),
            cone: GpuMesh::upload(device, &shapes::cone(20), "cone"),
            pipelines,
            globals,
            globals_bind_group,
            sampler,
            scene_meshes: Vec::new(),
            instances: None,
            lines: None,
            targets: None,
            overlay: None,
        }
    }

    /// Colour format of the targets this renderer draws into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Samples per pixel (1 = no multisampling).
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// Width / height of the part of a `width` x `height` frame the scene is
    /// centred in (the legend strip excluded), for fitting a camera.
    pub fn scene_aspect(&self, scene: &Scene, style: &RenderStyle, width: u32, height: u32) -> f32 {
        let full = width.max(1) as f32 / height.max(1) as f32;
        match (&scene.legend, style.show_legend) {
            (Some(l), true) => {
                let w = legend::rasterize(l, height).width();
                full * (1.0 - legend_fraction(w, (width, height)))
            }
            _ => full,
        }
    }

    /// Records the drawing of `scene` into `target` (a view of a texture of
    /// this renderer's format, `width` x `height`) on `encoder`. Uploads go
    /// through `queue` and take effect when the encoder is submitted.
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        (width, height): (u32, u32),
        scene: &Scene,
        camera: &OrbitCamera,
        style: &RenderStyle,
    ) -> Result<(), RenderError> {
        if width == 0 || height == 0 {
            return Err(RenderError::Size {
                width,
                height,
                max: device.limits().max_texture_dimension_2d,
            });
        }
        self.sync_meshes(device, scene)?;
        let list = DrawList::build(scene);
        upload_growing(
            device,
            queue,
            &mut self.instances,
            &list.instances,
            "instances",
        );
        upload_growing(device, queue, &mut self.lines, &list.lines, "grid lines");
        self.ensure_targets(device, (width, height));

        let legend_px = match (&scene.legend, style.show_legend) {
            (Some(l), true) => Some(self.ensure_overlay(device, queue, l, (width, height))),
            _ => None,
        };
        let k = 1.0 - legend_px.map_or(0.0, |w| legend_fraction(w, (width, height)));
        let aspect = width as f32 / height as f32 * k;
        // Squeeze the projection into the left part of the frame without
        // clipping: x_clip' = k x_clip + (k - 1) w_clip.
        let squeeze = Mat4::from_cols(
            Vec4::new(k, 0.0, 0.0, 0.0),
            Vec4::Y,
            Vec4::Z,
            Vec4::new(k - 1.0, 0.0, 0.0, 1.0),
        );
        let globals = self.globals_for(squeeze * camera.view_proj(aspect), camera, style);
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));

        let Some(targets) = &self.targets else {
            return Err(RenderError::Gpu("render targets missing".into()));
        };
        let (view, resolve_target, store) = match &targets.color_msaa {
            Some(msaa) => (msaa, Some(target), wgpu::StoreOp::Discard),
            None => (target, None, wgpu::StoreOp::Store),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.globals_bind_group, &[]);
        pass.set_pipeline(&self.pipelines.background);
        pass.draw(0..3, 0..1);

        if let Some((instances, _)) = &self.instances {
            pass.set_vertex_buffer(1, instances.slice(..));
            for batch in &list.batches {
                let gpu = match batch.mesh {
                    MeshRef::Scene(i) => match self.scene_meshes.get(i) {
                        Some(c) => &c.gpu,
                        None => continue,
                    },
                    MeshRef::Sphere => &self.sphere,
                    MeshRef::Cylinder => &self.cylinder,
                    MeshRef::Tube => &self.tube,
                    MeshRef::Cone => &self.cone,
                };
                if gpu.index_count == 0 {
                    continue;
                }
                pass.set_pipeline(if batch.mirrored {
                    &self.pipelines.mesh_mirrored
                } else {
                    &self.pipelines.mesh
                });
                pass.set_vertex_buffer(0, gpu.vertices.slice(..));
                pass.set_index_buffer(gpu.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(
                    0..gpu.index_count,
                    0,
                    batch.first..batch.first + batch.count,
                );
            }
            // Second muscle pass: the parts bones hide, faintly, so every
            // muscle's colour reads from every side.
            pass.set_pipeline(&self.pipelines.muscle_ghost);
            for batch in &list.batches {
                let gpu = match batch.mesh {
                    MeshRef::Sphere => &self.sphere,
                    MeshRef::Tube => &self.tube,
                    _ => continue,
                };
                if gpu.index_count == 0 {
                    continue;
                }
                pass.set_vertex_buffer(0, gpu.vertices.slice(..));
                pass.set_index_buffer(gpu.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(
                    0..gpu.index_count,
                    0,
                    batch.first..batch.first + batch.count,
                );
            }
        }
        if let (Some((lines, _)), false) = (&self.lines, list.lines.is_empty()) {
            pass.set_pipeline(&self.pipelines.lines);
            pass.set_vertex_buffer(0, lines.slice(..));
            pass.draw(0..list.lines.len() as u32, 0..1);
        }
        if let (Some(overlay), Some(_)) = (&self.overlay, legend_px) {
            pass.set_pipeline(&self.pipelines.overlay);
            pass.set_bind_group(0, &overlay.bind_group, &[]);
            pass.draw(0..4, 0..1);
        }
        Ok(())
    }

    fn globals_for(&self, view_proj: Mat4, camera: &OrbitCamera, style: &RenderStyle) -> Globals {
        let (right, up, forward) = camera.basis();
        // Lights ride with the camera: key from the upper left, fill from
        // the right, both somewhat from the front.
        let key = (-0.45 * right + 0.75 * up - 0.6 * forward).normalize();
        let fill = (0.7 * right - 0.1 * up - 0.5 * forward).normalize();
        let lin = |c: [f32; 4]| srgb_to_linear(c);
        Globals {
            view_proj: view_proj.to_cols_array_2d(),
            camera_pos: camera.eye().extend(1.0).to_array(),
            key_light: key.extend(style.key_light).to_array(),
            fill_light: fill.extend(style.fill_light).to_array(),
            sky_color: lin(style.sky_ambient),
            ground_color: lin(style.ground_ambient),
            bg_top: lin(style.background_top),
            bg_bottom: lin(style.background_bottom),
            params: [
                if style.lighting == super::Lighting::Unlit {
                    1.0
                } else {
                    0.0
                },
                style.specular,
                if self.encode_srgb_in_shader { 1.0 } else { 0.0 },
                0.0,
            ],
        }
    }

    /// Uploads scene meshes that changed since the last frame.
    fn sync_meshes(&mut self, device: &wgpu::Device, scene: &Scene) -> Result<(), RenderError> {
        self.scene_meshes.truncate(scene.meshes.len());
        for (i, mesh) in scene.meshes.iter().enumerate() {
            if self.scene_meshes.get(i).is_some_and(|c| &c.source == mesh) {
                continue;
            }
            mesh.validate()
                .map_err(|source| RenderError::Mesh { index: i, source })?;
            let cached = CachedMesh {
                source: mesh.clone(),
                gpu: GpuMesh::upload(device, mesh, "scene mesh"),
            };
            if i < self.scene_meshes.len() {
                self.scene_meshes[i] = cached;
            } else {
                self.scene_meshes.push(cached);
            }
        }
        Ok(())
    }

    fn ensure_targets(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let extent = wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        };
        let make = |format, label| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: self.sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        let color_msaa = (self.sample_count > 1).then(|| make(self.format, "msaa colour"));
        let depth = make(DEPTH_FORMAT, "depth");
        self.targets = Some(Targets {
            size,
            color_msaa,
            depth,
        });
    }

    /// Makes the legend texture for this legend and frame size (cached) and
    /// returns its width [px].
    fn ensure_overlay(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        legend: &Legend,
        frame: (u32, u32),
    ) -> u32 {
        let key = (legend.clone(), frame.1);
        let image = match &self.overlay {
            Some(o) if o.key == key => None,
            _ => Some(legend::rasterize(legend, frame.1)),
        };
        if let Some(img) = image {
            let size = wgpu::Extent3d {
                width: img.width(),
                height: img.height(),
                depth_or_array_layers: 1,
            };
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("legend"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8UnormSrgb,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                img.as_raw(),
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * img.width()),
                    rows_per_image: Some(img.height()),
                },
                size,
            );
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let uniform = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("legend rect"),
                size: std::mem::size_of::<OverlayUniform>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let bind_group = pipelines::overlay_bind_group(
                device,
                &self.pipelines.overlay_layout,
                &uniform,
                &view,
                &self.sampler,
            );
            self.overlay = Some(OverlayCache {
                key,
                size: (img.width(), img.height()),
                bind_group,
                uniform,
            });
        }
        let Some(overlay) = &self.overlay else {
            return 0;
        };
        let (w, h) = overlay.size;
        let m = legend::margin_px(frame.1);
        let (fw, fh) = (frame.0 as f32, frame.1 as f32);
        let x0 = frame.0.saturating_sub(m + w) as f32;
        let y0 = m as f32;
        let ndc_x = |px: f32| 2.0 * px / fw - 1.0;
        let ndc_y = |py: f32| 1.0 - 2.0 * py / fh;
        let uniform = OverlayUniform {
            rect: [
                ndc_x(x0),
                ndc_y(y0 + h as f32),
                ndc_x(x0 + w as f32),
                ndc_y(y0),
            ],
            params: [
                if self.encode_srgb_in_shader { 1.0 } else { 0.0 },
                0.0,
                0.0,
                0.0,
            ],
        };
        queue.write_buffer(&overlay.uniform, 0, bytemuck::bytes_of(&uniform));
        w
    }
}

/// Writes `data` into a buffer that grows (doubling) when too small.
fn upload_growing<T: Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    slot: &mut Option<(wgpu::Buffer, u64)>,
    data: &[T],
    label: &str,
) {
    let bytes: &[u8] = bytemuck::cast_slice(data);
    if bytes.is_empty() {
        return;
    }
    let needed = bytes.len() as u64;
    if slot.as_ref().is_none_or(|(_, cap)| *cap < needed) {
        let cap = needed.next_power_of_two().max(4096);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: cap,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        *slot = Some((buffer, cap));
    }
    if let Some((buffer, _)) = slot {
        queue.write_buffer(buffer, 0, bytes);
    }
}

/// Size of one instance in bytes, for the vertex layout.
pub(crate) const INSTANCE_STRIDE: u64 = std::mem::size_of::<InstanceRaw>() as u64;
/// Size of one line vertex in bytes.
pub(crate) const LINE_STRIDE: u64 = std::mem::size_of::<LineVertex>() as u64;
