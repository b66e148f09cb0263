//! Rendering a scene with either pipeline into a [`Frame`], and measuring what a pass
//! costs.

use wgpu::util::DeviceExt;

use super::cost::{PassCost, PipelineStatistics, QueryReadback, Timing};
use super::pipeline::{PipelineKind, Pipelines, SpecializeBy, DEPTH_FORMAT, IDS_FORMAT, SHIPPED_FORMAT, TARGET_FORMAT};
use super::readback::{read_r32, read_rgba32, read_rgba8};
use super::{Context, GpuError};
use crate::frame::Frame;
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::shading::{ShadingModel, Specialization};
use crate::uniforms::SceneUniforms;

/// Both pipelines, built once per device (specializations on first use).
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
    vertex_count: u32,
    /// Each object's triangles, its uniforms (its own material and placement) and the
    /// terms its material requires.
    parts: Vec<(std::ops::Range<u32>, wgpu::BindGroup, Specialization)>,
    width: u32,
    height: u32,
    background: [f32; 3],
    /// The terms the scene requires; [`Renderer::render`] uses pipelines built for them.
    pub specialization: Specialization,
}

/// The most bytes a band's instrumented targets take: on a CPU adapter "GPU memory" is
/// host memory, so a large frame is drawn in bands of rows rather than at once.
const BAND_TARGET_BYTES: u64 = 32 << 20;
/// Colour and terms (two Rgba32Uint) and depth (Depth32Float).
const INSTRUMENTED_BYTES_PER_PIXEL: u64 = 36;

/// The attachments of a pass: the colour targets of its pipeline kind, then depth.
struct Targets {
    kind: PipelineKind,
    /// The frame's rows these targets hold: all of them, or a band.
    rows: std::ops::Range<u32>,
    colors: Vec<wgpu::Texture>,
    color_views: Vec<wgpu::TextureView>,
    depth_view: wgpu::TextureView,
}

impl PreparedScene {
    /// The frame's width and height in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
}

impl Renderer {
    /// Compiles both shader modules on the context's device.
    pub fn new(ctx: &Context) -> Result<Renderer, GpuError> {
        Renderer::specializing_by(ctx, SpecializeBy::OverrideConstants)
    }

    /// A renderer whose pipelines are specialized `by` override constants (what
    /// [`Renderer::new`] gives) or by generated shader variants.
    pub fn specializing_by(ctx: &Context, by: SpecializeBy) -> Result<Renderer, GpuError> {
        let device = ctx.device.clone();
        let pipelines = checked(&device, "the shading pipelines", || Pipelines::new(&device, by))?;
        let renderer = Renderer { device, queue: ctx.queue.clone(), adapter: ctx.report.name.clone(), pipelines };
        // Build the general pipelines now, so shader errors surface here.
        for model in ShadingModel::ALL {
            checked(&renderer.device, "the shading pipelines", || {
                renderer.pipelines.get(&renderer.device, model, PipelineKind::Instrumented, Specialization::GENERAL)
            })?;
        }
        Ok(renderer)
    }

    /// Builds both models' instrumented and shipped pipelines for `specialization` now
    /// rather than on first use: what building a scene's pipelines costs.
    pub fn build_pipelines(&self, specialization: Specialization) -> Result<(), GpuError> {
        checked(&self.device, "the shading pipelines", || {
            for model in ShadingModel::ALL {
                for kind in [PipelineKind::Instrumented, PipelineKind::Shipped] {
                    self.pipelines.get(&self.device, model, kind, specialization);
                }
            }
        })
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
        let ranges = mesh.part_ranges();
        if ranges.len() != scene.object_count() {
            return Err(GpuError::Device {
                what: "the scene's buffers",
                message: format!("the mesh has {} objects but the scene {}", ranges.len(), scene.object_count()),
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
            let parts = ranges
                .iter()
                .enumerate()
                .map(|(k, range)| {
                    let own = if scene.objects.is_empty() { scene.clone() } else { scene.object_scene(k) };
                    let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("scene uniforms"),
                        contents: bytemuck::bytes_of(&SceneUniforms::from_scene(&own)),
                        usage: wgpu::BufferUsages::UNIFORM,
                    });
                    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("scene uniforms"),
                        layout: &self.pipelines.bind_group_layout,
                        entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() }],
                    });
                    (range.clone(), bind_group, Specialization::for_scene(&own))
                })
                .collect();
            PreparedScene {
                vertices,
                indices,
                index_count: mesh.indices.len() as u32,
                vertex_count: mesh.positions.len() as u32,
                parts,
                width,
                height,
                background: scene.image.background.to_vec().as_vec3().to_array(),
                specialization: Specialization::for_scene(scene),
            }
        })
    }

    fn targets(
        &self,
        prepared: &PreparedScene,
        kind: PipelineKind,
        rows: std::ops::Range<u32>,
    ) -> Result<Targets, GpuError> {
        let device = &self.device;
        let size = wgpu::Extent3d { width: prepared.width, height: rows.len() as u32, depth_or_array_layers: 1 };
        let texture = |label: &str, format, usage| target_texture(device, label, size, format, usage);
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        checked(device, "the render targets", || {
            let colors: Vec<wgpu::Texture> = match kind {
                PipelineKind::Instrumented => {
                    vec![texture("color", TARGET_FORMAT, usage), texture("terms", TARGET_FORMAT, usage)]
                }
                PipelineKind::Shipped => vec![texture("output", SHIPPED_FORMAT, usage)],
                PipelineKind::TriangleIds => vec![texture("triangle ids", IDS_FORMAT, usage)],
            };
            let depth = texture("depth", DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT);
            let color_views = colors.iter().map(|t| t.create_view(&Default::default())).collect();
            Targets { kind, rows, colors, color_views, depth_view: depth.create_view(&Default::default()) }
        })
    }

    /// Records one pass, optionally bracketed by timestamps (indices 2k, 2k + 1) and
    /// counted by pipeline-statistics query k.
    fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        prepared: &PreparedScene,
        pipelines: &[wgpu::RenderPipeline],
        queries: Option<(&QueryReadback, u32)>,
    ) {
        let clear = match targets.kind {
            // All-zero bits: 0.0 everywhere and coverage 0; no triangle.
            PipelineKind::Instrumented | PipelineKind::TriangleIds => wgpu::Color::TRANSPARENT,
            PipelineKind::Shipped => {
                let [r, g, b] = prepared.background.map(f64::from);
                wgpu::Color { r, g, b, a: 1.0 }
            }
        };
        let attachment = |view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store },
            })
        };
        let color_attachments: Vec<_> = targets.color_views.iter().map(attachment).collect();
        let timestamps = queries.and_then(|(q, k)| q.timestamp_writes(k));
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shading"),
            color_attachments: &color_attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth_view,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if targets.rows != (0..prepared.height) {
            // The whole frame's viewport, shifted up so that the band's rows land on the
            // targets: every pixel is rasterized where the whole frame puts it.
            let top = -(targets.rows.start as f32);
            pass.set_viewport(0.0, top, prepared.width as f32, prepared.height as f32, 0.0, 1.0);
        }
        let statistics = queries.and_then(|(q, k)| q.statistics.as_ref().map(|set| (set, k)));
        if let Some((set, k)) = statistics {
            pass.begin_pipeline_statistics_query(set, k);
        }
        pass.set_vertex_buffer(0, prepared.vertices.slice(..));
        pass.set_index_buffer(prepared.indices.slice(..), wgpu::IndexFormat::Uint32);
        // One pipeline for every object, or one each (a shading plan).
        for (k, (range, bind_group, _)) in prepared.parts.iter().enumerate() {
            pass.set_pipeline(&pipelines[k]);
            pass.set_bind_group(0, bind_group, &[]);
            pass.draw_indexed(3 * range.start..3 * range.end, 0, 0..1);
        }
        if statistics.is_some() {
            pass.end_pipeline_statistics_query();
        }
    }

    /// Draws a prepared scene with one model (specialized to the scene) and reads both
    /// targets back.
    pub fn render(&self, prepared: &PreparedScene, model: ShadingModel) -> Result<Frame, GpuError> {
        self.render_specialized(prepared, model, prepared.specialization)
    }

    /// Draws with a chosen specialization, e.g. [`Specialization::GENERAL`] to compare.
    pub fn render_specialized(
        &self,
        prepared: &PreparedScene,
        model: ShadingModel,
        specialization: Specialization,
    ) -> Result<Frame, GpuError> {
        Ok(self.render_timed(prepared, model, specialization)?.0)
    }

    /// [`Renderer::render_specialized`], also returning how long the readback took (from
    /// the draw's completion to the frame in memory).
    pub fn render_timed(
        &self,
        prepared: &PreparedScene,
        model: ShadingModel,
        specialization: Specialization,
    ) -> Result<(Frame, std::time::Duration), GpuError> {
        self.render_parts(prepared, &[model], specialization)
    }

    /// Draws each object with its own model (`models[k]` for object k: a shading plan)
    /// into the instrumented targets.
    pub fn render_plan(&self, prepared: &PreparedScene, models: &[ShadingModel]) -> Result<Frame, GpuError> {
        Ok(self.render_parts(prepared, models, prepared.specialization)?.0)
    }

    fn render_parts(
        &self,
        prepared: &PreparedScene,
        models: &[ShadingModel],
        specialization: Specialization,
    ) -> Result<(Frame, std::time::Duration), GpuError> {
        let bands = self.bands(prepared);
        if let [whole] = &bands[..] {
            return self.render_rows(prepared, models, specialization, whole.clone());
        }
        let pixels = prepared.width as usize * prepared.height as usize;
        let (mut color, mut terms) = (Vec::with_capacity(pixels), Vec::with_capacity(pixels));
        let mut readback = std::time::Duration::ZERO;
        for rows in bands {
            let (band, took) = self.render_rows(prepared, models, specialization, rows)?;
            color.extend_from_slice(&band.color);
            terms.extend_from_slice(band.terms.as_deref().unwrap_or_default());
            readback += took;
        }
        Ok((Frame { width: prepared.width, height: prepared.height, color, terms: Some(terms) }, readback))
    }

    /// The bands of rows a frame of `prepared` is drawn in, top to bottom: the whole frame
    /// when its instrumented targets fit 32 MiB, else bands that do. A
    /// band's pixels differ from a whole-frame draw's in the floats' low bits (the
    /// rasterizer clips triangles at the band's edges and interpolates from another
    /// origin); a frame that fits is drawn as it always was.
    pub fn bands(&self, prepared: &PreparedScene) -> Vec<std::ops::Range<u32>> {
        let row_bytes = u64::from(prepared.width) * INSTRUMENTED_BYTES_PER_PIXEL;
        let rows = (BAND_TARGET_BYTES / row_bytes.max(1)).clamp(1, u64::from(prepared.height.max(1))) as u32;
        (0..prepared.height.div_ceil(rows)).map(|k| k * rows..((k + 1) * rows).min(prepared.height)).collect()
    }

    /// Draws rows `rows` (within `0..height`, not empty) of the frame alone, as the whole
    /// frame's viewport places them, into targets of the band's size.
    pub fn render_rows(
        &self,
        prepared: &PreparedScene,
        models: &[ShadingModel],
        specialization: Specialization,
        rows: std::ops::Range<u32>,
    ) -> Result<(Frame, std::time::Duration), GpuError> {
        let height = rows.len() as u32;
        let targets = self.draw(prepared, models, PipelineKind::Instrumented, specialization, rows)?;
        let readback = std::time::Instant::now();
        let mut color = read_rgba32(&self.device, &self.queue, &targets.colors[0], &self.adapter)?;
        let terms = read_rgba32(&self.device, &self.queue, &targets.colors[1], &self.adapter)?;
        let [r, g, b] = prepared.background;
        for c in &mut color {
            if c[3] <= 0.5 {
                *c = [r, g, b, 0.0];
            }
        }
        let frame = Frame { width: prepared.width, height, color, terms: Some(terms) };
        Ok((frame, readback.elapsed()))
    }

    /// Draws with the pipeline a user would ship (one 8-bit colour target, specialized to
    /// the scene) and reads its output back: RGBA, row-major, the background where nothing
    /// is drawn.
    pub fn render_shipped(&self, prepared: &PreparedScene, model: ShadingModel) -> Result<Vec<[u8; 4]>, GpuError> {
        let targets =
            self.draw(prepared, &[model], PipelineKind::Shipped, prepared.specialization, 0..prepared.height)?;
        read_rgba8(&self.device, &self.queue, &targets.colors[0], &self.adapter)
    }

    /// Which triangle of `mesh` each pixel of `scene` shows: triangle index + 1, 0 where
    /// nothing is drawn; row-major, as frames are. Drawn with the shading pipelines'
    /// geometry, depth test and culling, from a de-indexed copy of the mesh.
    pub fn triangle_ids(&self, scene: &Scene, mesh: &Mesh) -> Result<Vec<u32>, GpuError> {
        let prepared = self.prepare(scene, &mesh.deindexed())?;
        let targets = self.draw(
            &prepared,
            &[ShadingModel::Gouraud],
            PipelineKind::TriangleIds,
            Specialization::GENERAL,
            0..prepared.height,
        )?;
        read_r32(&self.device, &self.queue, &targets.colors[0], &self.adapter)
    }

    /// Each object's pipeline: its model (`models[k]`, or the one model for all) with the
    /// terms its own material requires, unless a specialization other than the scene's is
    /// asked for, which every object then uses.
    fn part_pipelines(
        &self,
        prepared: &PreparedScene,
        models: &[ShadingModel],
        kind: PipelineKind,
        specialization: Specialization,
    ) -> Vec<wgpu::RenderPipeline> {
        prepared
            .parts
            .iter()
            .enumerate()
            .map(|(k, (_, _, own))| {
                let chosen = if specialization == prepared.specialization { *own } else { specialization };
                self.pipelines.get(&self.device, models[k.min(models.len() - 1)], kind, chosen)
            })
            .collect()
    }

    /// One pass into fresh targets, waited for.
    fn draw(
        &self,
        prepared: &PreparedScene,
        models: &[ShadingModel],
        kind: PipelineKind,
        specialization: Specialization,
        rows: std::ops::Range<u32>,
    ) -> Result<Targets, GpuError> {
        let device = &self.device;
        let targets = self.targets(prepared, kind, rows)?;
        checked(device, "the draw", || {
            let pipelines = self.part_pipelines(prepared, models, kind, specialization);
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("draw") });
            self.encode_pass(&mut encoder, &targets, prepared, &pipelines, None);
            self.queue.submit([encoder.finish()]);
        })?;
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device { what: "the draw", message: e.to_string() })?;
        Ok(targets)
    }

    /// Uploads and draws in one step.
    pub fn render_scene(&self, scene: &Scene, mesh: &Mesh, model: ShadingModel) -> Result<Frame, GpuError> {
        self.render(&self.prepare(scene, mesh)?, model)
    }

    /// What one pass of `model` costs as a user would pay it, on the shipped pipeline (one
    /// 8-bit target, specialized to the scene): after two warm-up passes, `repetitions`
    /// passes with GPU timestamps around each and pipeline statistics, where the adapter
    /// supports them.
    pub fn measure(
        &self,
        prepared: &PreparedScene,
        model: ShadingModel,
        repetitions: u32,
    ) -> Result<PassCost, GpuError> {
        let mut measured = self.measure_interleaved(&[(prepared, model)], repetitions)?;
        Ok(measured.costs.remove(0))
    }

    /// Several passes measured together, their repetitions interleaved (A B C A B C …) so
    /// that drift of the machine during the measurement hits them alike: each pass warmed
    /// up twice, then `rounds` rounds of every pass once, in one submission.
    pub fn measure_interleaved(
        &self,
        passes: &[(&PreparedScene, ShadingModel)],
        rounds: u32,
    ) -> Result<Interleaved, GpuError> {
        let plans: Vec<(&PreparedScene, Vec<ShadingModel>)> = passes.iter().map(|&(p, m)| (p, vec![m])).collect();
        self.measure_plans(&plans, rounds)
    }

    /// [`Renderer::measure_interleaved`] for passes that draw each object with its own
    /// model (`models[k]` for object k; one model for all). A pass's cost carries its first
    /// object's model.
    pub fn measure_plans(
        &self,
        passes: &[(&PreparedScene, Vec<ShadingModel>)],
        rounds: u32,
    ) -> Result<Interleaved, GpuError> {
        let rounds = rounds.max(1);
        let n = passes.len() as u32;
        let device = &self.device;
        let mut encoded = Vec::with_capacity(passes.len());
        for (prepared, models) in passes {
            let targets = self.targets(prepared, PipelineKind::Shipped, 0..prepared.height)?;
            let pipelines = self.part_pipelines(prepared, models, PipelineKind::Shipped, prepared.specialization);
            encoded.push((*prepared, targets, pipelines));
        }
        let queries = QueryReadback::new(device, n * rounds);
        checked(device, "the measured passes", || {
            let mut warm_up = device.create_command_encoder(&Default::default());
            for (prepared, targets, pipeline) in &encoded {
                for _ in 0..2 {
                    self.encode_pass(&mut warm_up, targets, prepared, pipeline, None);
                }
            }
            self.queue.submit([warm_up.finish()]);
            let mut encoder = device.create_command_encoder(&Default::default());
            for round in 0..rounds {
                for (k, (prepared, targets, pipeline)) in encoded.iter().enumerate() {
                    self.encode_pass(&mut encoder, targets, prepared, pipeline, Some((&queries, round * n + k as u32)));
                }
            }
            queries.resolve(&mut encoder);
            self.queue.submit([encoder.finish()]);
        })?;
        let (timestamps, statistics) = queries.read(device)?;
        let period_ns = f64::from(self.queue.get_timestamp_period());
        // Slot s holds pass s mod n: its begin and end ticks.
        let slots: Option<Vec<(u64, f64)>> = timestamps.map(|ticks| {
            ticks.chunks_exact(2).map(|t| (t[0], t[1].saturating_sub(t[0]) as f64 * period_ns / 1e6)).collect()
        });
        let mut costs = Vec::with_capacity(passes.len());
        for (k, (prepared, models)) in passes.iter().enumerate() {
            let model = models.first().copied().unwrap_or(ShadingModel::Gouraud);
            let millis = slots.as_ref().map(|slots| {
                let own: Vec<f64> = slots.iter().skip(k).step_by(passes.len()).map(|s| s.1).collect();
                Timing::of(&own)
            });
            // Every round of a pass counts the same: its first round's counts stand for all.
            let stats = statistics.as_ref().map(|slots| PipelineStatistics {
                vertex_shader_invocations: slots[k][0],
                clipper_primitives_out: slots[k][1],
                fragment_shader_invocations: slots[k][2],
            });
            costs.push(PassCost::new(model, prepared.vertex_count, prepared.index_count / 3, millis, stats));
        }
        let order = slots.map_or_else(Vec::new, |slots| {
            let mut by_start: Vec<(u64, usize)> =
                slots.iter().enumerate().map(|(s, &(begin, _))| (begin, s % passes.len())).collect();
            by_start.sort_by_key(|&(begin, s)| (begin, s));
            by_start.into_iter().map(|(_, pass)| pass).collect()
        });
        Ok(Interleaved { costs, order })
    }
}

/// Passes measured with their repetitions interleaved.
#[derive(Debug, Clone, PartialEq)]
pub struct Interleaved {
    /// Each pass's cost, in the order given.
    pub costs: Vec<PassCost>,
    /// Which pass ran at each measured position, in the order the GPU's begin timestamps
    /// put them; empty without timestamps.
    pub order: Vec<usize>,
}

/// Runs `f` inside validation and out-of-memory error scopes, so a rejected allocation or
/// command becomes an error instead of wgpu's default panic.
pub(super) fn checked<T>(device: &wgpu::Device, what: &'static str, f: impl FnOnce() -> T) -> Result<T, GpuError> {
    let memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let value = f();
    let errors = pollster::block_on(async { (validation.pop().await, memory.pop().await) });
    match errors {
        // wgpu's messages span lines ("Caused by: …"): one line reads better after "Error:".
        (Some(e), _) | (None, Some(e)) => {
            Err(GpuError::Device { what, message: e.to_string().split_whitespace().collect::<Vec<_>>().join(" ") })
        }
        (None, None) => Ok(value),
    }
}

/// A 2D texture of one mip level and one sample: what every pass draws into.
pub(crate) fn target_texture(
    device: &wgpu::Device,
    label: &str,
    size: wgpu::Extent3d,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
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
}
