//! Finding an adapter and opening a device.
//!
//! Headless machines have no GPU; Mesa's software rasterisers stand in:
//! lavapipe through Vulkan (Debian package `mesa-vulkan-drivers`) or
//! llvmpipe through OpenGL/EGL. Every backend wgpu was built with is tried,
//! first for a hardware adapter, then for a fallback (software) one. The
//! environment variables `WGPU_BACKEND` (e.g. `vulkan`, `gl`) and
//! `WGPU_POWER_PREF` narrow the choice, as in every wgpu program.

use std::sync::Arc;

use super::RenderError;

/// What adapter a [`GpuContext`] runs on, for logs and reports.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AdapterSummary {
    /// Adapter name, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub name: String,
    /// Backend, e.g. "Vulkan" or "Gl".
    pub backend: String,
    /// Device type, e.g. "Cpu" or "DiscreteGpu".
    pub device_type: String,
    /// Driver name and version as reported.
    pub driver: String,
}

impl std::fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({}, {}, driver {})",
            self.name, self.backend, self.device_type, self.driver
        )
    }
}

impl From<&wgpu::AdapterInfo> for AdapterSummary {
    fn from(info: &wgpu::AdapterInfo) -> Self {
        Self {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver: format!("{} {}", info.driver, info.driver_info)
                .trim()
                .to_string(),
        }
    }
}

/// An adapter with its device and queue.
pub struct GpuContext {
    /// The instance the adapter came from (a window surface must be made
    /// from the same instance).
    pub instance: wgpu::Instance,
    /// The chosen adapter.
    pub adapter: wgpu::Adapter,
    /// Logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter is.
    pub summary: AdapterSummary,
}

impl GpuContext {
    /// Opens a device without a window, on any backend (see the module
    /// docs for the order and the environment variables).
    pub fn headless() -> Result<Self, RenderError> {
        pollster::block_on(Self::headless_async())
    }

    /// Async form of [`GpuContext::headless`].
    pub async fn headless_async() -> Result<Self, RenderError> {
        let desc = wgpu::InstanceDescriptor {
            backends: wgpu::Backends::all(),
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        }
        .with_env();
        let backends = desc.backends;
        if backends.is_empty() {
            // wgpu reads an unknown name as no backend at all.
            return Err(RenderError::UnknownBackend {
                given: std::env::var("WGPU_BACKEND").unwrap_or_default(),
            });
        }
        let instance = wgpu::Instance::new(desc);
        let power_preference =
            wgpu::PowerPreference::from_env().unwrap_or(wgpu::PowerPreference::HighPerformance);
        let mut errors = Vec::new();
        let mut found = None;
        for force_fallback_adapter in [false, true] {
            let options = wgpu::RequestAdapterOptions {
                power_preference,
                force_fallback_adapter,
                compatible_surface: None,
                apply_limit_buckets: false,
            };
            match instance.request_adapter(&options).await {
                Ok(adapter) => {
                    found = Some(adapter);
                    break;
                }
                Err(e) => errors.push(format!("fallback={force_fallback_adapter}: {e}")),
            }
        }
        let Some(adapter) = found else {
            return Err(RenderError::NoAdapter {
                backends: format!("{backends:?}"),
                tried: errors.join("; "),
            });
        };
        Self::from_adapter(instance, adapter).await
    }

    /// Opens a device on the given adapter with the adapter's own limits
    /// (so large PNGs are possible where the adapter allows them).
    pub async fn from_adapter(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
    ) -> Result<Self, RenderError> {
        let info = adapter.get_info();
        let summary = AdapterSummary::from(&info);
        log::info!("render adapter: {summary}");
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("myofatigue"),
                required_features: wgpu::Features::empty(),
                required_limits: adapter.limits(),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| RenderError::Device(e.to_string()))?;
        // Errors outside an error scope would otherwise abort the process;
        // the renderer wraps its work in scopes, so only log stragglers.
        device.on_uncaptured_error(Arc::new(|e| log::error!("wgpu: {e}")));
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
            summary,
        })
    }

    /// The largest sample count up to `requested` (1, 2, 4, 8, 16) that
    /// both `color` and the depth format support as render targets.
    pub fn sample_count(&self, color: wgpu::TextureFormat, requested: u32) -> u32 {
        let c = self.adapter.get_texture_format_features(color).flags;
        let d = self
            .adapter
            .get_texture_format_features(super::uniforms::DEPTH_FORMAT)
            .flags;
        [16, 8, 4, 2]
            .into_iter()
            .filter(|&n| n <= requested)
            .find(|&n| c.sample_count_supported(n) && d.sample_count_supported(n))
            .unwrap_or(1)
    }
}
