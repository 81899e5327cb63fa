// detect/pad.wgsl — PAD with zeros: the rows, columns and channels before
// in dilation_pad.z, dilation_pad.w and extra.w. CPU mirror: detect::ops::pad.

// @include shared/tensor.wgsl
// @include shared/one_input.wgsl

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let e = element(gid, p);
    if (e >= p.out_shape.w) {
        return;
    }
    let at = coords(e, p);
    let oy = at.x;
    let ox = at.y;
    let c = at.z;
    let iy = i32(oy) - i32(p.dilation_pad.z);
    let ix = i32(ox) - i32(p.dilation_pad.w);
    let ic = i32(c) - i32(p.extra.w);
    var v = 0.0;
    if (iy >= 0 && iy < i32(p.in_shape.x) && ix >= 0 && ix < i32(p.in_shape.y) && ic >= 0 && ic < i32(p.in_shape.z)) {
        v = x[(u32(iy) * p.in_shape.y + u32(ix)) * p.in_shape.z + u32(ic)];
    }
    out[e] = v;
}
