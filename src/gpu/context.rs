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

impl AdapterReport {
    /// What `info` says of its adapter.
    pub fn of(info: &wgpu::AdapterInfo) -> AdapterReport {
        AdapterReport {
            name: info.name.clone(),
            backend: info.backend.to_str().to_owned(),
            driver: info.driver.clone(),
            driver_info: info.driver_info.clone(),
            device_type: format!("{:?}", info.device_type),
        }
    }
}

/// A device and queue owned by the caller; every render borrows it.
pub struct Context {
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
        check_backend_variable().await?;
        check_power_variable()?;
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = match std::env::var("WGPU_ADAPTER_NAME") {
            // wgpu's own helper panics when the name matches nothing.
            Ok(wanted) => {
                let adapters = instance.enumerate_adapters(wgpu::Backends::all()).await;
                let lower = wanted.to_lowercase();
                let names = adapter_names(&adapters);
                adapters.into_iter().find(|a| a.get_info().name.to_lowercase().contains(&lower)).ok_or_else(|| {
                    GpuError::BadEnvironment {
                        variable: "WGPU_ADAPTER_NAME",
                        value: wanted,
                        message: format!(
                            "matches none of the adapters here ({}); unset it or give part of one of their names",
                            if names.is_empty() { "there are none".to_owned() } else { names }
                        ),
                    }
                })?
            }
            Err(_) => instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
                    ..Default::default()
                })
                .await
                .map_err(|e| GpuError::NoAdapter(e.to_string()))?,
        };
        let info = adapter.get_info();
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
        Ok(Context::from_device(device, queue))
    }

    /// The study on a device the caller already has, as a wgpu application or test
    /// harness owns its own: the passes render there, with GPU times and invocation
    /// counts where the device was created with `TIMESTAMP_QUERY` and
    /// `PIPELINE_STATISTICS_QUERY`, and an image as large as its limits allow.
    ///
    /// ```no_run
    /// # async fn example(adapter: wgpu::Adapter) -> Result<(), Box<dyn std::error::Error>> {
    /// let (device, queue) = adapter.request_device(&wgpu::DeviceDescriptor::default()).await?;
    /// let ctx = shading_study::Context::from_device(device, queue);
    /// let renderer = shading_study::Renderer::new(&ctx)?;
    /// # Ok(()) }
    /// ```
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue) -> Context {
        let report = AdapterReport::of(&device.adapter_info());
        Context { device, queue, report }
    }

    /// Whether the adapter is a CPU implementation (lavapipe, llvmpipe), whose textures
    /// live in host memory.
    pub fn is_cpu(&self) -> bool {
        self.device.adapter_info().device_type == wgpu::DeviceType::Cpu
    }

    /// The largest image width or height this device renders.
    pub fn max_image_dimension(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }
}

/// The backends this build can use, by the names `WGPU_BACKEND` takes.
const BUILT_BACKENDS: [(&str, wgpu::Backends); 2] = [("vulkan", wgpu::Backends::VULKAN), ("gl", wgpu::Backends::GL)];

/// "llvmpipe (…) on vulkan, llvmpipe (…) on gl".
fn adapter_names(adapters: &[wgpu::Adapter]) -> String {
    let names: Vec<String> =
        adapters.iter().map(|a| a.get_info()).map(|i| format!("{} on {}", i.name, i.backend.to_str())).collect();
    names.join(", ")
}

/// Rejects a `WGPU_BACKEND` naming no backend this build has (wgpu would ignore the name
/// and then find no adapter), saying which backends have an adapter here.
async fn check_backend_variable() -> Result<(), GpuError> {
    let Ok(value) = std::env::var("WGPU_BACKEND") else { return Ok(()) };
    let known = |part: &str| match part {
        "vulkan" | "vk" => Some(true),
        "opengl" | "gles" | "gl" => Some(true),
        "dx12" | "d3d12" | "metal" | "mtl" | "webgpu" | "noop" => Some(false),
        _ => None,
    };
    let parts: Vec<String> = value.to_lowercase().split(',').map(|p| p.trim().to_owned()).collect();
    let Some(bad) = parts.iter().find(|p| known(p) != Some(true)) else { return Ok(()) };
    let mut present = Vec::new();
    for (_, backends) in BUILT_BACKENDS {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        present.extend(instance.enumerate_adapters(backends).await);
    }
    let here = if present.is_empty() { "no adapter on either".to_owned() } else { adapter_names(&present) };
    let what = if known(bad) == Some(false) { "is not built into shading-study" } else { "is not a backend" };
    Err(GpuError::BadEnvironment {
        variable: "WGPU_BACKEND",
        value,
        message: format!("`{bad}` {what}; use vulkan or gl (here: {here}), or unset it"),
    })
}

/// Rejects a `WGPU_POWER_PREF` wgpu would silently ignore.
fn check_power_variable() -> Result<(), GpuError> {
    match std::env::var("WGPU_POWER_PREF") {
        Ok(value) if wgpu::PowerPreference::from_env().is_none() && !value.trim().is_empty() => {
            Err(GpuError::BadEnvironment {
                variable: "WGPU_POWER_PREF",
                value,
                message: "is not a power preference; use low, high or none, or unset it".to_owned(),
            })
        }
        _ => Ok(()),
    }
}

/// Mesa's drivers probe for a Wayland display and, where `XDG_RUNTIME_DIR` is unset or not
/// an absolute path, print "error: XDG_RUNTIME_DIR is invalid…" — harmless for a headless
/// program, and the first thing a user would read. A private runtime folder for this process
/// (owner-only, removed when the returned value drops) gives the probe what it looks for.
/// Call it first thing in a program's `main`, before any thread starts; a library never
/// sets the environment behind its caller's back.
pub fn private_runtime_dir() -> Option<tempfile::TempDir> {
    let usable = std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_absolute());
    if usable {
        return None;
    }
    let dir = tempfile::Builder::new().prefix("shading-study-runtime-").tempdir().ok()?;
    // Set before any thread starts: nothing else reads the environment concurrently.
    std::env::set_var("XDG_RUNTIME_DIR", dir.path());
    Some(dir)
}
