#!/usr/bin/env python3
"""An external rvbench method that is not rvbench: contour tiling.

A simple form of contour tiling (Keppel 1975; Fuchs, Kedem and Uselton
1977): each short-axis RV contour is resampled to N points by arc length,
consecutive contours are joined by a band of triangles between points of
equal index (the start of each contour rotated to the one that best matches
its neighbour), and the two end contours are closed by flat fans. No
extrapolation beyond the end slices.

Usage: loft_contours.py CONTOURS_JSON OUTPUT_OBJ [--points N]

Reads the rvbench contour JSON the runner writes (one frame; see
recon/docs/contour-format.md), writes a Wavefront OBJ mesh, outward
oriented. Python 3 standard library only. Exits 2 with a message on stderr
when the input has fewer than two contoured short-axis slices.
"""
import json
import math
import sys


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def to_patient(sl, ij):
    # Equation (1): P = IPP + X * column spacing * i + Y * row spacing * j.
    o = sl["image_position_patient"]
    x = sl["image_orientation_patient"][0:3]
    y = sl["image_orientation_patient"][3:6]
    row, col = sl["pixel_spacing"]
    i, j = ij
    return [o[k] + x[k] * col * i + y[k] * row * j for k in range(3)]


def resample(points, n):
    """n points at equal arc length along the closed polygon."""
    closed = points + [points[0]]
    lengths = [math.dist(closed[k], closed[k + 1]) for k in range(len(points))]
    total = sum(lengths)
    out, k, walked = [], 0, 0.0
    for q in range(n):
        target = total * q / n
        while walked + lengths[k] < target and k < len(lengths) - 1:
            walked += lengths[k]
            k += 1
        t = 0.0 if lengths[k] == 0 else (target - walked) / lengths[k]
        a, b = closed[k], closed[k + 1]
        out.append([a[m] + t * (b[m] - a[m]) for m in range(3)])
    return out


def signed_area(points, normal):
    s = [0.0, 0.0, 0.0]
    for k in range(len(points)):
        c = cross(points[k], points[(k + 1) % len(points)])
        s = [s[m] + c[m] for m in range(3)]
    return 0.5 * dot(s, normal)


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    n = int(argv[argv.index("--points") + 1]) if "--points" in argv else 64
    with open(argv[1]) as f:
        data = json.load(f)
    frame = data["frames"][0]
    layers = []
    normal = None
    for sl in frame["slices"]:
        if sl.get("view", "SAX") != "SAX":
            continue
        o = sl["image_orientation_patient"]
        nrm = cross(o[0:3], o[3:6])
        if normal is None:
            normal = nrm
        rv = [c for c in sl["contours"] if c["structure"] == "RV"]
        if not rv:
            continue
        # The largest RV region of the slice.
        best = max(rv, key=lambda c: abs(signed_area([to_patient(sl, p) for p in c["points_px"]], nrm)))
        pts = [to_patient(sl, p) for p in best["points_px"]]
        if signed_area(pts, normal) < 0:
            pts.reverse()
        layers.append((dot(sl["image_position_patient"], normal), resample(pts, n)))
    if len(layers) < 2:
        print("loft_contours.py: fewer than two contoured short-axis slices", file=sys.stderr)
        return 2
    layers.sort(key=lambda layer: layer[0])
    rings = [layers[0][1]]
    for _, ring in layers[1:]:
        prev = rings[-1]
        shift = min(range(n), key=lambda s: sum(math.dist(prev[q], ring[(q + s) % n]) ** 2
                                                 for q in range(0, n, 4)))
        rings.append(ring[shift:] + ring[:shift])
    vertices = [p for ring in rings for p in ring]
    faces = []
    for r in range(len(rings) - 1):
        for q in range(n):
            a, b = r * n + q, r * n + (q + 1) % n
            c, d = a + n, b + n
            faces += [(a, b, d), (a, d, c)]
    for r, flip in ((0, True), (len(rings) - 1, False)):
        centre = [sum(p[m] for p in rings[r]) / n for m in range(3)]
        vertices.append(centre)
        ci = len(vertices) - 1
        for q in range(n):
            a, b = r * n + q, r * n + (q + 1) % n
            faces.append((ci, b, a) if flip else (ci, a, b))
    volume = sum(dot(vertices[a], cross(vertices[b], vertices[c])) for a, b, c in faces) / 6
    if volume < 0:
        faces = [(a, c, b) for a, b, c in faces]
    with open(argv[2], "w") as f:
        f.write("# contour tiling of %s, %d points per contour\n" % (argv[1], n))
        for p in vertices:
            f.write("v %.17g %.17g %.17g\n" % tuple(p))
        for a, b, c in faces:
            f.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
