// shared/one_input.wgsl — the bindings of a detector kernel with one input:
// its parameters, its input, its output (after shared/tensor.wgsl).

@group(0) @binding(0) var<uniform> p: OpParams;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read_write> out: array<f32>;
