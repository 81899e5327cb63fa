// detect/resize_bilinear.wgsl — RESIZE_BILINEAR; extra.z bit 0 align_corners,
// bit 1 half_pixel_centers. CPU mirror: detect::ops::resize_bilinear (its resize_coord).

// @include shared/tensor.wgsl
// @include shared/one_input.wgsl

// detect::ops::resize_coord: the lower and upper source sample and the source coordinate.
fn coord(o: u32, in_size: u32, out_size: u32) -> vec3<f32> {
    let align = (p.extra.z & 1u) != 0u;
    let half = (p.extra.z & 2u) != 0u;
    var scale = f32(in_size) / f32(out_size);
    if (align && out_size > 1u) {
        scale = f32(in_size - 1u) / f32(out_size - 1u);
    }
    var v = f32(o) * scale;
    if (half) {
        v = (f32(o) + 0.5) * scale - 0.5;
    }
    let lo = min(max(i32(floor(v)), 0), i32(in_size) - 1);
    let hi = max(min(i32(ceil(v)), i32(in_size) - 1), 0);
    return vec3<f32>(f32(lo), f32(hi), v);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let e = element(gid, p);
    if (e >= p.out_shape.w) {
        return;
    }
    let c = p.in_shape.z;
    let k = e % c;
    let ox = (e / c) % p.out_shape.y;
    let oy = e / (c * p.out_shape.y);
    let cy = coord(oy, p.in_shape.x, p.out_shape.x);
    let cx = coord(ox, p.in_shape.y, p.out_shape.y);
    let dy = cy.z - cy.x;
    let dx = cx.z - cx.x;
    let w = p.in_shape.y;
    let a = x[(u32(cy.x) * w + u32(cx.x)) * c + k];
    let b = x[(u32(cy.x) * w + u32(cx.y)) * c + k];
    let cc = x[(u32(cy.y) * w + u32(cx.x)) * c + k];
    let d = x[(u32(cy.y) * w + u32(cx.y)) * c + k];
    out[e] = a * (1.0 - dy) * (1.0 - dx) + b * (1.0 - dy) * dx + cc * dy * (1.0 - dx) + d * dy * dx;
}
