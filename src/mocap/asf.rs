//! Acclaim ASF (skeleton) and AMC (motion), as the CMU motion capture database uses them.
//!
//! A bone's global rotation is `G = G_parent · C · M · C⁻¹`, where `C` is the
//! bone's `axis` rotation and `M` its motion rotation from the AMC values,
//! both composed in the order their axes are listed (so `XYZ` is
//! `Rz · Ry · Rx`); its end is its start plus `G · direction · length`. The
//! position named after a bone is that bone's end; `root` is the root.
//! Lengths are in inches divided by the ASF's `:units length` value (CMU:
//! 0.45), converted here to metres.

use super::Clip;
use crate::error::{read_text, Error, Result};
use glam::{Mat3, Vec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// AMC files store no frame rate; the CMU database records at 120 fps.
pub(crate) const DEFAULT_AMC_FPS: f32 = 120.0;

#[derive(Debug, Clone)]
struct Bone {
    name: String,
    direction: Vec3,
    length: f32,
    axis: Mat3,
    /// Motion channels in file order: 0..3 = rx, ry, rz; 3..6 = tx, ty, tz (root only).
    dof: Vec<usize>,
    parent: Option<usize>,
}

/// The ASF skeleton of an AMC file: `NAME.asf`, or CMU's `SUBJECT.asf` for `SUBJECT_TRIAL.amc`.
pub(crate) fn find_asf(amc: &Path) -> Result<PathBuf> {
    let stem = amc.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
    let mut tried = vec![amc.with_extension("asf")];
    if let Some((subject, _)) = stem.split_once('_') {
        tried.push(amc.with_file_name(format!("{subject}.asf")));
    }
    if !amc.exists() {
        return Err(Error::file(amc, "no such file"));
    }
    tried.iter().find(|p| p.exists()).cloned().ok_or_else(|| {
        let names: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
        Error::file(amc, format!("no ASF skeleton found beside it (looked for {})", names.join(", ")))
    })
}

/// Rotation about up to three axes in the order listed (a bone with one or
/// two rotation channels passes a shorter order; the parser has already
/// refused an order longer than three or one that repeats a channel).
fn euler(order: &str, deg: [f32; 3], radians: bool) -> Result<Mat3> {
    if order.chars().count() > 3 {
        return Err(Error::Invalid(format!("bad axis order '{order}' (at most three of X, Y, Z)")));
    }
    let mut m = Mat3::IDENTITY;
    for (i, c) in order.chars().enumerate() {
        let a = if radians { deg[i] } else { deg[i].to_radians() };
        let r = match c.to_ascii_uppercase() {
            'X' => Mat3::from_rotation_x(a),
            'Y' => Mat3::from_rotation_y(a),
            'Z' => Mat3::from_rotation_z(a),
            _ => return Err(Error::Invalid(format!("bad axis order '{order}'"))),
        };
        m = r * m;
    }
    Ok(m)
}

struct Skeleton {
    bones: Vec<Bone>, // bones[0] is the root
    m_per_unit: f32,
    radians: bool,
}

fn parse_asf(path: &Path) -> Result<Skeleton> {
    let text = read_text(path)?;
    let mut length_unit = 1.0f32;
    let mut radians = false;
    let mut root_dof = vec![3, 4, 5, 0, 1, 2];
    let mut root_axis = "XYZ".to_string();
    let mut root_orient = [0.0f32; 3];
    let mut bones: Vec<Bone> = Vec::new();
    let mut section = String::new();
    let mut cur: Option<Bone> = None;
    let mut cur_axis: Option<(String, [f32; 3])> = None;
    let mut hierarchy: Vec<(String, Vec<String>)> = Vec::new();
    let bad = |line: usize, msg: String| Error::file(path, format!("line {line}: {msg}"));
    let num = |line: usize, s: &str| -> Result<f32> {
        s.parse::<f32>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(line, format!("expected a number, found '{s}'")))
    };
    for (i, raw) in text.lines().enumerate() {
        let ln = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if let Some(sec) = line.strip_prefix(':') {
            section = sec.split_whitespace().next().unwrap_or("").to_lowercase();
            continue;
        }
        let w: Vec<&str> = line.split_whitespace().collect();
        match section.as_str() {
            "units" => match w[0] {
                "length" if w.len() > 1 => length_unit = num(ln, w[1])?,
                "angle" if w.len() > 1 => radians = w[1].starts_with("rad"),
                _ => {}
            },
            "root" => match w[0] {
                "order" => {
                    root_dof = w[1..]
                        .iter()
                        .map(|c| channel(c))
                        .collect::<Option<Vec<_>>>()
                        .filter(|d| d.iter().enumerate().all(|(i, c)| !d[..i].contains(c)))
                        .ok_or_else(|| bad(ln, format!("bad root order '{line}' (each channel at most once)")))?
                }
                "axis" if w.len() > 1 => {
                    if w[1].chars().count() != 3 {
                        return Err(bad(ln, format!("bad root axis order '{}' (three of X, Y, Z)", w[1])));
                    }
                    root_axis = w[1].to_string()
                }
                "orientation" if w.len() > 3 => root_orient = [num(ln, w[1])?, num(ln, w[2])?, num(ln, w[3])?],
                _ => {}
            },
            "bonedata" => match w[0] {
                "begin" => {
                    cur = Some(Bone {
                        name: String::new(),
                        direction: Vec3::ZERO,
                        length: 0.0,
                        axis: Mat3::IDENTITY,
                        dof: vec![],
                        parent: None,
                    });
                    cur_axis = None;
                }
                "end" => {
                    let mut b = cur.take().ok_or_else(|| bad(ln, "'end' without 'begin'".into()))?;
                    if b.name.is_empty() {
                        return Err(bad(ln, "bone without a name".into()));
                    }
                    let (order, a) = cur_axis.take().unwrap_or(("XYZ".into(), [0.0; 3]));
                    b.axis = euler(&order, a, radians).map_err(|e| bad(ln, e.to_string()))?;
                    bones.push(b);
                }
                "name" if w.len() > 1 => {
                    if let Some(b) = cur.as_mut() {
                        b.name = w[1].to_string()
                    }
                }
                "direction" if w.len() > 3 => {
                    if let Some(b) = cur.as_mut() {
                        b.direction = Vec3::new(num(ln, w[1])?, num(ln, w[2])?, num(ln, w[3])?)
                    }
                }
                "length" if w.len() > 1 => {
                    if let Some(b) = cur.as_mut() {
                        b.length = num(ln, w[1])?
                    }
                }
                "axis" if w.len() > 4 => {
                    if w[4].chars().count() != 3 {
                        return Err(bad(ln, format!("bad axis order '{}' (three of X, Y, Z)", w[4])));
                    }
                    cur_axis = Some((w[4].to_string(), [num(ln, w[1])?, num(ln, w[2])?, num(ln, w[3])?]))
                }
                "dof" => {
                    if let Some(b) = cur.as_mut() {
                        b.dof = w[1..]
                            .iter()
                            .map(|c| channel(c))
                            .collect::<Option<Vec<_>>>()
                            .filter(|d| d.iter().enumerate().all(|(i, c)| !d[..i].contains(c)))
                            .ok_or_else(|| {
                                bad(ln, format!("bad dof '{line}' (each of rx ry rz tx ty tz l at most once)"))
                            })?
                    }
                }
                _ => {}
            },
            "hierarchy" if w[0] != "begin" && w[0] != "end" => {
                hierarchy.push((w[0].to_string(), w[1..].iter().map(|s| s.to_string()).collect()));
            }
            _ => {}
        }
    }
    if cur.is_some() {
        return Err(Error::file(path, "truncated: a bone's 'begin' has no 'end'"));
    }
    if bones.is_empty() {
        return Err(Error::file(path, "no :bonedata bones (not an ASF skeleton?)"));
    }
    let root_axis_m = euler(&root_axis, root_orient, radians).map_err(|e| Error::file(path, e.to_string()))?;
    let mut all = vec![Bone {
        name: "root".into(),
        direction: Vec3::ZERO,
        length: 0.0,
        axis: root_axis_m,
        dof: root_dof,
        parent: None,
    }];
    all.extend(bones);
    let index: HashMap<String, usize> = all.iter().enumerate().map(|(i, b)| (b.name.clone(), i)).collect();
    for (parent, children) in &hierarchy {
        let p =
            *index.get(parent).ok_or_else(|| Error::file(path, format!(":hierarchy names unknown bone '{parent}'")))?;
        for c in children {
            let ci = *index.get(c).ok_or_else(|| Error::file(path, format!(":hierarchy names unknown bone '{c}'")))?;
            all[ci].parent = Some(p);
        }
    }
    if let Some(orphan) = all.iter().skip(1).find(|b| b.parent.is_none()) {
        return Err(Error::file(path, format!("bone '{}' is not in the :hierarchy", orphan.name)));
    }
    let order = topological(&all).ok_or_else(|| Error::file(path, ":hierarchy has a cycle"))?;
    let all = reorder(all, &order);
    Ok(Skeleton { bones: all, m_per_unit: 0.0254 / length_unit, radians })
}

fn channel(c: &str) -> Option<usize> {
    match c.to_ascii_lowercase().as_str() {
        "rx" => Some(0),
        "ry" => Some(1),
        "rz" => Some(2),
        "tx" => Some(3),
        "ty" => Some(4),
        "tz" => Some(5),
        "l" => Some(6), // bone length changes: read and ignored
        _ => None,
    }
}

fn topological(bones: &[Bone]) -> Option<Vec<usize>> {
    let mut order = vec![0];
    let mut placed = vec![false; bones.len()];
    placed[0] = true;
    while order.len() < bones.len() {
        let before = order.len();
        for (i, b) in bones.iter().enumerate() {
            if !placed[i] && b.parent.is_some_and(|p| placed[p]) {
                placed[i] = true;
                order.push(i);
            }
        }
        if order.len() == before {
            return None;
        }
    }
    Some(order)
}

fn reorder(bones: Vec<Bone>, order: &[usize]) -> Vec<Bone> {
    let mut new_index = vec![0; bones.len()];
    for (n, &o) in order.iter().enumerate() {
        new_index[o] = n;
    }
    order
        .iter()
        .map(|&o| {
            let mut b = bones[o].clone();
            b.parent = b.parent.map(|p| new_index[p]);
            b
        })
        .collect()
}

/// Reads an ASF skeleton and its AMC motion.
pub fn read(asf: &Path, amc: &Path, fps: f32) -> Result<Clip> {
    let sk = parse_asf(asf)?;
    let text = read_text(amc)?;
    let index: HashMap<&str, usize> = sk.bones.iter().enumerate().map(|(i, b)| (b.name.as_str(), i)).collect();
    let mut frames = Vec::new();
    let mut values: Vec<Option<Vec<f32>>> = vec![None; sk.bones.len()];
    let mut in_frame = false;
    let mut frame_line = 0;
    let flush = |values: &mut Vec<Option<Vec<f32>>>, frames: &mut Vec<Vec<Vec3>>, line: usize| -> Result<()> {
        for (i, b) in sk.bones.iter().enumerate() {
            if !b.dof.is_empty() && values[i].is_none() {
                return Err(Error::file(
                    amc,
                    format!("frame at line {line} has no values for bone '{}' (truncated?)", b.name),
                ));
            }
        }
        frames.push(pose_positions(&sk, values));
        values.iter_mut().for_each(|v| *v = None);
        Ok(())
    };
    for (i, raw) in text.lines().enumerate() {
        let ln = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with(':') {
            continue;
        }
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.len() == 1 && w[0].parse::<u64>().is_ok() {
            if in_frame {
                flush(&mut values, &mut frames, frame_line)?;
            }
            in_frame = true;
            frame_line = ln;
            continue;
        }
        if !in_frame {
            return Err(Error::file(amc, format!("line {ln}: bone values before the first frame number")));
        }
        let bi = *index.get(w[0]).ok_or_else(|| {
            Error::file(amc, format!("line {ln}: unknown bone '{}' (not in {})", w[0], asf.display()))
        })?;
        let want = sk.bones[bi].dof.len();
        if w.len() - 1 != want {
            return Err(Error::file(
                amc,
                format!("line {ln}: bone '{}' needs {want} values, found {}", w[0], w.len() - 1),
            ));
        }
        let v = w[1..]
            .iter()
            .map(|s| s.parse::<f32>().ok().filter(|v| v.is_finite()))
            .collect::<Option<Vec<f32>>>()
            .ok_or_else(|| Error::file(amc, format!("line {ln}: bone '{}' has a value that is not a number", w[0])))?;
        values[bi] = Some(v);
    }
    if in_frame {
        flush(&mut values, &mut frames, frame_line)?;
    }
    if frames.is_empty() {
        return Err(Error::file(amc, "no frames (not an AMC motion file?)"));
    }
    Ok(Clip {
        path: amc.to_path_buf(),
        format: "asf/amc",
        fps,
        joint_names: sk.bones.iter().map(|b| b.name.clone()).collect(),
        frames,
        unit_m: sk.m_per_unit,
        looped: false,
    })
}

fn pose_positions(sk: &Skeleton, values: &[Option<Vec<f32>>]) -> Vec<Vec3> {
    let n = sk.bones.len();
    let mut pos = vec![Vec3::ZERO; n];
    let mut end = vec![Vec3::ZERO; n];
    let mut rot = vec![Mat3::IDENTITY; n];
    for (i, b) in sk.bones.iter().enumerate() {
        let mut rxyz = [0.0f32; 3];
        let mut order = String::new();
        let mut t = Vec3::ZERO;
        if let Some(v) = &values[i] {
            for (k, &c) in b.dof.iter().enumerate() {
                match c {
                    0..=2 => {
                        order.push(['X', 'Y', 'Z'][c]);
                        rxyz[order.len() - 1] = v[k];
                    }
                    3..=5 => t[c - 3] = v[k],
                    _ => {}
                }
            }
        }
        let m = euler(&order, rxyz, sk.radians).unwrap_or(Mat3::IDENTITY);
        let local = b.axis * m * b.axis.transpose();
        match b.parent {
            None => {
                rot[i] = local;
                pos[i] = t * sk.m_per_unit;
                end[i] = pos[i];
            }
            Some(p) => {
                rot[i] = rot[p] * local;
                pos[i] = end[p];
                end[i] = pos[i] + rot[i] * (b.direction * b.length * sk.m_per_unit);
            }
        }
    }
    end
}
