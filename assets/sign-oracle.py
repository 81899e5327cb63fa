#!/usr/bin/env python3
"""What the limbs' depth signs are worth: a yardstick no user has. Plain
Python 3, no packages.

    python3 assets/sign-oracle.py TRUTH.json ESTIMATE.json [...]

Each TRUTH.json (synth's or `sillywalk import`'s, with its camera,
or each frame's) is
followed by the ESTIMATE.json (a lifting's or track's poses.json) of the
same frames; give as many pairs as there are sequences. Per frame and per
arm and leg, the estimate's limb is put to whichever of its depth-sign
alternatives lies nearest the truth (root-aligned, both joints' distances
summed): each segment mirrored or not through the plane that faces the
camera at its proximal joint (the ray from the camera's centre to that
joint its normal), which projects alike to within the depth's curvature.
Prints per sequence the root-aligned MPJPE (mm, the pelvis subtracted
from both, as `sillywalk eval`'s rel_mpjpe_mm) of the estimate as it is,
with only the distal segments (forearms, shins) put to their better sign,
and with whole limbs (all four alternatives); then the means."""
import json
import math
import sys

# (proximal, middle, distal) joints of each limb, HumanEva order.
CHAINS = [(3, 4, 5), (6, 7, 8), (9, 10, 11), (12, 13, 14)]


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def dist(a, b):
    return math.sqrt(dot(sub(a, b), sub(a, b)))


def mirror(p, at, eye):
    """p mirrored through the plane through `at` whose normal is the ray from `eye` to `at`."""
    ray = sub(at, eye)
    n = math.sqrt(dot(ray, ray))
    ray = [x / n for x in ray]
    d = dot(sub(p, at), ray)
    return [x - 2.0 * d * r for x, r in zip(p, ray)]


def load(path):
    with open(path) as f:
        d = json.load(f)
    frames = [[[c / 1000.0 for c in j] for j in fr["joints3d_mm"]] for fr in d["frames"]]
    return d, frames


def mpjpe(est, truth):
    total, n = 0.0, 0
    for a, t in zip(est, truth):
        for ja, jt in zip(a, t):
            total += dist(sub(ja, a[0]), sub(jt, t[0]))
            n += 1
    return 1000.0 * total / n


def oracle(est, truth, eyes):
    lower = [list(map(list, f)) for f in est]
    whole = [list(map(list, f)) for f in est]
    for k, (a, t) in enumerate(zip(est, truth)):
        eye = eyes[k]
        # The truth moved to the estimate's pelvis: root-aligned comparisons.
        tr = [add(sub(j, t[0]), a[0]) for j in t]
        for r, m, e in CHAINS:
            flipped = mirror(a[e], a[m], eye)
            if dist(flipped, tr[e]) < dist(a[e], tr[e]):
                lower[k][e] = flipped
            best = None
            for flip_mid in (False, True):
                mid = mirror(a[m], a[r], eye) if flip_mid else a[m]
                for flip_end in (False, True):
                    end = add(mid, sub(a[e], a[m]))
                    if flip_end:
                        end = mirror(end, mid, eye)
                    err = dist(mid, tr[m]) + dist(end, tr[e])
                    if best is None or err < best[0]:
                        best = (err, mid, end)
            whole[k][m], whole[k][e] = best[1], best[2]
    return lower, whole


def main(args):
    if len(args) < 2 or len(args) % 2:
        sys.exit("usage: sign-oracle.py TRUTH.json ESTIMATE.json [TRUTH.json ESTIMATE.json ...]")
    rows = []
    for tp, ep in zip(args[0::2], args[1::2]):
        td, truth = load(tp)
        _, est = load(ep)
        if len(est) != len(truth):
            sys.exit(f"sign-oracle.py: {ep} has {len(est)} frames, {tp} {len(truth)}")
        # Each frame's camera where the truth has one (a panning camera), else the sequence's.
        eyes = [(fr.get("camera") or td["camera"])["center"] for fr in td["frames"]]
        lower, whole = oracle(est, truth, eyes)
        row = (mpjpe(est, truth), mpjpe(lower, truth), mpjpe(whole, truth))
        rows.append(row)
        print(f"{ep}: as estimated {row[0]:.1f} mm, distal segments' signs put right {row[1]:.1f}, whole limbs' {row[2]:.1f}")
    means = [sum(r[i] for r in rows) / len(rows) for i in range(3)]
    print(f"mean over {len(rows)}: as estimated {means[0]:.1f} mm, distal segments' signs put right {means[1]:.1f}, "
          f"whole limbs' {means[2]:.1f}")


if __name__ == "__main__":
    main(sys.argv[1:])
