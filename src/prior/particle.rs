//! A particle of the filter: its pose, the poses before it, its prior's state.

use crate::body::{Pose, POSE_DIM};

/// Poses a particle remembers before its previous one.
pub const OLDER: usize = 2;
/// Numbers a prior may keep per particle (the walking prior's phase, rate,
/// basis coefficients and ground slope).
pub const STATE_LEN: usize = 9;

/// One particle: its pose, the poses before it, and its prior's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Particle {
    pub pose: Pose,
    /// The previous frame's pose (the motion cue and the velocity need it).
    pub prev: Pose,
    /// The poses before `prev`, newest first.
    pub older: [Pose; OLDER],
    /// How many poses of history are real (1 = only `prev`, and that may
    /// be a guess); the rest repeat the oldest known.
    pub known: u8,
    pub state: [f32; STATE_LEN],
}

impl Particle {
    /// A particle at `pose` that came from `prev`.
    pub fn new(pose: Pose, prev: Pose) -> Particle {
        Particle { pose, prev, older: [prev; OLDER], known: 1, state: [0.0; STATE_LEN] }
    }

    /// The particle moved on to `next`: its history shifts by one.
    pub fn advanced(&self, next: Pose) -> Particle {
        let mut older = [self.prev; OLDER];
        older[1..].copy_from_slice(&self.older[..OLDER - 1]);
        Particle { pose: next, prev: self.pose, older, known: (self.known + 1).min(OLDER as u8 + 1), state: self.state }
    }

    /// Its known poses, oldest first, ending with the current one.
    pub fn history(&self) -> Vec<Pose> {
        let mut h: Vec<Pose> =
            self.older[..(self.known as usize).saturating_sub(1).min(OLDER)].iter().rev().copied().collect();
        h.push(self.prev);
        h.push(self.pose);
        h
    }

    /// Moves the particle and its history by the same displacement (a
    /// search at this frame that keeps its velocities).
    pub fn shift_to(&mut self, q: Pose) {
        for k in 0..POSE_DIM {
            let d = q[k] - self.pose[k];
            self.prev[k] += d;
            for o in self.older.iter_mut() {
                o[k] += d;
            }
        }
        self.pose = q;
    }
}
