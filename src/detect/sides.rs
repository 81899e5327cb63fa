//! Left and right kept consistent over a sequence. A single-frame
//! detector sometimes labels the whole body the other way round (BlazePose
//! in static-image mode does so on a fifth of camera 2's frames: every
//! left landmark on the person's right), which no one frame can tell but
//! the motion can: a relabelling moves every limb landmark across the body
//! between two frames, hundreds of pixels where the person moved a few.
//! So each frame's labelling (as detected, or swapped) is chosen by the
//! Viterbi path that moves the landmarks least, measured in torso lengths,
//! a swap costing a little on its own so that an undecided frame
//! (a person seen from the side) keeps the detector's labels.

use super::blazepose::{Landmarks, NUM_LANDMARKS};

/// The BlazePose landmark each one becomes when left and right are swapped.
pub const MIRROR: [usize; NUM_LANDMARKS] = [
    0, 4, 5, 6, 1, 2, 3, 8, 7, 10, 9, 12, 11, 14, 13, 16, 15, 18, 17, 20, 19, 22, 21, 24, 23, 26, 25, 28, 27, 30, 29,
    32, 31,
];

/// What a swapped labelling costs by itself, in torso lengths of mean landmark travel: little beside
/// one relabelling's travel (about 1.3 on camera 2), so that the motion decides where the labels jump
/// and this only which way round the whole sequence is (the way most of its frames were detected).
pub const SWAP_COST: f32 = 0.005;
/// The landmarks whose travel is weighed: the shoulders to the feet (the face's are close together).
const LIMBS: std::ops::Range<usize> = 11..NUM_LANDMARKS;

/// `l` with left and right swapped (image and world landmarks alike).
pub fn swapped(l: &Landmarks) -> Landmarks {
    let mut s = l.clone();
    for (j, &m) in MIRROR.iter().enumerate() {
        s.image[j] = l.image[m];
        s.world[j] = l.world[m];
    }
    s
}

fn torso(l: &Landmarks) -> f32 {
    let mid = |a: usize, b: usize| [(l.image[a][0] + l.image[b][0]) * 0.5, (l.image[a][1] + l.image[b][1]) * 0.5];
    let (s, h) = (mid(11, 12), mid(23, 24));
    ((s[0] - h[0]).powi(2) + (s[1] - h[1]).powi(2)).sqrt().max(1.0)
}

/// The mean travel of the limb landmarks from `a` to `b`, in `a`'s and `b`'s mean torso length.
fn travel(a: &Landmarks, b: &Landmarks) -> f32 {
    let d: f32 =
        LIMBS.map(|j| ((a.image[j][0] - b.image[j][0]).powi(2) + (a.image[j][1] - b.image[j][1]).powi(2)).sqrt()).sum();
    d / LIMBS.len() as f32 / (0.5 * (torso(a) + torso(b)))
}

/// Relabels the frames whose sides the sequence's motion says are the
/// other way round; returns which were (frame positions in `frames`).
pub fn make_consistent(frames: &mut [(usize, Option<Landmarks>)]) -> Vec<usize> {
    let seen: Vec<usize> = (0..frames.len()).filter(|&k| frames[k].1.is_some()).collect();
    if seen.len() < 2 {
        return Vec::new();
    }
    let both = |k: usize| {
        let l = frames[k].1.as_ref().unwrap();
        [l.clone(), swapped(l)]
    };
    // Viterbi over the frames with a person: state 0 as detected, 1 swapped.
    let mut prev = both(seen[0]);
    let mut cost = [0.0f32, SWAP_COST];
    let mut back: Vec<[usize; 2]> = Vec::with_capacity(seen.len());
    back.push([0, 0]);
    for &k in &seen[1..] {
        let cur = both(k);
        let mut next = [0f32; 2];
        let mut from = [0usize; 2];
        for s in 0..2 {
            let (c0, c1) = (cost[0] + travel(&prev[0], &cur[s]), cost[1] + travel(&prev[1], &cur[s]));
            (next[s], from[s]) = if c0 <= c1 { (c0, 0) } else { (c1, 1) };
            next[s] += if s == 1 { SWAP_COST } else { 0.0 };
        }
        back.push(from);
        cost = next;
        prev = cur;
    }
    let mut s = if cost[0] <= cost[1] { 0 } else { 1 };
    let mut out = Vec::new();
    for i in (0..seen.len()).rev() {
        if s == 1 {
            out.push(seen[i]);
        }
        s = back[i][s];
    }
    out.reverse();
    for &k in &out {
        let l = frames[k].1.as_ref().unwrap();
        frames[k].1 = Some(swapped(l));
    }
    out
}
