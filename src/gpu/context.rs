//! A headless wgpu device, chosen by wgpu's environment variables.

use serde::{Deserialize, Serialize};

use super::GpuError;

/// The adapter a report was rendered on.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdapterReport {
    /// Adapter name, e.g. `llvmpipe (LLVM 15.0.6, 256 bits)`.
    pub name: String,
    /// Backend: `vulkan` or `gl`.
    pub backend: String,
    /// Driver name.
    pub driver: String,
    /// Driver version details.
    pub driver_info: String,
    /// `Cpu`, `DiscreteGpu`, `IntegratedGpu`, `VirtualGpu` or `Other`.
    pub device_type: String,
}

/// A device and queue owned by the caller; every render borrows it.
pub struct Context {
    /// The adapter the device came from.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter is, for reports.
    pub report: AdapterReport,
}

impl Context {
    /// Opens the adapter wgpu picks from `WGPU_BACKEND`, `WGPU_ADAPTER_NAME` and
    /// `WGPU_POWER_PREF`, with the adapter's own limits so images may be as large as it
    /// allows.
    pub fn new() -> Result<Context, GpuError> {
        pollster::block_on(Self::new_async())
    }

    async fn new_async() -> Result<Context, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = wgpu::util::initialize_adapter_from_env_or_default(&instance, None)
            .await
            .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let report = AdapterReport {
            name: info.name.clone(),
            backend: info.backend.to_str().to_owned(),
            driver: info.driver.clone(),
            driver_info: info.driver_info.clone(),
            device_type: format!("{:?}", info.device_type),
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("shading-study"),
                // Costs are measured where the adapter can: Vulkan has both, GL neither.
                required_features: adapter.features()
                    & (wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::PIPELINE_STATISTICS_QUERY),
                required_limits: adapter.limits(),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::RequestDevice { adapter: info.name.clone(), message: e.to_string() })?;
        Ok(Context { adapter, device, queue, report })
    }

    /// Whether the adapter is a CPU implementation (lavapipe, llvmpipe), whose textures
    /// live in host memory.
    pub fn is_cpu(&self) -> bool {
        self.adapter.get_info().device_type == wgpu::DeviceType::Cpu
    }

    /// The largest image width or height this device renders.
    pub fn max_image_dimension(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }
}
