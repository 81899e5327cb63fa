//! The GPU: wgpu device and adapter selection, pipelines built once per
//! device, buffers reused across calls, and the kernels of `shaders/`.
//!
//! Every kernel has a CPU mirror in [`mirror`] with the same name that reads
//! and writes the same bytes.

pub mod detect;
pub mod forward_kinematics;
pub mod likelihood;
pub mod mirror;
pub mod shaders;

use crate::error::{Error, Result};

/// A wgpu device and queue on one adapter.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter_info: wgpu::AdapterInfo,
}

impl GpuContext {
    /// Opens the first Vulkan adapter, or with `WGPU_ADAPTER_NAME` set the
    /// first whose name contains it (case-insensitive). Requests wgpu's
    /// default limits, which every kernel is designed within.
    pub fn new() -> Result<GpuContext> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::VULKAN,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::VULKAN));
        let wanted = std::env::var("WGPU_ADAPTER_NAME").ok().map(|s| s.to_lowercase());
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        let adapter = match &wanted {
            Some(w) => {
                adapters.into_iter().find(|a| a.get_info().name.to_lowercase().contains(w)).ok_or_else(|| {
                    Error::Gpu(format!("no adapter named like WGPU_ADAPTER_NAME='{w}' (found: {})", list(&names)))
                })?
            }
            None => {
                // Prefer a real GPU over a software one when both exist.
                let mut adapters = adapters;
                adapters.sort_by_key(|a| match a.get_info().device_type {
                    wgpu::DeviceType::DiscreteGpu => 0,
                    wgpu::DeviceType::IntegratedGpu => 1,
                    wgpu::DeviceType::VirtualGpu => 2,
                    wgpu::DeviceType::Cpu => 3,
                    wgpu::DeviceType::Other => 4,
                });
                adapters.into_iter().next().ok_or_else(|| Error::Gpu("no Vulkan adapter found".into()))?
            }
        };
        let adapter_info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("sillywalk"),
            required_limits: wgpu::Limits::default(),
            ..Default::default()
        }))
        .map_err(|e| Error::Gpu(format!("{}: cannot open the device: {e}", adapter_info.name)))?;
        Ok(GpuContext { device, queue, adapter_info })
    }

    /// The adapter's name.
    pub fn adapter_name(&self) -> &str {
        &self.adapter_info.name
    }

    /// Runs `f` inside validation and out-of-memory error scopes and turns
    /// any error they catch into the library's error.
    pub fn scoped<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T> {
        scoped_on(&self.device, what, f)
    }
}

/// [`GpuContext::scoped`] on a device handle.
pub fn scoped_on<T>(device: &wgpu::Device, what: &str, f: impl FnOnce() -> T) -> Result<T> {
    let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let out = f();
    let v = pollster::block_on(validation.pop());
    let o = pollster::block_on(oom.pop());
    match v.or(o) {
        Some(e) => Err(Error::Gpu(format!("{what}: {e}"))),
        None => Ok(out),
    }
}

fn list(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// Builds a kernel's compute pipeline (entry point `main`, one bind group)
/// from a `shaders/` file, with override `constants`. The bind group's
/// layout is the one naga derives from the shader's own `@binding`
/// declarations (`layout: None`), so the host never restates which binding
/// is a uniform and which a read-only or writable storage buffer. Call
/// inside an error scope.
pub fn compute_pipeline(
    dev: &wgpu::Device,
    name: &str,
    constants: &[(&str, f64)],
) -> Result<(wgpu::ComputePipeline, wgpu::BindGroupLayout)> {
    let src = shaders::source(name)?;
    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    let pipeline = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(name),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
        cache: None,
    });
    let layout = pipeline.get_bind_group_layout(0);
    Ok((pipeline, layout))
}

/// For tests and benchmarks: the GPU, or `None` after printing that the
/// caller skipped; with `SILLYWALK_REQUIRE_GPU=1` a missing GPU panics
/// instead, so that CI fails rather than skips.
pub fn context_or_skip() -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(c) => Some(c),
        Err(e) if gpu_required() => panic!("SILLYWALK_REQUIRE_GPU=1 but no GPU: {e}"),
        Err(e) => {
            // Straight to stderr, past the test harness's capture of
            // `eprintln!`, so that a skipped GPU test shows as skipped.
            use std::io::Write;
            let _ = writeln!(std::io::stderr(), "skipped: no GPU adapter ({e})");
            None
        }
    }
}

/// Whether the GPU tests must find an adapter (`SILLYWALK_REQUIRE_GPU=1`, set by CI).
pub fn gpu_required() -> bool {
    std::env::var("SILLYWALK_REQUIRE_GPU").is_ok_and(|v| v == "1")
}

/// Reads a mapped buffer back to the host.
pub(crate) fn read_buffer<T: bytemuck::Pod>(ctx: &GpuContext, buf: &wgpu::Buffer, count: usize) -> Result<Vec<T>> {
    let bytes = (count * std::mem::size_of::<T>()) as u64;
    let slice = buf.slice(..bytes);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| Error::Gpu(format!("waiting for the device: {e}")))?;
    rx.recv()
        .map_err(|_| Error::Gpu("readback callback never ran".into()))?
        .map_err(|e| Error::Gpu(format!("mapping the readback buffer: {e}")))?;
    let out = {
        let view = slice.get_mapped_range().map_err(|e| Error::Gpu(format!("reading the readback buffer: {e}")))?;
        bytemuck::cast_slice::<u8, T>(&view).to_vec()
    };
    buf.unmap();
    Ok(out)
}
