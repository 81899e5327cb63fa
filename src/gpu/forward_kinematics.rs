//! Host side of `shaders/forward_kinematics.wgsl`: its structs, its
//! pipeline and buffers. CPU mirror: [`super::mirror::forward_kinematics`].

use super::{read_buffer, GpuContext};
use crate::body::{BodyShape, Pose, NUM_JOINTS, NUM_LIMBS, POSE_DIM};
use crate::error::{Error, Result};
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

/// Body shape as the kernels read it. WGSL twin: `Body` in `shaders/shared/body.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuBody {
    /// Limb lengths in limb order, four a group.
    pub lengths: [[f32; 4]; 3],
    /// Hip joint centres in the pelvis frame (xyz, w unused): left, right.
    pub hip_offset: [[f32; 4]; 2],
    /// Shoulder joint centres in the thorax frame: left, right.
    pub shoulder_offset: [[f32; 4]; 2],
    /// Cone radii (proximal, distal) per limb, two limbs a group.
    pub radii: [[f32; 4]; 5],
}

impl GpuBody {
    /// The bytes the kernels read for a body shape.
    pub fn from_shape(s: &BodyShape) -> Self {
        let mut b = GpuBody::zeroed();
        for (i, l) in s.limb_lengths().iter().enumerate() {
            b.lengths[i / 4][i % 4] = *l;
        }
        for side in 0..2 {
            let h = s.hip_offset[side];
            let o = s.shoulder_offset[side];
            b.hip_offset[side] = [h[0], h[1], h[2], 0.0];
            b.shoulder_offset[side] = [o[0], o[1], o[2], 0.0];
        }
        for (i, r) in s.radii.iter().enumerate() {
            b.radii[i / 2][2 * (i % 2)] = r[0];
            b.radii[i / 2][2 * (i % 2) + 1] = r[1];
        }
        b
    }

    /// The body shape these bytes describe (inverse of [`from_shape`](Self::from_shape)).
    pub fn to_shape(&self) -> BodyShape {
        let l = |i: usize| self.lengths[i / 4][i % 4];
        let xyz = |v: [f32; 4]| [v[0], v[1], v[2]];
        let mut radii = [[0.0; 2]; NUM_LIMBS];
        for (i, r) in radii.iter_mut().enumerate() {
            *r = [self.radii[i / 2][2 * (i % 2)], self.radii[i / 2][2 * (i % 2) + 1]];
        }
        BodyShape {
            torso: l(0),
            head: l(1),
            upper_arm: [l(2), l(4)],
            lower_arm: [l(3), l(5)],
            thigh: [l(6), l(8)],
            shin: [l(7), l(9)],
            hip_offset: [xyz(self.hip_offset[0]), xyz(self.hip_offset[1])],
            shoulder_offset: [xyz(self.shoulder_offset[0]), xyz(self.shoulder_offset[1])],
            radii,
        }
    }
}

/// The kernel's parameters. WGSL twin: `FkParams` in `shaders/forward_kinematics.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct FkParams {
    /// Number of poses.
    pub count: u32,
    pub _pad: [u32; 3],
}

/// One pose's result. WGSL twin: `FkPose` in `shaders/forward_kinematics.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct FkPose {
    /// Joint positions (xyz, w = 1), metres, HumanEva order.
    pub joints: [[f32; 4]; NUM_JOINTS],
    /// Each limb's x, y, z axes (w = 0), limb order.
    pub frames: [[f32; 4]; 3 * NUM_LIMBS],
}

/// Poses a workgroup (`@workgroup_size` of the kernel).
pub const WORKGROUP_SIZE: u32 = 64;

/// The forward-kinematics pipeline and its buffers, grown only when a
/// larger batch arrives.
pub struct GpuForwardKinematics {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
    body: wgpu::Buffer,
    capacity: usize,
    buffers: Option<(wgpu::Buffer, wgpu::Buffer, wgpu::Buffer, wgpu::BindGroup)>,
}

impl GpuForwardKinematics {
    /// Builds the pipeline (once per device).
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let dev = &ctx.device;
        ctx.scoped("building forward_kinematics.wgsl", || {
            let (pipeline, layout) = super::compute_pipeline(dev, "forward_kinematics.wgsl", &[])?;
            let params = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("fk params"),
                size: std::mem::size_of::<FkParams>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let body = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("fk body"),
                contents: bytemuck::bytes_of(&GpuBody::zeroed()),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            });
            Ok(GpuForwardKinematics { pipeline, layout, params, body, capacity: 0, buffers: None })
        })?
    }

    fn ensure_capacity(&mut self, ctx: &GpuContext, n: usize) {
        if n <= self.capacity && self.buffers.is_some() {
            return;
        }
        let cap = n.next_power_of_two().max(WORKGROUP_SIZE as usize);
        let dev = &ctx.device;
        let pose_bytes = (cap * POSE_DIM * 4) as u64;
        let out_bytes = (cap * std::mem::size_of::<FkPose>()) as u64;
        let poses = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("fk poses"),
            size: pose_bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let out = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("fk out"),
            size: out_bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("fk readback"),
            size: out_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("forward_kinematics"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: self.body.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: poses.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: out.as_entire_binding() },
            ],
        });
        self.capacity = cap;
        self.buffers = Some((poses, out, readback, bind));
    }

    /// Forward kinematics of every pose: one upload, one dispatch, one readback.
    pub fn run(&mut self, ctx: &GpuContext, shape: &BodyShape, poses: &[Pose]) -> Result<Vec<FkPose>> {
        if poses.is_empty() {
            return Ok(Vec::new());
        }
        let n = poses.len();
        let groups = (n as u32).div_ceil(WORKGROUP_SIZE);
        if groups > ctx.device.limits().max_compute_workgroups_per_dimension {
            return Err(Error::Gpu(format!("{n} poses are more than one dispatch holds")));
        }
        ctx.scoped("forward_kinematics dispatch", || {
            self.ensure_capacity(ctx, n);
            let (pose_buf, out, readback, bind) = self.buffers.as_ref().expect("buffers exist after ensure_capacity");
            let q = &ctx.queue;
            q.write_buffer(&self.params, 0, bytemuck::bytes_of(&FkParams { count: n as u32, _pad: [0; 3] }));
            q.write_buffer(&self.body, 0, bytemuck::bytes_of(&GpuBody::from_shape(shape)));
            q.write_buffer(pose_buf, 0, bytemuck::cast_slice(poses));
            let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("fk") });
            {
                let mut pass =
                    enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("fk"), timestamp_writes: None });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, bind, &[]);
                pass.dispatch_workgroups(groups, 1, 1);
            }
            enc.copy_buffer_to_buffer(out, 0, readback, 0, (n * std::mem::size_of::<FkPose>()) as u64);
            q.submit([enc.finish()]);
        })?;
        let readback = &self.buffers.as_ref().expect("buffers exist").2;
        read_buffer::<FkPose>(ctx, readback, n)
    }
}
