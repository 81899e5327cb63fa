#!/usr/bin/env python3
"""How often an estimate points each arm and leg segment the same way in
depth as the truth does: the README's figures on depth hints ("Real
footage"). Plain Python 3, no packages.

    python3 assets/depth-sign-agreement.py TRUTH.json ESTIMATE.json

TRUTH.json is a truth (`sillywalk import pose2sim`); ESTIMATE.json is a
track's or lifting's poses.json, or a landmark file of MediaPipe's layout
(its `world_m`, in its camera's axes). Per segment (upper arm, forearm,
thigh, shin, each side), over the frames both have where the truth's
segment is over 5 cm deep: the fraction whose depth (child less parent,
along the camera's axis) has the truth's sign; for a landmark file also
by how deep its own segment is (its depth over its length).

    python3 assets/depth-sign-agreement.py TRUTH.json LANDMARKS.json KEYPOINTS

With the keypoints a track or lifting follows (an OpenPose folder of
BODY_25 or BODY_25B files, each frame's largest person, or a JSON of frames[].joints2d_px and confidence such as
synth's keypoints.json), also where the landmark file's detector saw the
limbs against them, as the fit's depth hints check it (HINT_AGREEMENT in
src/lift/fit.rs): its image landmarks mapped onto the keypoints' pixels by
one scale and offset (the medians over the frames of the limb joints'
spread ratio and centroid offset), each limb joint's distance from its
keypoint over the frame's keypoint spread (the limb joints' RMS distance
from their centroid); and the segments' depth signs right where both ends
lie within the agreement (the hints the fit counts) and where not."""
import json
import math
import sys

SEGMENTS = [("l_shoulder", "l_elbow"), ("l_elbow", "l_wrist"), ("r_shoulder", "r_elbow"), ("r_elbow", "r_wrist"),
            ("l_hip", "l_knee"), ("l_knee", "l_ankle"), ("r_hip", "r_knee"), ("r_knee", "r_ankle")]
BLAZEPOSE = {"l_shoulder": 11, "r_shoulder": 12, "l_elbow": 13, "r_elbow": 14, "l_wrist": 15, "r_wrist": 16,
             "l_hip": 23, "r_hip": 24, "l_knee": 25, "r_knee": 26, "l_ankle": 27, "r_ankle": 28}
MIN_DEPTH_M = 0.05
HINT_AGREEMENT = 0.3  # src/lift/fit.rs
MIN_CONFIDENCE = 0.05  # src/formats/joints2d.rs
LIMBS = ["l_shoulder", "l_elbow", "l_wrist", "r_shoulder", "r_elbow", "r_wrist",
         "l_hip", "l_knee", "l_ankle", "r_hip", "r_knee", "r_ankle"]
BODY_25 = {"l_shoulder": 5, "l_elbow": 6, "l_wrist": 7, "r_shoulder": 2, "r_elbow": 3, "r_wrist": 4,
           "l_hip": 12, "l_knee": 13, "l_ankle": 14, "r_hip": 9, "r_knee": 10, "r_ankle": 11}
BODY_25B = {"l_shoulder": 5, "l_elbow": 7, "l_wrist": 9, "r_shoulder": 6, "r_elbow": 8, "r_wrist": 10,
            "l_hip": 11, "l_knee": 13, "l_ankle": 15, "r_hip": 12, "r_knee": 14, "r_ankle": 16}


def openpose_layout(people):
    """BODY_25 or BODY_25B, told as sillywalk's reader tells them: the
    neck's distance from its shoulders' midpoint (and BODY_25's mid-hip's
    from its hips'), over the torso, in each layout; the median over people."""
    def misfit(k, neck, shoulders, hips, midhip=None):
        if any(k[3 * i + 2] < 0.3 for i in (neck, *shoulders, *hips)):
            return None
        p = lambda i: (k[3 * i], k[3 * i + 1])
        m = lambda a, b: ((p(a)[0] + p(b)[0]) / 2, (p(a)[1] + p(b)[1]) / 2)
        torso = max(math.dist(m(*shoulders), m(*hips)), 1.0)
        if midhip is None:
            return math.dist(p(neck), m(*shoulders)) / torso
        return (math.dist(p(neck), m(*shoulders)) + math.dist(p(midhip), m(*hips))) / (2 * torso)
    a = [x for k in people if (x := misfit(k, 1, (2, 5), (9, 12), 8)) is not None]
    b = [x for k in people if (x := misfit(k, 17, (5, 6), (11, 12))) is not None]
    return BODY_25B if b and (not a or median(b) < median(a)) else BODY_25


def read_keypoints(path, names):
    """{frame index: {limb joint: (x, y)}} of the keypoints seen."""
    import os
    import re
    out = {}
    if os.path.isdir(path):
        files = {}
        for k, name in enumerate(sorted(n for n in os.listdir(path) if n.endswith(".json"))):
            m = re.search(r"(\d+)(?:_keypoints)?\.json$", name)
            people = json.load(open(os.path.join(path, name))).get("people") or []
            files[int(m.group(1)) if m else k] = [p["pose_keypoints_2d"] for p in people]
        layout = openpose_layout([k for people in files.values() for k in people])

        def size(k):  # the person's box area × mean confidence (the subject: the largest)
            seen = [(k[3 * i], k[3 * i + 1], k[3 * i + 2]) for i in range(len(k) // 3) if k[3 * i + 2] >= MIN_CONFIDENCE]
            if len(seen) < 3:
                return 0
            xs, ys = [p[0] for p in seen], [p[1] for p in seen]
            return (max(xs) - min(xs)) * (max(ys) - min(ys)) * sum(p[2] for p in seen) / len(seen)
        for i, people in files.items():
            if people:
                kp = max(people, key=size)
                out[i] = {j: (kp[3 * q], kp[3 * q + 1]) for j, q in layout.items() if kp[3 * q + 2] >= MIN_CONFIDENCE}
        return out
    for f in json.load(open(path))["frames"]:
        px, conf = f.get("joints2d_px"), f.get("confidence")
        if px:
            out[f["index"]] = {j: tuple(px[names[j]]) for j in LIMBS
                               if px[names[j]] is not None and (conf is None or (conf[names[j]] or 0) > 0)}
    return out


def centroid_spread(a, b):
    both = [j for j in a if j in b]
    if len(both) < 4:
        return None
    res = []
    for p in (a, b):
        cx = sum(p[j][0] for j in both) / len(both)
        cy = sum(p[j][1] for j in both) / len(both)
        res.append(((cx, cy), math.sqrt(sum((p[j][0] - cx) ** 2 + (p[j][1] - cy) ** 2 for j in both) / len(both))))
    return res if res[0][1] > 1e-3 and res[1][1] > 1e-3 else None


def median(v):
    v = sorted(v)
    return v[len(v) // 2]


def agreement(est, keypoints):
    """{frame index: {limb joint: distance / spread}} of a landmark file's
    image joints against the keypoints, as src/lift/fit.rs's DepthHints::at."""
    image = {}
    for f in est["frames"]:
        lm = f.get("landmarks_px") if f else None
        if lm and f.get("world_m"):
            image[f["index"]] = {j: (lm[BLAZEPOSE[j]][0] + 0.5, lm[BLAZEPOSE[j]][1] + 0.5) for j in LIMBS
                                 if lm[BLAZEPOSE[j]][3] >= MIN_CONFIDENCE}
    pairs = {i: (image[i], keypoints[i]) for i in image if i in keypoints}
    cs = [c for c in (centroid_spread(d, k) for d, k in pairs.values()) if c]
    if not cs:
        return {}
    s = median([k[1] / d[1] for d, k in cs])
    o = [median([k[0][a] - s * d[0][a] for d, k in cs]) for a in (0, 1)]
    out = {}
    for i, (d, k) in pairs.items():
        c = centroid_spread(d, k)
        if c:
            spread = c[1][1]
            out[i] = {j: math.dist((s * d[j][0] + o[0], s * d[j][1] + o[1]), k[j]) / spread for j in d if j in k}
    return out


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    truth, est = (json.load(open(p)) for p in sys.argv[1:3])
    cam = truth["camera"]
    rot, centre = cam["rotation"], cam["center"]
    names = {n: i for i, n in enumerate(truth["joint_names"])}

    def depth(p_mm):  # camera-axis depth of a world point, metres
        return sum(rot[2][k] * (p_mm[k] / 1000.0 - centre[k]) for k in range(3))

    frames = {f["index"]: f for f in truth["frames"]}
    landmarks = "world_m" in json.dumps(est["frames"][:3])
    right = {s: [0, 0] for s in SEGMENTS}
    bins = [[0, 0] for _ in range(4)]
    agree = None
    if len(sys.argv) == 4:
        agree = agreement(est, read_keypoints(sys.argv[3], names))
    gated = [[0, 0], [0, 0]]  # the segments that count, those that do not: [n, right]
    for f in est["frames"]:
        if not f or f.get("index") not in frames:
            continue
        t = frames[f["index"]]["joints3d_mm"]
        for a, b in SEGMENTS:
            dt = depth(t[names[b]]) - depth(t[names[a]])
            if abs(dt) < MIN_DEPTH_M:
                continue
            if landmarks:
                w = f.get("world_m")
                if not w:
                    continue
                pa, pb = w[BLAZEPOSE[a]], w[BLAZEPOSE[b]]
                de = pb[2] - pa[2]
                frac = abs(de) / max(math.dist(pa, pb), 1e-9)
                k = min(int(frac / 0.2), 3) if frac < 0.4 else (2 if frac < 0.7 else 3)
                bins[k][0] += 1
                bins[k][1] += (de > 0) == (dt > 0)
                if agree is not None:
                    e = agree.get(f["index"], {})
                    g = gated[0 if e.get(a, 9) <= HINT_AGREEMENT and e.get(b, 9) <= HINT_AGREEMENT else 1]
                    g[0] += 1
                    g[1] += (de > 0) == (dt > 0)
            else:
                j = f["joints3d_mm"]
                de = depth(j[names[b]]) - depth(j[names[a]])
            right[(a, b)][0] += 1
            right[(a, b)][1] += (de > 0) == (dt > 0)
    total = [sum(v[0] for v in right.values()), sum(v[1] for v in right.values())]
    print(f"all segments: {total[1] / max(total[0], 1):.2f} of {total[0]} right")
    for (a, b), (n, r) in right.items():
        print(f"{a}-{b}: {r / max(n, 1):.2f} of {n}")
    if landmarks:
        for (lo, hi), (n, r) in zip([(0, 0.2), (0.2, 0.4), (0.4, 0.7), (0.7, 1.0)], bins):
            print(f"its segment {lo}-{hi} of its length deep: {r / max(n, 1):.2f} of {n}")
    if agree is not None:
        d = sorted(x for e in agree.values() for x in e.values())
        if d:
            q = lambda p: d[min(len(d) - 1, int(p * len(d)))]
            print(f"its limb joints from the keypoints, of their spread: median {q(0.5):.3f}, 90% within {q(0.9):.3f}, "
                  f"99% within {q(0.99):.3f} ({len(d)} joints, {len(agree)} frames)")
        for what, (n, r) in zip(["that count", "that do not"], gated):
            print(f"segments {what} (both ends within {HINT_AGREEMENT}): {r / max(n, 1):.2f} of {n} right")


if __name__ == "__main__":
    main()
