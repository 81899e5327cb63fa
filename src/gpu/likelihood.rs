//! Host side of `shaders/likelihood.wgsl`: its parameter block, the
//! flattened tables, the pipeline and buffers, and [`GpuLikelihood`], the
//! GPU implementation of [`Likelihood`]. CPU mirror: [`super::mirror::likelihood`].
//!
//! Per frame the filter bank is uploaded once (a frame's cues carry an id,
//! so annealing layers on the same frame reuse them), into textures: one a
//! group of channels that a cue reads together, a layer a scale that
//! computes it ([`cue_layers`]); the tables are a uniform block; per call, one upload of the particles and one readback
//! of their log-weights.

use super::forward_kinematics::GpuBody;
use super::{read_buffer, GpuContext};
use crate::body::{BodyShape, Pose, NUM_JOINTS, NUM_LIMBS, POSE_DIM};
use crate::camera::PinholeCamera;
use crate::cues::{Channel, FrameCues, NUM_CHANNELS};
use crate::error::{Error, Result};
use crate::formats::keypoints::NUM_FACE_FEET;
use crate::likelihood::{CueSet, FrameObs, Likelihood, LikelihoodModel};
use bytemuck::{Pod, Zeroable};
use std::borrow::Cow;

/// Most scales the parameter block holds.
pub(crate) const MAX_SCALES: usize = 8;

/// The kernel's parameters. WGSL twin: `LkParams` in `shaders/likelihood.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct LkParams {
    pub count: u32,
    /// Bits: 1 edge, 2 ridge, 4 motion, 8 a previous frame is bound, 16 write per-limb sums, 32 keypoints.
    pub flags: u32,
    pub n_scales: u32,
    pub max_points: u32,
    pub width: u32,
    pub height: u32,
    pub motion_scale: u32,
    pub n_edge_scales: u32,
    pub edge_scales: [u32; 4],
    pub spacing: f32,
    pub q_visible: f32,
    pub q_occluded: f32,
    pub _pad0: f32,
    pub scales: [[f32; 4]; 2],
    pub cam_k: [f32; 4],
    pub cam_r: [[f32; 4]; 3],
    pub cam_c: [f32; 4],
    pub prev_k: [f32; 4],
    pub prev_r: [[f32; 4]; 3],
    pub prev_c: [f32; 4],
    pub table_range: [[f32; 4]; 17],
    pub table_at: [[u32; 4]; 17],
    /// The texture layer of each group's scale ([`CueGroup`] g, scale s at
    /// `layers[2g + s/4][s % 4]`): its rank among the group's computed scales.
    pub layers: [[u32; 4]; 6],
    /// The frame's keypoints: (u, v, confidence, 0) per joint.
    pub kp: [[f32; 4]; NUM_JOINTS],
    /// The keypoint term: (σ px, ν, weight, the nose's, toes' and heels' weight).
    pub kp_term: [f32; 4],
    /// The frame's nose, toes and heels: (u, v, confidence, 0) each, confidence 0 where not seen.
    pub ff: [[f32; 4]; NUM_FACE_FEET],
}

pub const FLAG_EDGE: u32 = 1;
pub const FLAG_RIDGE: u32 = 2;
pub const FLAG_MOTION: u32 = 4;
pub const FLAG_HAS_PREV: u32 = 8;
pub const FLAG_PER_LIMB: u32 = 16;
pub const FLAG_KEYPOINTS: u32 = 32;

fn cam_words(c: &PinholeCamera) -> ([f32; 4], [[f32; 4]; 3], [f32; 4]) {
    let r = |i: usize| [c.rotation[i][0], c.rotation[i][1], c.rotation[i][2], 0.0];
    ([c.fx, c.fy, c.cx, c.cy], [r(0), r(1), r(2)], [c.center[0], c.center[1], c.center[2], 0.0])
}

/// The model's tables, flattened: edge per scale (0..8), ridge per scale (8..16), motion (16).
pub fn flatten_tables(model: &LikelihoodModel) -> (Vec<f32>, [[f32; 4]; 17], [[u32; 4]; 17]) {
    let mut data = Vec::new();
    let mut range = [[0.0f32; 4]; 17];
    let mut at = [[0u32; 4]; 17];
    let mut put = |slot: usize, t: &crate::likelihood::Table, data: &mut Vec<f32>| {
        range[slot] = [t.lo, t.hi, 0.0, 0.0];
        at[slot] = [t.log_ratio.len() as u32, data.len() as u32, t.constant().is_some() as u32, 0];
        data.extend_from_slice(&t.log_ratio);
    };
    for (k, t) in model.edge.iter().enumerate() {
        put(k, t, &mut data);
    }
    for (k, t) in model.ridge.iter().enumerate() {
        put(8 + k, t, &mut data);
    }
    put(16, &model.motion, &mut data);
    (data, range, at)
}

/// The kernel's override constants: the model's numbers it is specialised
/// to when the pipeline is built (`shaders/likelihood.wgsl`'s overrides; the
/// parameter block carries the same for the CPU mirror).
fn model_constants(model: &LikelihoodModel) -> Vec<(&'static str, f64)> {
    const EDGE: [&str; 4] = ["EDGE_SCALE_0", "EDGE_SCALE_1", "EDGE_SCALE_2", "EDGE_SCALE_3"];
    const SCALE: [&str; MAX_SCALES] =
        ["SCALE_0", "SCALE_1", "SCALE_2", "SCALE_3", "SCALE_4", "SCALE_5", "SCALE_6", "SCALE_7"];
    let mut c = vec![
        ("N_EDGE_SCALES", model.edge_scales.len() as f64),
        ("SPACING", model.spacing_px as f64),
        ("MAX_POINTS", model.max_points as f64),
        ("Q_VISIBLE", model.q_visible as f64),
        ("Q_OCCLUDED", model.q_occluded as f64),
        ("N_SCALES", model.cues.scales.len() as f64),
        ("MOTION_SCALE", model.motion_scale as f64),
    ];
    // Every override has a value (the kernel gives none): past the model's
    // scales, ones no read reaches.
    c.extend(EDGE.iter().enumerate().map(|(k, n)| (*n, model.edge_scales.get(k).copied().unwrap_or(0) as f64)));
    c.extend(SCALE.iter().enumerate().map(|(k, n)| (*n, model.cues.scales.get(k).copied().unwrap_or(1.0) as f64)));
    let constant =
        model.ridge.iter().enumerate().filter(|(_, t)| t.constant().is_some()).fold(0u32, |m, (s, _)| m | 1 << s);
    c.push(("RIDGE_CONSTANT", constant as f64));
    c
}

/// The parameter block for one call.
pub fn params_for(
    model: &LikelihoodModel,
    cues: CueSet,
    frame: &FrameObs,
    count: usize,
    per_limb: bool,
) -> Result<LkParams> {
    let scales = &frame.cues.scales;
    if scales.len() > MAX_SCALES || model.edge_scales.len() > 4 {
        return Err(Error::Invalid(format!("the GPU likelihood holds at most {MAX_SCALES} scales and 4 edge scales")));
    }
    if scales != &model.cues.scales {
        return Err(Error::Invalid("the frame's cues were computed at other scales than the model's".into()));
    }
    let cues = cues.on(frame);
    let mut p = LkParams::zeroed();
    p.count = count as u32;
    p.flags = ((cues.edge as u32) * FLAG_EDGE)
        | ((cues.ridge as u32) * FLAG_RIDGE)
        | ((cues.motion as u32) * FLAG_MOTION)
        | ((frame.prev.is_some() as u32) * FLAG_HAS_PREV)
        | ((per_limb as u32) * FLAG_PER_LIMB)
        | (((cues.keypoints && frame.keypoints.is_some()) as u32) * FLAG_KEYPOINTS);
    p.n_scales = scales.len() as u32;
    p.max_points = model.max_points;
    p.width = frame.cues.width;
    p.height = frame.cues.height;
    p.motion_scale = model.motion_scale;
    p.n_edge_scales = model.edge_scales.len() as u32;
    for (k, s) in model.edge_scales.iter().enumerate() {
        p.edge_scales[k] = *s;
    }
    p.spacing = model.spacing_px;
    p.q_visible = model.q_visible;
    p.q_occluded = model.q_occluded;
    for (k, s) in scales.iter().enumerate() {
        p.scales[k / 4][k % 4] = *s;
    }
    (p.cam_k, p.cam_r, p.cam_c) = cam_words(&frame.camera);
    (p.prev_k, p.prev_r, p.prev_c) = cam_words(&frame.prev_camera);
    let (_, range, at) = flatten_tables(model);
    p.table_range = range;
    p.table_at = at;
    for (g, mask) in group_masks(frame).into_iter().enumerate() {
        for k in 0..scales.len() {
            p.layers[2 * g + k / 4][k % 4] = layer_in(mask, k);
        }
    }
    if let Some(kp) = frame.keypoints {
        for j in 0..NUM_JOINTS {
            p.kp[j] = [kp.joints[j].x, kp.joints[j].y, kp.confidence[j], 0.0];
        }
    }
    if let Some(ff) = frame.face_feet {
        for i in 0..NUM_FACE_FEET {
            p.ff[i] = [ff.points[i].x, ff.points[i].y, ff.confidence[i], 0.0];
        }
    }
    let t = &model.keypoints;
    p.kp_term = [t.sigma_px, t.nu, t.weight, t.face_feet_weight];
    if let Some(prev) = frame.prev {
        if prev.index != frame.cues.index {
            return Err(Error::Invalid("the previous frame's cues have another layout (frame sizes differ?)".into()));
        }
    }
    Ok(p)
}

/// Floats the kernel's uniform block of tables holds (`tables`: 512 vec4s).
pub const TABLE_FLOATS: usize = 2048;

/// A group of the filter bank's channels that a cue reads together, as the
/// kernel's textures hold it: one texture a group, one layer a scale that
/// computes it. Its discriminant is its place in [`CueGroup::ALL`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CueGroup {
    /// `fx`, `fy` (`Rg32Float`).
    Edge = 0,
    /// `fxx`, `fxy`, `fyy` and a 0 (`Rgba32Float`).
    Ridge = 1,
    /// The smoothed frame (`R32Float`).
    Smooth = 2,
}

impl CueGroup {
    pub const ALL: [CueGroup; 3] = [CueGroup::Edge, CueGroup::Ridge, CueGroup::Smooth];

    /// The bank's channels of the group, in a texel's order.
    pub fn channels(self) -> &'static [Channel] {
        match self {
            CueGroup::Edge => &[Channel::Fx, Channel::Fy],
            CueGroup::Ridge => &[Channel::Fxx, Channel::Fxy, Channel::Fyy],
            CueGroup::Smooth => &[Channel::Smooth],
        }
    }

    /// Floats a texel: the channels, the ridge's padded to four (there is no
    /// three-channel float format).
    pub fn texel_floats(self) -> usize {
        match self {
            CueGroup::Edge => 2,
            CueGroup::Ridge => 4,
            CueGroup::Smooth => 1,
        }
    }

    fn format(self) -> wgpu::TextureFormat {
        match self {
            CueGroup::Edge => wgpu::TextureFormat::Rg32Float,
            CueGroup::Ridge => wgpu::TextureFormat::Rgba32Float,
            CueGroup::Smooth => wgpu::TextureFormat::R32Float,
        }
    }
}

/// One layer of a group's texture: the group's channels at one scale,
/// texel by texel and row by row, each texel's channels side by side.
#[derive(Debug, Clone, PartialEq)]
pub struct CueLayer<'a> {
    pub group: CueGroup,
    pub scale: usize,
    pub texels: Cow<'a, [f32]>,
}

/// The texture layers of a frame's bank: each group at each scale it
/// computed (a group's values are interleaved pixel by pixel in the bank
/// already, so only the ridge's, padded to four, are copied).
pub fn cue_layers(cues: &FrameCues) -> Vec<CueLayer<'static>> {
    let mut out = Vec::new();
    for_each_cue_layer(cues, &mut Vec::new(), |l| {
        out.push(CueLayer { group: l.group, scale: l.scale, texels: Cow::Owned(l.texels.into_owned()) })
    });
    out
}

/// [`cue_layers`] one at a time, the ridge's padded in `scratch` (kept from
/// frame to frame, so that its pages are not faulted in again).
pub fn for_each_cue_layer(cues: &FrameCues, scratch: &mut Vec<f32>, mut f: impl FnMut(CueLayer<'_>)) {
    let plane = cues.width as usize * cues.height as usize;
    for scale in 0..cues.scales.len() {
        for group in CueGroup::ALL {
            let first = group.channels()[0];
            if !cues.needs.has(scale, first) {
                continue;
            }
            let ix = cues.index[scale * NUM_CHANNELS + first as usize];
            let (start, stride) = (ix.offset as usize, ix.stride as usize);
            let src = &cues.data[start..start + plane * stride];
            let tf = group.texel_floats();
            let texels = if stride == tf {
                src
            } else {
                // Grown with zeros, and only the channels written: the pad stays 0.
                if scratch.len() < plane * tf {
                    scratch.resize(plane * tf, 0.0);
                }
                for (dst, px) in scratch.chunks_exact_mut(tf).zip(src.chunks_exact(stride)) {
                    dst[..stride].copy_from_slice(px);
                }
                &scratch[..plane * tf]
            };
            f(CueLayer { group, scale, texels: Cow::Borrowed(texels) });
        }
    }
}

/// A frame's bank on the GPU: a texture a group, a layer a scale that
/// computes it, sized for `key`'s frames.
struct CueTextures {
    views: [wgpu::TextureView; 3],
    textures: [wgpu::Texture; 3],
}

/// What the cue textures are sized for: the frame's width and height, and
/// the scales that compute each group ([`group_masks`]), a layer each (a
/// group no scale computes gets a 1×1 texture, bound and never read).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct CueKey {
    width: u32,
    height: u32,
    groups: [u64; 3],
}

/// Which scales (bit s for scale s) compute each group ([`CueGroup::ALL`]'s
/// order), in this frame's bank or the previous frame's: the layers of the
/// group's texture, in the order of their scales.
fn group_masks(frame: &FrameObs) -> [u64; 3] {
    let mask = |g: CueGroup, f: &FrameCues| {
        (0..f.scales.len().min(MAX_SCALES)).filter(|&s| f.needs.has(s, g.channels()[0])).fold(0u64, |m, s| m | 1 << s)
    };
    CueGroup::ALL.map(|g| mask(g, frame.cues) | frame.prev.map_or(0, |p| mask(g, p)))
}

/// The layer of scale `scale` in a group's texture whose scales are `mask`'s
/// bits: its rank among them.
fn layer_in(mask: u64, scale: usize) -> u32 {
    (mask & ((1u64 << scale) - 1)).count_ones()
}

impl CueKey {
    fn of(frame: &FrameObs) -> CueKey {
        let c = frame.cues;
        CueKey { width: c.width, height: c.height, groups: group_masks(frame) }
    }
}

impl CueTextures {
    fn new(dev: &wgpu::Device, key: CueKey, label: &str) -> CueTextures {
        let textures = std::array::from_fn(|k| {
            let g = CueGroup::ALL[k];
            let layers = key.groups[k].count_ones();
            let (w, h, layers) = if layers > 0 { (key.width, key.height, layers) } else { (1, 1, 1) };
            dev.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: layers },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: g.format(),
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        });
        let views = std::array::from_fn(|k: usize| {
            textures[k].create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            })
        });
        CueTextures { views, textures }
    }

    fn upload(&self, queue: &wgpu::Queue, key: CueKey, cues: &FrameCues, scratch: &mut Vec<f32>) {
        for_each_cue_layer(cues, scratch, |layer| {
            let k = layer.group as usize;
            let z = layer_in(key.groups[k], layer.scale);
            let tf = layer.group.texel_floats() as u32;
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.textures[k],
                    mip_level: 0,
                    origin: wgpu::Origin3d { x: 0, y: 0, z },
                    aspect: wgpu::TextureAspect::All,
                },
                bytemuck::cast_slice(&layer.texels),
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(cues.width * tf * 4),
                    rows_per_image: Some(cues.height),
                },
                wgpu::Extent3d { width: cues.width, height: cues.height, depth_or_array_layers: 1 },
            );
        });
    }
}

/// Particles a workgroup (`@workgroup_size` of the kernel).
pub const WORKGROUP_SIZE: u32 = 64;

struct Buffers {
    capacity: usize,
    poses: wgpu::Buffer,
    total: wgpu::Buffer,
    limb: wgpu::Buffer,
    read_total: wgpu::Buffer,
    read_limb: wgpu::Buffer,
}

/// How the kernel's work is split (the `LIMB_SPLIT` override).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decomposition {
    /// One invocation per particle.
    PerParticle,
    /// One invocation per (particle, limb); the host adds the limbs.
    PerLimb,
}

/// The likelihood on the GPU.
pub struct GpuLikelihood {
    pub decomposition: Decomposition,
    pub ctx: GpuContext,
    pub model: LikelihoodModel,
    pub cues: CueSet,
    pipeline: wgpu::ComputePipeline,
    /// The model's numbers the pipeline was specialised to ([`model_constants`]).
    specialised: Vec<(&'static str, f64)>,
    layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
    body: wgpu::Buffer,
    tables: wgpu::Buffer,
    /// Two banks' textures (and what they are sized for), used in turn: a
    /// frame's bank, uploaded as "now", is the next frame's "previous" where
    /// it stays.
    cue_bufs: Option<([CueTextures; 2], CueKey)>,
    /// The ridge's layers padded to four channels on their way up.
    pad_scratch: Vec<f32>,
    /// The id of the frame each set of cue textures holds (0: none).
    held: [u64; 2],
    buffers: Option<Buffers>,
    /// Built once the buffers exist, rebuilt only when one is reallocated:
    /// `binds[i]` reads set i as this frame's, the other's smoothed frame as the previous.
    binds: [Option<wgpu::BindGroup>; 2],
}

fn storage(dev: &wgpu::Device, label: &str, size: u64, extra: wgpu::BufferUsages) -> wgpu::Buffer {
    dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(16),
        usage: wgpu::BufferUsages::STORAGE | extra,
        mapped_at_creation: false,
    })
}

impl GpuLikelihood {
    /// Builds the pipeline on a device and uploads the model's tables.
    pub fn new(ctx: GpuContext, model: LikelihoodModel, cues: CueSet) -> Result<Self> {
        Self::with_decomposition(ctx, model, cues, Decomposition::PerParticle)
    }

    /// [`new`](Self::new) with a chosen work decomposition.
    pub fn with_decomposition(
        ctx: GpuContext,
        model: LikelihoodModel,
        cues: CueSet,
        decomposition: Decomposition,
    ) -> Result<Self> {
        if model.edge_scales.is_empty() || model.edge_scales.len() > 4 || model.cues.scales.len() > MAX_SCALES {
            return Err(Error::Invalid(format!(
                "the GPU likelihood reads 1 to 4 edge scales of at most {MAX_SCALES} scales"
            )));
        }
        let specialised = model_constants(&model);
        let mut constants = vec![("LIMB_SPLIT", if decomposition == Decomposition::PerLimb { 1.0 } else { 0.0 })];
        constants.extend(specialised.iter().copied());
        let (tables_data, _, _) = flatten_tables(&model);
        if tables_data.len() > TABLE_FLOATS {
            return Err(Error::Invalid(format!(
                "the likelihood model's tables hold {} values, more than the GPU kernel's {TABLE_FLOATS}",
                tables_data.len()
            )));
        }
        let built = ctx.scoped("building likelihood.wgsl", || -> Result<_> {
            let dev = &ctx.device;
            let (pipeline, layout) = super::compute_pipeline(dev, "likelihood.wgsl", &constants)?;
            let params = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("lk params"),
                size: std::mem::size_of::<LkParams>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let body = storage(dev, "lk body", std::mem::size_of::<GpuBody>() as u64, wgpu::BufferUsages::COPY_DST);
            let tables = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("lk tables"),
                size: (TABLE_FLOATS * 4) as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            ctx.queue.write_buffer(&tables, 0, bytemuck::cast_slice(&tables_data));
            Ok((pipeline, layout, params, body, tables))
        })??;
        let (pipeline, layout, params, body, tables) = built;
        Ok(GpuLikelihood {
            decomposition,
            ctx,
            model,
            cues,
            pipeline,
            layout,
            params,
            body,
            tables,
            specialised,
            cue_bufs: None,
            pad_scratch: Vec::new(),
            held: [0, 0],
            buffers: None,
            binds: [None, None],
        })
    }

    /// Uploads the frame's banks where the cue textures do not hold them
    /// already, and says which set holds this frame's (the other the
    /// previous frame's): in a track, the previous frame's bank is the one
    /// uploaded a frame before, so each frame uploads one bank.
    fn upload_frame(&mut self, frame: &FrameObs) -> usize {
        let dev = &self.ctx.device;
        let key = CueKey::of(frame);
        if self.cue_bufs.as_ref().is_none_or(|c| c.1 != key) {
            let set = |label| CueTextures::new(dev, key, label);
            self.cue_bufs = Some(([set("cues a"), set("cues b")], key));
            self.held = [0, 0];
            self.binds = [None, None];
        }
        let (sets, _) = self.cue_bufs.as_ref().expect("made above");
        let (now_id, prev_id) = (frame.cues.id, frame.prev.map_or(0, |p| p.id));
        let held = self.held;
        // Set 1 is this frame's where it holds it or the other holds the
        // previous frame's (ids are unique, so the two never conflict).
        let i = usize::from(held[1] == now_id || (prev_id != 0 && held[0] == prev_id));
        if held[i] != now_id {
            sets[i].upload(&self.ctx.queue, key, frame.cues, &mut self.pad_scratch);
            self.held[i] = now_id;
        }
        if let Some(p) = frame.prev {
            if held[1 - i] != prev_id {
                sets[1 - i].upload(&self.ctx.queue, key, p, &mut self.pad_scratch);
                self.held[1 - i] = prev_id;
            }
        }
        i
    }

    fn ensure(&mut self, n: usize) {
        if self.buffers.as_ref().is_some_and(|b| b.capacity >= n) {
            return;
        }
        let cap = n.next_power_of_two().max(WORKGROUP_SIZE as usize);
        let dev = &self.ctx.device;
        let cd = wgpu::BufferUsages::COPY_DST;
        let cs = wgpu::BufferUsages::COPY_SRC;
        let read = |label: &str, size: u64| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        self.binds = [None, None];
        self.buffers = Some(Buffers {
            capacity: cap,
            poses: storage(dev, "lk poses", (2 * cap * POSE_DIM * 4) as u64, cd),
            total: storage(dev, "lk total", (cap * 4) as u64, cs),
            limb: storage(dev, "lk limb", (cap * NUM_LIMBS * 4) as u64, cs),
            read_total: read("lk read total", (cap * 4) as u64),
            read_limb: read("lk read limb", (cap * NUM_LIMBS * 4) as u64),
        });
    }

    /// Scores particles; with `per_limb`, also each limb's sum (for tests and diagnosis).
    pub fn run(
        &mut self,
        frame: &FrameObs,
        shape: &BodyShape,
        poses: &[Pose],
        prev: &[Pose],
        per_limb: bool,
    ) -> Result<(Vec<f32>, Vec<f32>)> {
        let n = poses.len();
        if prev.len() != n {
            return Err(Error::Invalid("poses and previous poses differ in number".into()));
        }
        if n == 0 {
            return Ok((vec![], vec![]));
        }
        let split = self.decomposition == Decomposition::PerLimb;
        let invocations = if split { n * NUM_LIMBS } else { n };
        let groups = (invocations as u32).div_ceil(WORKGROUP_SIZE);
        if groups > self.ctx.device.limits().max_compute_workgroups_per_dimension {
            return Err(Error::Gpu(format!("{n} particles are more than one dispatch holds")));
        }
        if model_constants(&self.model) != self.specialised {
            return Err(Error::Invalid("the likelihood model changed after its GPU pipeline was built".into()));
        }
        let params = params_for(&self.model, self.cues, frame, n, per_limb)?;
        let device = self.ctx.device.clone();
        let queue = self.ctx.queue.clone();
        super::scoped_on(&device, "likelihood dispatch", || {
            let i = self.upload_frame(frame);
            self.ensure(n);
            let b = self.buffers.as_ref().expect("ensured");
            let (sets, _) = self.cue_bufs.as_ref().expect("uploaded");
            let (now, prev_set) = (&sets[i], &sets[1 - i]);
            let q = &queue;
            q.write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
            q.write_buffer(&self.body, 0, bytemuck::bytes_of(&GpuBody::from_shape(shape)));
            q.write_buffer(&b.poses, 0, bytemuck::cast_slice(poses));
            q.write_buffer(&b.poses, (n * POSE_DIM * 4) as u64, bytemuck::cast_slice(prev));
            let texture =
                |binding, view| wgpu::BindGroupEntry { binding, resource: wgpu::BindingResource::TextureView(view) };
            let bind = self.binds[i].get_or_insert_with(|| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("likelihood"),
                    layout: &self.layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: self.params.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: self.body.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 2, resource: self.tables.as_entire_binding() },
                        texture(3, &now.views[0]),
                        texture(4, &now.views[1]),
                        texture(5, &now.views[2]),
                        texture(6, &prev_set.views[2]),
                        wgpu::BindGroupEntry { binding: 7, resource: b.poses.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 8, resource: b.total.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 9, resource: b.limb.as_entire_binding() },
                    ],
                })
            });
            let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("likelihood") });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("likelihood"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &*bind, &[]);
                pass.dispatch_workgroups(groups, 1, 1);
            }
            if !split {
                enc.copy_buffer_to_buffer(&b.total, 0, &b.read_total, 0, (n * 4) as u64);
            }
            if per_limb || split {
                enc.copy_buffer_to_buffer(&b.limb, 0, &b.read_limb, 0, (n * NUM_LIMBS * 4) as u64);
            }
            q.submit([enc.finish()]);
        })?;
        let b = self.buffers.as_ref().expect("ensured");
        if split {
            let limb = read_buffer::<f32>(&self.ctx, &b.read_limb, n * NUM_LIMBS)?;
            let total = limb.chunks_exact(NUM_LIMBS).map(|c| c.iter().sum()).collect();
            return Ok((total, if per_limb { limb } else { vec![] }));
        }
        let total = read_buffer::<f32>(&self.ctx, &b.read_total, n)?;
        let limb = if per_limb { read_buffer::<f32>(&self.ctx, &b.read_limb, n * NUM_LIMBS)? } else { vec![] };
        Ok((total, limb))
    }
}

impl Likelihood for GpuLikelihood {
    fn log_likelihood(
        &mut self,
        frame: &FrameObs,
        shape: &BodyShape,
        poses: &[Pose],
        prev: &[Pose],
        out: &mut [f32],
    ) -> Result<()> {
        if out.len() != poses.len() {
            return Err(Error::Invalid("outputs and poses differ in number".into()));
        }
        let (total, _) = self.run(frame, shape, poses, prev, false)?;
        out.copy_from_slice(&total);
        Ok(())
    }

    fn backend(&self) -> String {
        self.ctx.adapter_name().to_string()
    }

    fn cues(&self) -> CueSet {
        self.cues
    }

    fn bank_needs(&self) -> crate::cues::BankNeeds {
        self.model.bank_needs(self.cues)
    }
}
