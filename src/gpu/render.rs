//! Rendering a scene with either pipeline into a [`Frame`].

use wgpu::util::DeviceExt;

use super::pipeline::{Pipelines, DEPTH_FORMAT, TARGET_FORMAT};
use super::readback::read_rgba32;
use super::{Context, GpuError};
use crate::frame::Frame;
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::shading::ShadingModel;
use crate::uniforms::SceneUniforms;

/// Both pipelines, built once per device.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: String,
    pipelines: Pipelines,
}

/// A scene and mesh uploaded once, ready to be drawn with either model. Both models draw
/// the same buffers, so their coverage is identical.
pub struct PreparedScene {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    bind_group: wgpu::BindGroup,
    width: u32,
    height: u32,
    background: [f32; 3],
}

impl Renderer {
    /// Compiles both pipelines on the context's device.
    pub fn new(ctx: &Context) -> Result<Renderer, GpuError> {
        let device = ctx.device.clone();
        let pipelines = checked(&device, "the shading pipelines", || Pipelines::new(&device))?;
        Ok(Renderer { device, queue: ctx.queue.clone(), adapter: ctx.report.name.clone(), pipelines })
    }

    /// Uploads the mesh and the scene's uniforms.
    pub fn prepare(&self, scene: &Scene, mesh: &Mesh) -> Result<PreparedScene, GpuError> {
        let limit = self.device.limits().max_texture_dimension_2d;
        let (width, height) = (scene.image.width, scene.image.height);
        if width > limit || height > limit {
            return Err(GpuError::TooLarge {
                what: format!("a {width} × {height} image (width and height)"),
                needed: u64::from(width.max(height)),
                limit: u64::from(limit),
                adapter: self.adapter.clone(),
            });
        }
        let vertex_data: Vec<f32> =
            mesh.positions.iter().zip(&mesh.normals).flat_map(|(p, n)| [p[0], p[1], p[2], n[0], n[1], n[2]]).collect();
        let device = &self.device;
        checked(device, "the scene's buffers", || {
            let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("vertices"),
                contents: bytemuck::cast_slice(&vertex_data),
                usage: wgpu::BufferUsages::VERTEX,
            });
            let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("indices"),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            });
            let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("scene uniforms"),
                contents: bytemuck::bytes_of(&SceneUniforms::from_scene(scene)),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("scene uniforms"),
                layout: &self.pipelines.bind_group_layout,
                entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() }],
            });
            PreparedScene {
                vertices,
                indices,
                index_count: mesh.indices.len() as u32,
                bind_group,
                width,
                height,
                background: scene.image.background.to_vec().as_vec3().to_array(),
            }
        })
    }

    /// Draws a prepared scene with one model and reads both targets back.
    pub fn render(&self, prepared: &PreparedScene, model: ShadingModel) -> Result<Frame, GpuError> {
        let device = &self.device;
        let size = wgpu::Extent3d { width: prepared.width, height: prepared.height, depth_or_array_layers: 1 };
        let texture = |label: &str, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let targets = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let (color, terms, depth) = checked(device, "the render targets", || {
            (
                texture("color", TARGET_FORMAT, targets),
                texture("terms", TARGET_FORMAT, targets),
                texture("depth", DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT),
            )
        })?;
        let views = [&color, &terms, &depth].map(|t| t.create_view(&Default::default()));
        let attachment = |view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                // All-zero bits: 0.0 everywhere and coverage 0.
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        checked(device, "the draw", || {
            let mut encoder =
                device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(model.name()) });
            {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some(model.name()),
                    color_attachments: &[attachment(&views[0]), attachment(&views[1])],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &views[2],
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(self.pipelines.get(model));
                pass.set_bind_group(0, &prepared.bind_group, &[]);
                pass.set_vertex_buffer(0, prepared.vertices.slice(..));
                pass.set_index_buffer(prepared.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..prepared.index_count, 0, 0..1);
            }
            self.queue.submit([encoder.finish()]);
        })?;
        let mut color = read_rgba32(device, &self.queue, &color, &self.adapter)?;
        let terms = read_rgba32(device, &self.queue, &terms, &self.adapter)?;
        let [r, g, b] = prepared.background;
        for c in &mut color {
            if c[3] <= 0.5 {
                *c = [r, g, b, 0.0];
            }
        }
        let frame = Frame { width: prepared.width, height: prepared.height, color, terms: Some(terms) };
        Ok(frame)
    }

    /// Uploads and draws in one step.
    pub fn render_scene(&self, scene: &Scene, mesh: &Mesh, model: ShadingModel) -> Result<Frame, GpuError> {
        self.render(&self.prepare(scene, mesh)?, model)
    }
}

/// Runs `f` inside validation and out-of-memory error scopes, so a rejected allocation or
/// command becomes an error instead of wgpu's default panic.
fn checked<T>(device: &wgpu::Device, what: &'static str, f: impl FnOnce() -> T) -> Result<T, GpuError> {
    let memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let value = f();
    let errors = pollster::block_on(async { (validation.pop().await, memory.pop().await) });
    match errors {
        (Some(e), _) | (None, Some(e)) => Err(GpuError::Device { what, message: e.to_string() }),
        (None, None) => Ok(value),
    }
}
