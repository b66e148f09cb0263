//! The probe: the render pipelines' lighting function run by a compute pass over test
//! inputs, for measuring its numerical behaviour.

use std::collections::HashMap;
use std::sync::Mutex;

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use super::{Context, GpuError};
use crate::shading::Specialization;
use crate::uniforms::SceneUniforms;

/// One input: a camera-space position and normal (xyz; w is padding).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ProbeInput {
    /// The shaded point; the view vector is unit(−position).
    pub position: [f32; 4],
    /// The normal, any length.
    pub normal: [f32; 4],
}

impl ProbeInput {
    /// A camera-space position and normal (any length), rounded to f32 as the probe reads
    /// them.
    pub fn at(position: glam::DVec3, normal: glam::DVec3) -> ProbeInput {
        let (p, n) = (position.as_vec3(), normal.as_vec3());
        ProbeInput { position: [p.x, p.y, p.z, 1.0], normal: [n.x, n.y, n.z, 0.0] }
    }
}

/// One output of `shade`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ProbeOutput {
    /// (r, g, b, diffuse factor)
    pub color_diffuse: [f32; 4],
    /// (specular factor, n·l, 0, 0)
    pub specular_n_dot_l: [f32; 4],
}

/// The compute module of `shaders/probe.wgsl` and its pipelines, built once per
/// specialization (terms and light counts) on first use.
pub struct Probe {
    device: wgpu::Device,
    queue: wgpu::Queue,
    module: wgpu::ShaderModule,
    built: Mutex<HashMap<Specialization, wgpu::ComputePipeline>>,
}

impl Probe {
    /// Compiles the probe on a context's device.
    pub fn new(ctx: &Context) -> Result<Probe, GpuError> {
        let device = ctx.device.clone();
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("probe"),
            source: wgpu::ShaderSource::Wgsl(super::probe_source().into()),
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device { what: "the probe pipeline", message: e.to_string() });
        }
        Ok(Probe { device, queue: ctx.queue.clone(), module, built: Mutex::new(HashMap::new()) })
    }

    /// The probe's pipeline for `specialization` (its terms and light counts).
    fn pipeline(&self, specialization: Specialization) -> Result<wgpu::ComputePipeline, GpuError> {
        let mut built = self.built.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(pipeline) = built.get(&specialization) {
            return Ok(pipeline.clone());
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let constants = specialization.constants();
        let pipeline = self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("probe"),
            layout: None,
            module: &self.module,
            entry_point: Some("cs_main"),
            compilation_options: wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() },
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device { what: "the probe pipeline", message: e.to_string() });
        }
        built.insert(specialization, pipeline.clone());
        Ok(pipeline)
    }

    /// Runs `shade` on every input under `uniforms`, every term on and no other lights.
    pub fn run(&self, uniforms: &SceneUniforms, inputs: &[ProbeInput]) -> Result<Vec<ProbeOutput>, GpuError> {
        self.run_specialized(uniforms, Specialization::GENERAL, inputs)
    }

    /// Runs `shade` on every input under `uniforms`, compiled for `specialization` (the
    /// lights the uniforms hold).
    pub fn run_specialized(
        &self,
        uniforms: &SceneUniforms,
        specialization: Specialization,
        inputs: &[ProbeInput],
    ) -> Result<Vec<ProbeOutput>, GpuError> {
        let pipeline = self.pipeline(specialization)?;
        let device = &self.device;
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("probe uniforms"),
            contents: bytemuck::bytes_of(uniforms),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("probe inputs"),
            contents: bytemuck::cast_slice(inputs),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let size = (inputs.len() * std::mem::size_of::<ProbeOutput>()) as u64;
        let output = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe outputs"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let read = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe readback"),
            size,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("probe"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: input.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: output.as_entire_binding() },
            ],
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups((inputs.len() as u32).div_ceil(64), 1, 1);
        }
        encoder.copy_buffer_to_buffer(&output, 0, &read, 0, size);
        self.queue.submit([encoder.finish()]);
        let bytes = super::readback::map_read(device, &read, size, "the probe")?;
        let outputs = bytemuck::pod_collect_to_vec::<u8, ProbeOutput>(&bytes);
        Ok(outputs)
    }
}
