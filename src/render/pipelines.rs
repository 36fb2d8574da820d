//! Shader modules and render pipelines. The WGSL sources live in
//! `shaders/` and are embedded at compile time.

use super::uniforms::{self, DEPTH_FORMAT, INSTANCE_STRIDE, LINE_STRIDE};

/// Every shader of the renderer: (file name, source).
pub const SHADERS: [(&str, &str); 4] = [
    ("mesh.wgsl", include_str!("../../shaders/mesh.wgsl")),
    ("lines.wgsl", include_str!("../../shaders/lines.wgsl")),
    (
        "background.wgsl",
        include_str!("../../shaders/background.wgsl"),
    ),
    ("overlay.wgsl", include_str!("../../shaders/overlay.wgsl")),
];

pub(crate) struct Pipelines {
    pub globals_layout: wgpu::BindGroupLayout,
    pub overlay_layout: wgpu::BindGroupLayout,
    pub mesh: wgpu::RenderPipeline,
    pub mesh_mirrored: wgpu::RenderPipeline,
    /// Muscle tubes where bones hide them: depth test `Greater`, no depth
    /// writes, drawn faintly (`fs_ghost`) after everything opaque.
    pub muscle_ghost: wgpu::RenderPipeline,
    pub lines: wgpu::RenderPipeline,
    pub background: wgpu::RenderPipeline,
    pub overlay: wgpu::RenderPipeline,
}

fn module(device: &wgpu::Device, index: usize) -> wgpu::ShaderModule {
    let (name, source) = SHADERS[index];
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

const MESH_VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
const INSTANCE_ATTRIBUTES: [wgpu::VertexAttribute; 9] = wgpu::vertex_attr_array![
    2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
    6 => Float32x4, 7 => Float32x4, 8 => Float32x4,
    9 => Float32x4, 10 => Float32x4
];
const LINE_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];

/// What every pipeline of one renderer shares: the device, the target's
/// colour format and the multisampling.
struct Builder<'a> {
    device: &'a wgpu::Device,
    format: wgpu::TextureFormat,
    multisample: wgpu::MultisampleState,
}

/// What differs between the pipelines.
struct Spec<'a> {
    label: &'a str,
    layout: &'a wgpu::PipelineLayout,
    module: &'a wgpu::ShaderModule,
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    primitive: wgpu::PrimitiveState,
    /// Depth writes and the depth test.
    depth: (bool, wgpu::CompareFunction),
    fragment_entry: &'a str,
    blend: Option<wgpu::BlendState>,
}

impl Builder<'_> {
    fn pipeline_layout(
        &self,
        label: &str,
        bind_group: &wgpu::BindGroupLayout,
    ) -> wgpu::PipelineLayout {
        self.device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(bind_group)],
                immediate_size: 0,
            })
    }

    fn pipeline(&self, spec: Spec<'_>) -> wgpu::RenderPipeline {
        let (depth_write, depth_compare) = spec.depth;
        let targets = [Some(wgpu::ColorTargetState {
            format: self.format,
            blend: spec.blend,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(spec.label),
                layout: Some(spec.layout),
                vertex: wgpu::VertexState {
                    module: spec.module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: spec.buffers,
                },
                primitive: spec.primitive,
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(depth_compare),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample: self.multisample,
                fragment: Some(wgpu::FragmentState {
                    module: spec.module,
                    entry_point: Some(spec.fragment_entry),
                    compilation_options: Default::default(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
    }

    /// The lit mesh pipelines: plain, mirrored and the muscle ghost.
    fn meshes(&self, layout: &wgpu::PipelineLayout) -> [wgpu::RenderPipeline; 3] {
        let module = module(self.device, 0);
        let buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: 24,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &MESH_VERTEX_ATTRIBUTES,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: INSTANCE_STRIDE,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &INSTANCE_ATTRIBUTES,
            }),
        ];
        // Meshes are closed, so back faces are culled; mirrored instances
        // wind the other way and get their own pipeline.
        let mesh = |front_face, label, depth, fragment_entry| {
            self.pipeline(Spec {
                label,
                layout,
                module: &module,
                buffers: &buffers,
                primitive: wgpu::PrimitiveState {
                    front_face,
                    cull_mode: Some(wgpu::Face::Back),
                    ..Default::default()
                },
                depth,
                fragment_entry,
                blend: Some(wgpu::BlendState::ALPHA_BLENDING),
            })
        };
        let less = (true, wgpu::CompareFunction::Less);
        [
            mesh(wgpu::FrontFace::Ccw, "mesh", less, "fs_main"),
            mesh(wgpu::FrontFace::Cw, "mesh mirrored", less, "fs_main"),
            mesh(
                wgpu::FrontFace::Ccw,
                "muscle ghost",
                (false, wgpu::CompareFunction::Greater),
                "fs_ghost",
            ),
        ]
    }

    fn lines(&self, layout: &wgpu::PipelineLayout) -> wgpu::RenderPipeline {
        self.pipeline(Spec {
            label: "lines",
            layout,
            module: &module(self.device, 1),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: LINE_STRIDE,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &LINE_ATTRIBUTES,
            })],
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineList,
                ..Default::default()
            },
            // Lines are tested against the scene but do not occlude it.
            depth: (false, wgpu::CompareFunction::LessEqual),
            fragment_entry: "fs_main",
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
        })
    }

    fn background(&self, layout: &wgpu::PipelineLayout) -> wgpu::RenderPipeline {
        self.pipeline(Spec {
            label: "background",
            layout,
            module: &module(self.device, 2),
            buffers: &[],
            primitive: wgpu::PrimitiveState::default(),
            depth: (false, wgpu::CompareFunction::Always),
            fragment_entry: "fs_main",
            blend: None,
        })
    }

    fn overlay(&self, layout: &wgpu::PipelineLayout) -> wgpu::RenderPipeline {
        self.pipeline(Spec {
            label: "overlay",
            layout,
            module: &module(self.device, 3),
            buffers: &[],
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                ..Default::default()
            },
            depth: (false, wgpu::CompareFunction::Always),
            fragment_entry: "fs_main",
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
        })
    }
}

impl Pipelines {
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, sample_count: u32) -> Self {
        let builder = Builder {
            device,
            format,
            multisample: wgpu::MultisampleState {
                count: sample_count,
                mask: !0,
                alpha_to_coverage_enabled: false,
            },
        };
        let globals_layout = uniforms::globals_layout(device);
        let overlay_layout = uniforms::overlay_layout(device);
        let scene_layout = builder.pipeline_layout("scene", &globals_layout);
        let overlay_pipeline_layout = builder.pipeline_layout("overlay", &overlay_layout);
        let [mesh, mesh_mirrored, muscle_ghost] = builder.meshes(&scene_layout);
        Self {
            mesh,
            mesh_mirrored,
            muscle_ghost,
            lines: builder.lines(&scene_layout),
            background: builder.background(&scene_layout),
            overlay: builder.overlay(&overlay_pipeline_layout),
            globals_layout,
            overlay_layout,
        }
    }
}
