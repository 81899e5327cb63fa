// detect/max_pool2d.wgsl — MAX_POOL_2D, out-of-image taps skipped.
// CPU mirror: detect::ops::max_pool2d.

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
    var m = -3.4028235e38;
    for (var ky = 0u; ky < p.kernel.x; ky++) {
        let iy = i32(oy * p.kernel.z + ky) - i32(p.dilation_pad.z);
        if (iy < 0 || iy >= i32(p.in_shape.x)) {
            continue;
        }
        for (var kx = 0u; kx < p.kernel.y; kx++) {
            let ix = i32(ox * p.kernel.w + kx) - i32(p.dilation_pad.w);
            if (ix < 0 || ix >= i32(p.in_shape.y)) {
                continue;
            }
            m = max(m, x[(u32(iy) * p.in_shape.y + u32(ix)) * p.in_shape.z + c]);
        }
    }
    out[e] = activate(m, p.extra.x);
}
