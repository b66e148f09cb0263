//! A user's vertex shader on the GPU: its per-vertex values read back exactly (each vertex
//! one point at its own pixel) and its render of the mesh's triangles into the
//! instrumented targets. The modules come validated from `shader::UserShader::compile`.

use std::borrow::Cow;

use wgpu::util::DeviceExt;

use super::cost::{QueryReadback, Timing};
use super::pipeline::{user_fragment_source, DEPTH_FORMAT, SHIPPED_FORMAT, TARGET_FORMAT, VERTEX_STRIDE};
use super::readback::read_rgba32;
use super::render::checked;
use super::{Context, GpuError};
use crate::frame::Frame;
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::uniforms::{SceneUniforms, ThreeUniforms};

/// The uniform block a user's shader reads at binding 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UserUniforms {
    /// three.js's names and the exercise's ([`ThreeUniforms`]): GLSL.
    ThreeJs,
    /// The crate's own block with every light ([`SceneUniforms`]): WGSL.
    Scene,
}

/// A user's vertex module for one purpose and its entry point.
pub struct UserModule {
    /// The validated module.
    pub module: naga::Module,
    /// Its vertex entry point.
    pub entry_point: &'static str,
}

/// What a pipeline of a user's shader is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Purpose {
    Points,
    Triangles,
    /// The triangles into one 8-bit colour target: what GPU time is measured on.
    Shipped,
}

/// Points per row of the per-vertex grid (the wrappers place vertex i at pixel
/// (i mod 1024, i / 1024)).
const GRID_WIDTH: u32 = 1024;

/// One vertex as a user's shader left it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VertexValues {
    /// `vColor`.
    pub color: [f32; 3],
    /// `gl_Position`.
    pub clip: [f32; 4],
    /// Loop iterations the vertex ran, all loops together.
    pub loops: u32,
}

/// A user's shader built into its two pipelines.
pub struct UserPipelines {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: String,
    uniforms: UserUniforms,
    layout: wgpu::BindGroupLayout,
    points: wgpu::RenderPipeline,
    triangles: wgpu::RenderPipeline,
    shipped: wgpu::RenderPipeline,
}

/// What a user's shipped pass cost: GPU time over the repetitions and vertex shader
/// invocations, each where the adapter has the query.
#[derive(Debug, Clone, PartialEq)]
pub struct UserPassCost {
    /// GPU time, ms.
    pub gpu_time_ms: Option<Timing>,
    /// Vertex shader invocations of one pass: its lighting evaluations.
    pub vertex_invocations: Option<u64>,
}

/// A mesh uploaded for a user's pipelines.
struct Uploaded {
    vertices: wgpu::Buffer,
    terms: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

fn uniform_entry(binding: u32, size: usize) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size as u64),
        },
        count: None,
    }
}

/// The uniform block a user's shader of `language` reads.
fn uniform_bytes(uniforms: UserUniforms, scene: &Scene) -> Vec<u8> {
    match uniforms {
        UserUniforms::ThreeJs => bytemuck::bytes_of(&ThreeUniforms::from_scene(scene)).to_vec(),
        UserUniforms::Scene => bytemuck::bytes_of(&SceneUniforms::from_scene(scene)).to_vec(),
    }
}

impl UserPipelines {
    /// Builds both pipelines from the user's modules for points and for triangles.
    pub fn new(
        ctx: &Context,
        uniforms: UserUniforms,
        points: UserModule,
        triangles: UserModule,
    ) -> Result<UserPipelines, GpuError> {
        let device = ctx.device.clone();
        let uniform_size = match uniforms {
            UserUniforms::ThreeJs => size_of::<ThreeUniforms>(),
            UserUniforms::Scene => size_of::<SceneUniforms>(),
        };
        checked(&device, "the user's shader pipelines", || {
            let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("user shader uniforms"),
                entries: &[uniform_entry(0, uniform_size), uniform_entry(1, 16)],
            });
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("user shader"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let fragment = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("user shader fragments"),
                source: wgpu::ShaderSource::Wgsl(user_fragment_source().into()),
            });
            let module = |user: UserModule| {
                let vertex = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("user vertex shader"),
                    source: wgpu::ShaderSource::Naga(Cow::Owned(user.module)),
                });
                (vertex, user.entry_point)
            };
            let (point_module, point_entry) = module(points);
            let (triangle_module, triangle_entry) = module(triangles);
            let build = |vertex: &wgpu::ShaderModule, entry: &str, purpose: Purpose| {
                build(&device, &pipeline_layout, vertex, entry, &fragment, purpose)
            };
            let points = build(&point_module, point_entry, Purpose::Points);
            let triangles = build(&triangle_module, triangle_entry, Purpose::Triangles);
            let shipped = build(&triangle_module, triangle_entry, Purpose::Shipped);
            UserPipelines {
                device: device.clone(),
                queue: ctx.queue.clone(),
                adapter: ctx.report.name.clone(),
                uniforms,
                layout,
                points,
                triangles,
                shipped,
            }
        })
    }

    fn upload(&self, mesh: &Mesh, terms: &[[f32; 4]]) -> Uploaded {
        let buffer = |label: &str, contents: &[u8], usage| {
            self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        Uploaded {
            vertices: self.vertex_buffer(mesh),
            terms: buffer("vertex terms", bytemuck::cast_slice(terms), wgpu::BufferUsages::VERTEX),
            indices: buffer("indices", bytemuck::cast_slice(&mesh.indices), wgpu::BufferUsages::INDEX),
            index_count: mesh.indices.len() as u32,
        }
    }

    /// Records one pass of the mesh's triangles with `pipeline` into `views` and `depth`,
    /// timed into slot `k` of `queries` where given.
    #[allow(clippy::too_many_arguments)]
    fn encode_triangles(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::RenderPipeline,
        views: &[wgpu::TextureView],
        depth: &wgpu::TextureView,
        bind_group: &wgpu::BindGroup,
        mesh: &Uploaded,
        queries: Option<(&QueryReadback, u32)>,
    ) {
        let attachments: Vec<_> = views.iter().map(|v| Some(attachment(v))).collect();
        let timestamp_writes = queries.and_then(|(q, k)| q.timestamp_writes(k));
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("user render"),
            color_attachments: &attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let statistics = queries.and_then(|(q, k)| q.statistics.as_ref().map(|set| (set, k)));
        if let Some((set, k)) = statistics {
            pass.begin_pipeline_statistics_query(set, k);
        }
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_vertex_buffer(1, mesh.terms.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.index_count, 0, 0..1);
        if statistics.is_some() {
            pass.end_pipeline_statistics_query();
        }
    }

    /// The shipped pass (colour alone into one 8-bit target) measured as Gouraud's is:
    /// two warm-up passes, then `repetitions` passes with timestamps and statistics.
    pub fn measure(&self, scene: &Scene, mesh: &Mesh, repetitions: u32) -> Result<UserPassCost, GpuError> {
        let repetitions = repetitions.max(1);
        let (width, height) = (scene.image.width, scene.image.height);
        let queries = QueryReadback::new(&self.device, repetitions);
        checked(&self.device, "the user's shader, measured", || {
            let color = self.texture("output", width, height, SHIPPED_FORMAT);
            let depth = self.texture("depth", width, height, DEPTH_FORMAT);
            let views = [color.create_view(&Default::default())];
            let depth_view = depth.create_view(&Default::default());
            let bind_group = self.bind_group(scene, 1);
            let uploaded = self.upload(mesh, &vec![[0.0; 4]; mesh.positions.len()]);
            let mut warm_up = self.device.create_command_encoder(&Default::default());
            for _ in 0..2 {
                self.encode_triangles(&mut warm_up, &self.shipped, &views, &depth_view, &bind_group, &uploaded, None);
            }
            self.queue.submit([warm_up.finish()]);
            let mut encoder = self.device.create_command_encoder(&Default::default());
            for k in 0..repetitions {
                let timed = Some((&queries, k));
                self.encode_triangles(&mut encoder, &self.shipped, &views, &depth_view, &bind_group, &uploaded, timed);
            }
            queries.resolve(&mut encoder);
            self.queue.submit([encoder.finish()]);
        })?;
        let (timestamps, statistics) = queries.read(&self.device)?;
        let period_ns = f64::from(self.queue.get_timestamp_period());
        let gpu_time_ms = timestamps.map(|ticks| {
            let millis: Vec<f64> =
                ticks.chunks_exact(2).map(|t| t[1].saturating_sub(t[0]) as f64 * period_ns / 1e6).collect();
            Timing::of(&millis)
        });
        Ok(UserPassCost { gpu_time_ms, vertex_invocations: statistics.and_then(|s| s.first().map(|v| v[0])) })
    }

    fn bind_group(&self, scene: &Scene, rows: u32) -> wgpu::BindGroup {
        let uniforms = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("user shader uniforms"),
            contents: &uniform_bytes(self.uniforms, scene),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let grid = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vertex grid"),
            contents: bytemuck::cast_slice(&[rows, 0, 0, 0]),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("user shader uniforms"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: grid.as_entire_binding() },
            ],
        })
    }

    fn vertex_buffer(&self, mesh: &Mesh) -> wgpu::Buffer {
        let data: Vec<f32> =
            mesh.positions.iter().zip(&mesh.normals).flat_map(|(p, n)| [p[0], p[1], p[2], n[0], n[1], n[2]]).collect();
        self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vertices"),
            contents: bytemuck::cast_slice(&data),
            usage: wgpu::BufferUsages::VERTEX,
        })
    }

    fn texture(&self, label: &str, width: u32, height: u32, format: wgpu::TextureFormat) -> wgpu::Texture {
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let size = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
        super::render::target_texture(&self.device, label, size, format, usage)
    }

    /// Every vertex of `mesh` through the user's shader under `scene`'s uniforms.
    pub fn vertices(&self, scene: &Scene, mesh: &Mesh) -> Result<Vec<VertexValues>, GpuError> {
        let count = mesh.positions.len() as u32;
        if count == 0 {
            return Ok(Vec::new());
        }
        let rows = count.div_ceil(GRID_WIDTH);
        let (colors, clips) = checked(&self.device, "the user's shader, per vertex", || {
            let colors = self.texture("vertex colours", GRID_WIDTH, rows, TARGET_FORMAT);
            let clips = self.texture("vertex positions", GRID_WIDTH, rows, TARGET_FORMAT);
            let bind_group = self.bind_group(scene, rows);
            let vertices = self.vertex_buffer(mesh);
            let views = [colors.create_view(&Default::default()), clips.create_view(&Default::default())];
            let mut encoder =
                self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("vertices") });
            {
                let attachments: Vec<_> = views.iter().map(|v| Some(attachment(v))).collect();
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("vertices"),
                    color_attachments: &attachments,
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(&self.points);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.set_vertex_buffer(0, vertices.slice(..));
                pass.draw(0..count, 0..1);
            }
            self.queue.submit([encoder.finish()]);
            (colors, clips)
        })?;
        self.wait()?;
        let colors = read_rgba32(&self.device, &self.queue, &colors, &self.adapter)?;
        let clips = read_rgba32(&self.device, &self.queue, &clips, &self.adapter)?;
        Ok((0..count as usize)
            .map(|i| VertexValues {
                color: [colors[i][0], colors[i][1], colors[i][2]],
                clip: clips[i],
                loops: colors[i][3].to_bits(),
            })
            .collect())
    }

    /// The mesh's triangles drawn with the user's shader under `scene`, its colour
    /// interpolated; `terms[v]` (diffuse, specular, n·l, others at vertex v) are
    /// interpolated alongside into the frame's terms.
    pub fn render(&self, scene: &Scene, mesh: &Mesh, terms: &[[f32; 4]]) -> Result<Frame, GpuError> {
        let (width, height) = (scene.image.width, scene.image.height);
        let targets = checked(&self.device, "the user's shader render", || {
            let color = self.texture("color", width, height, TARGET_FORMAT);
            let factors = self.texture("terms", width, height, TARGET_FORMAT);
            let depth = self.texture("depth", width, height, DEPTH_FORMAT);
            let views = [color.create_view(&Default::default()), factors.create_view(&Default::default())];
            let depth_view = depth.create_view(&Default::default());
            let bind_group = self.bind_group(scene, 1);
            let uploaded = self.upload(mesh, terms);
            let mut encoder =
                self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("user render") });
            self.encode_triangles(&mut encoder, &self.triangles, &views, &depth_view, &bind_group, &uploaded, None);
            self.queue.submit([encoder.finish()]);
            (color, factors)
        })?;
        self.wait()?;
        let mut color = read_rgba32(&self.device, &self.queue, &targets.0, &self.adapter)?;
        let terms = read_rgba32(&self.device, &self.queue, &targets.1, &self.adapter)?;
        let [r, g, b] = scene.image.background.to_vec().as_vec3().to_array();
        for c in &mut color {
            if c[3] <= 0.5 {
                *c = [r, g, b, 0.0];
            }
        }
        Ok(Frame { width, height, color, terms: Some(terms) })
    }

    fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError::Device { what: "the user's shader", message: e.to_string() })
    }
}

fn attachment(view: &wgpu::TextureView) -> wgpu::RenderPassColorAttachment<'_> {
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), store: wgpu::StoreOp::Store },
    }
}

fn build(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    vertex: &wgpu::ShaderModule,
    entry_point: &str,
    fragment: &wgpu::ShaderModule,
    purpose: Purpose,
) -> wgpu::RenderPipeline {
    let target =
        Some(wgpu::ColorTargetState { format: TARGET_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL });
    let mesh_layout = wgpu::VertexBufferLayout {
        array_stride: VERTEX_STRIDE,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
    };
    let terms_layout = wgpu::VertexBufferLayout {
        array_stride: 16,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![2 => Float32x4],
    };
    let (buffers, primitive, depth_stencil, fragment_entry) = match purpose {
        Purpose::Points => (
            vec![Some(mesh_layout)],
            wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::PointList, ..Default::default() },
            None,
            "fs_points",
        ),
        // The built-in pipelines' rasterization, so coverage is theirs.
        Purpose::Triangles | Purpose::Shipped => (
            vec![Some(mesh_layout), Some(terms_layout)],
            wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            if purpose == Purpose::Shipped { "fs_shipped" } else { "fs_triangles" },
        ),
    };
    let shipped =
        Some(wgpu::ColorTargetState { format: SHIPPED_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL });
    let targets = match purpose {
        Purpose::Shipped => vec![shipped],
        _ => vec![target.clone(), target],
    };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("user shader"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: vertex,
            entry_point: Some(entry_point),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        primitive,
        depth_stencil,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: fragment,
            entry_point: Some(fragment_entry),
            compilation_options: Default::default(),
            targets: &targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}
