use sillywalk::cues::{CueParams, FrameCues, GrayImage};
use std::hash::{Hash, Hasher};
#[test]
fn bank_hash() {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/images/coffee.png");
    let img = image::open(p).unwrap().to_luma8();
    for (w, h) in [(640u32, 480u32), (97, 61), (540, 960), (13, 300)] {
        let r = image::imageops::resize(&img, w, h, image::imageops::FilterType::Triangle);
        let g = GrayImage::from_luma8(&r);
        for params in [CueParams::default(), CueParams::unnormalised(vec![0.7, 1.5, 3.0, 9.0, 20.0])] {
            let f = FrameCues::compute(&g, &params);
            let mut hs = std::collections::hash_map::DefaultHasher::new();
            for v in &f.data {
                v.to_bits().hash(&mut hs);
            }
            println!("HASH {w}x{h} {} {:016x}", params.norm.is_some(), hs.finish());
        }
    }
}
