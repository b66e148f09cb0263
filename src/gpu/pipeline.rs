//! One pipeline builder over one shared layout: the Gouraud and Phong pipelines differ
//! only in their shader module, the instrumented and shipped ones only in their entry
//! points and targets.

use std::collections::HashMap;
use std::mem::size_of;
use std::sync::Mutex;

use crate::shading::{ShadingModel, Specialization};
use crate::uniforms::SceneUniforms;

const LIGHTING_WGSL: &str = include_str!("../../shaders/lighting.wgsl");
const GOURAUD_WGSL: &str = include_str!("../../shaders/gouraud.wgsl");
const PHONG_WGSL: &str = include_str!("../../shaders/phong.wgsl");
const PROBE_WGSL: &str = include_str!("../../shaders/probe.wgsl");
const IDS_WGSL: &str = include_str!("../../shaders/ids.wgsl");
const USER_WGSL: &str = include_str!("../../shaders/user.wgsl");

/// Every file in `shaders/` with its text, for CPU validation.
pub const SHADER_FILES: [(&str, &str); 6] = [
    ("lighting.wgsl", LIGHTING_WGSL),
    ("gouraud.wgsl", GOURAUD_WGSL),
    ("phong.wgsl", PHONG_WGSL),
    ("probe.wgsl", PROBE_WGSL),
    ("ids.wgsl", IDS_WGSL),
    ("user.wgsl", USER_WGSL),
];

/// The shared lighting file: the uniforms, the vertex input and the equations. A user's
/// WGSL vertex shader is compiled after it.
pub fn lighting_source() -> &'static str {
    LIGHTING_WGSL
}

/// The fragment stages around a user's vertex shader: the shared lighting file (the
/// targets) followed by user.wgsl.
pub fn user_fragment_source() -> String {
    format!("{LIGHTING_WGSL}\n{USER_WGSL}")
}

/// The triangle-id module: the shared lighting file (uniforms, vertex input) followed by
/// ids.wgsl.
pub fn ids_source() -> String {
    format!("{LIGHTING_WGSL}\n{IDS_WGSL}")
}

/// The probe's compute module: the shared lighting file followed by probe.wgsl.
pub fn probe_source() -> String {
    format!("{LIGHTING_WGSL}\n{PROBE_WGSL}")
}

/// The WGSL module of a pipeline: the shared lighting file followed by the model's own.
pub fn shader_source(model: ShadingModel) -> String {
    let own = match model {
        ShadingModel::Gouraud => GOURAUD_WGSL,
        ShadingModel::Phong => PHONG_WGSL,
    };
    format!("{LIGHTING_WGSL}\n{own}")
}

/// Both instrumented targets: f32 bit patterns in Rgba32Uint (exact, and renderable on GL).
pub(crate) const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
/// The shipped pipelines' one target: what the exercise's framebuffer holds.
pub(crate) const SHIPPED_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The triangle-id target: triangle + 1 per pixel, 0 where nothing is drawn.
pub(crate) const IDS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// Which of a model's two pipelines: the study's instrumented one or the one a user ships.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PipelineKind {
    /// Exact f32 colour and the lighting terms, two `Rgba32Uint` targets: what the diff reads.
    Instrumented,
    /// The exercise's output, colour only into one `Rgba8Unorm` target: what costs are
    /// measured on.
    Shipped,
    /// No lighting: which triangle drew each pixel, into one `R32Uint` target, from a
    /// de-indexed mesh. The same for both models.
    TriangleIds,
}

impl PipelineKind {
    /// Every kind.
    pub const ALL: [PipelineKind; 3] = [PipelineKind::Instrumented, PipelineKind::Shipped, PipelineKind::TriangleIds];

    /// The (vertex, fragment) entry points of `model`'s pipeline of this kind.
    pub fn entry_points(self, model: ShadingModel) -> (&'static str, &'static str) {
        match (self, model) {
            (PipelineKind::Instrumented, _) => ("vs_main", "fs_main"),
            (PipelineKind::Shipped, ShadingModel::Gouraud) => ("vs_shipped", "fs_shipped"),
            // Phong's vertex stage carries no terms: both kinds share it.
            (PipelineKind::Shipped, ShadingModel::Phong) => ("vs_main", "fs_shipped"),
            (PipelineKind::TriangleIds, _) => ("vs_ids", "fs_ids"),
        }
    }

    /// The WGSL module of `model`'s pipeline of this kind.
    pub fn source(self, model: ShadingModel) -> String {
        match self {
            PipelineKind::TriangleIds => ids_source(),
            _ => shader_source(model),
        }
    }

    fn targets(self) -> &'static [wgpu::TextureFormat] {
        match self {
            PipelineKind::Instrumented => &[TARGET_FORMAT, TARGET_FORMAT],
            PipelineKind::Shipped => &[SHIPPED_FORMAT],
            PipelineKind::TriangleIds => &[IDS_FORMAT],
        }
    }
}
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Interleaved position and normal, three f32 each.
pub(crate) const VERTEX_STRIDE: u64 = 24;

/// How a pipeline is given its specialization.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpecializeBy {
    /// One shader module per model; each pipeline sets the module's override constants.
    /// What the study uses: see docs/speed.md, "Specialization", for the measurement.
    OverrideConstants,
    /// One shader module per specialization, its overrides written as constants of their
    /// values ([`generated_source`]): what a shader generator would emit.
    GeneratedSource,
}

/// `source` with each override named in `constants` declared as a `const` of its value:
/// the WGSL a generator would write for one specialization.
pub fn generated_source(source: &str, constants: &[(&str, f64)]) -> String {
    source
        .lines()
        .map(|line| {
            let Some(rest) = line.strip_prefix("override ") else { return line.to_owned() };
            let Some((name, ty)) = rest.split_once(':') else { return line.to_owned() };
            let ty = ty.split('=').next().unwrap_or("").trim();
            match constants.iter().find(|(n, _)| *n == name.trim()) {
                Some(&(_, value)) => {
                    let value = match ty {
                        "bool" => (value != 0.0).to_string(),
                        "u32" => format!("{}u", value as u32),
                        _ => format!("{value:?}"),
                    };
                    format!("const {}: {ty} = {value};", name.trim())
                }
                None => line.to_owned(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The shading modules: shared by every specialization, or none, built per pipeline.
enum Modules {
    Shared([wgpu::ShaderModule; 2]),
    PerSpecialization,
}

/// The shared bind group layout, the shader modules, and the pipelines built from them
/// for each specialization a scene asks for (built on first use).
pub(crate) struct Pipelines {
    pub bind_group_layout: wgpu::BindGroupLayout,
    layout: wgpu::PipelineLayout,
    modules: Modules,
    ids_module: wgpu::ShaderModule,
    built: Mutex<HashMap<(ShadingModel, PipelineKind, Specialization), wgpu::RenderPipeline>>,
}

impl Pipelines {
    pub fn new(device: &wgpu::Device, by: SpecializeBy) -> Self {
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<SceneUniforms>() as u64),
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shading"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });
        let modules = match by {
            SpecializeBy::OverrideConstants => Modules::Shared(ShadingModel::ALL.map(|model| {
                device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(model.name()),
                    source: wgpu::ShaderSource::Wgsl(shader_source(model).into()),
                })
            })),
            SpecializeBy::GeneratedSource => Modules::PerSpecialization,
        };
        let ids_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("triangle ids"),
            source: wgpu::ShaderSource::Wgsl(ids_source().into()),
        });
        Pipelines { bind_group_layout, layout, modules, ids_module, built: Mutex::new(HashMap::new()) }
    }

    /// The pipeline of a model, kind and specialization, building it the first time.
    pub fn get(
        &self,
        device: &wgpu::Device,
        model: ShadingModel,
        kind: PipelineKind,
        specialization: Specialization,
    ) -> wgpu::RenderPipeline {
        // The id pipeline lights nothing: one for every model and specialization.
        let (model, specialization) = match kind {
            PipelineKind::TriangleIds => (ShadingModel::Gouraud, Specialization::GENERAL),
            _ => (model, specialization),
        };
        let mut built = self.built.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        built
            .entry((model, kind, specialization))
            .or_insert_with(|| match (kind, &self.modules) {
                (PipelineKind::TriangleIds, _) => {
                    build_pipeline(device, &self.layout, &self.ids_module, model, kind, &[])
                }
                (_, Modules::Shared(modules)) => build_pipeline(
                    device,
                    &self.layout,
                    &modules[model as usize],
                    model,
                    kind,
                    &specialization.constants(),
                ),
                (_, Modules::PerSpecialization) => {
                    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                        label: Some(model.name()),
                        source: wgpu::ShaderSource::Wgsl(
                            generated_source(&kind.source(model), &specialization.constants()).into(),
                        ),
                    });
                    build_pipeline(device, &self.layout, &module, model, kind, &[])
                }
            })
            .clone()
    }
}

fn build_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    model: ShadingModel,
    kind: PipelineKind,
    constants: &[(&str, f64)],
) -> wgpu::RenderPipeline {
    let targets: Vec<Option<wgpu::ColorTargetState>> = kind
        .targets()
        .iter()
        .map(|&format| Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL }))
        .collect();
    let (vertex_entry, fragment_entry) = kind.entry_points(model);
    let compilation_options = wgpu::PipelineCompilationOptions { constants, ..Default::default() };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(model.name()),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vertex_entry),
            compilation_options: compilation_options.clone(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: VERTEX_STRIDE,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
            })],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: Some(wgpu::Face::Back),
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fragment_entry),
            compilation_options,
            targets: &targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}
