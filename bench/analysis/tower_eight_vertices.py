#!/usr/bin/env python3
"""How close can any 8-vertex mesh come to the synthetic round tower?

The peer benchmark asks for 2 x planes = 8 vertices on `citylod gen tower` (a closed cylinder, radius
4 m, height 15 m). This searches the 8-vertex shapes for the one with the least mean symmetric
distance to the cylinder (the average of the two mean surface distances on area-uniform samples, in
% of the bounding box diagonal, as `citylod eval` reports it): first the square prism and the square
antiprism (4 + 4 vertices, radius, twist and heights free), then every coordinate of the best one
(the convex hull of the 8 points). It writes the best prism and antiprism as OBJ files, to be
measured with `citylod eval TOWER_truth.obj OUT.obj`.

Needs python3-numpy and python3-scipy (Debian); not part of the build or the tests.
Usage: tower_eight_vertices.py OUT_DIR
"""
import sys

import numpy as np
from scipy.optimize import minimize
from scipy.spatial import ConvexHull

RADIUS, HEIGHT = 4.0, 15.0
DIAGONAL = np.sqrt(2 * (2 * RADIUS) ** 2 + HEIGHT**2)
rng = np.random.default_rng(1)


def cylinder_samples(n):
    wall_area, disk_area = 2 * np.pi * RADIUS * HEIGHT, np.pi * RADIUS**2
    n_wall = int(n * wall_area / (wall_area + 2 * disk_area))
    n_disk = (n - n_wall) // 2
    t, z = rng.uniform(0, 2 * np.pi, n_wall), rng.uniform(0, HEIGHT, n_wall)
    wall = np.c_[RADIUS * np.cos(t), RADIUS * np.sin(t), z]

    def disk(height):
        r, a = RADIUS * np.sqrt(rng.uniform(0, 1, n_disk)), rng.uniform(0, 2 * np.pi, n_disk)
        return np.c_[r * np.cos(a), r * np.sin(a), np.full(n_disk, height)]

    return np.vstack([wall, disk(0.0), disk(HEIGHT)])


TRUTH = cylinder_samples(20000)
BARYCENTRIC = rng.uniform(0, 1, (20000, 2))


def point_triangle_distance(p, a, b, c):
    # Closest point on a triangle (Ericson, Real-Time Collision Detection 5.1.5), over many points.
    ab, ac = b - a, c - a
    d1, d2 = (p - a) @ ab, (p - a) @ ac
    d3, d4 = (p - b) @ ab, (p - b) @ ac
    d5, d6 = (p - c) @ ab, (p - c) @ ac
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2

    def ratio(num, den):
        return num / np.where(den == 0, 1, den)

    total = va + vb + vc
    closest = a + np.outer(ratio(vb, total), ab) + np.outer(ratio(vc, total), ac)
    edge_bc = (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0)
    closest[edge_bc] = (b + np.outer(ratio(d4 - d3, (d4 - d3) + (d5 - d6)), c - b))[edge_bc]
    edge_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
    closest[edge_ac] = (a + np.outer(ratio(d2, d2 - d6), ac))[edge_ac]
    edge_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
    closest[edge_ab] = (a + np.outer(ratio(d1, d1 - d3), ab))[edge_ab]
    closest[(d6 >= 0) & (d5 <= d6)] = c
    closest[(d3 >= 0) & (d4 <= d3)] = b
    closest[(d1 <= 0) & (d2 <= 0)] = a
    return np.linalg.norm(p - closest, axis=1)


def cylinder_distance(p):
    r, z = np.hypot(p[:, 0], p[:, 1]), p[:, 2]
    inside = (r <= RADIUS) & (z >= 0) & (z <= HEIGHT)
    to_boundary = np.minimum(RADIUS - r, np.minimum(z, HEIGHT - z))
    outside = np.sqrt(np.maximum(r - RADIUS, 0) ** 2 + np.maximum(np.maximum(-z, z - HEIGHT), 0) ** 2)
    return np.where(inside, to_boundary, outside)


def mean_symmetric_pct(points):
    points = points.reshape(-1, 3)
    try:
        triangles = points[ConvexHull(points).simplices]
    except Exception:
        return 1e9
    forward = np.full(len(TRUTH), np.inf)
    for a, b, c in triangles:
        forward = np.minimum(forward, point_triangle_distance(TRUTH, a, b, c))
    areas = 0.5 * np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]), axis=1)
    quantiles = (np.arange(len(BARYCENTRIC)) + 0.5) / len(BARYCENTRIC)
    picked = triangles[np.searchsorted(np.cumsum(areas) / areas.sum(), quantiles)]
    u, v = BARYCENTRIC[:, 0], BARYCENTRIC[:, 1]
    flip = u + v > 1
    u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
    samples = picked[:, 0] + u[:, None] * (picked[:, 1] - picked[:, 0]) + v[:, None] * (picked[:, 2] - picked[:, 0])
    return 50.0 * (forward.mean() + cylinder_distance(samples).mean()) / DIAGONAL


def square_pair(radius, twist, z_bottom, z_top):
    angles = np.arange(4) * np.pi / 2
    bottom = np.c_[radius * np.cos(angles), radius * np.sin(angles), np.full(4, z_bottom)]
    top = np.c_[radius * np.cos(angles + twist), radius * np.sin(angles + twist), np.full(4, z_top)]
    return np.vstack([bottom, top])


def write_obj(points, path):
    points = points.reshape(-1, 3)
    centre = points.mean(axis=0)
    with open(path, "w") as out:
        for p in points:
            out.write("v %.6f %.6f %.6f\n" % tuple(p))
        for t in ConvexHull(points).simplices:
            a, b, c = points[t]
            if np.dot(np.cross(b - a, c - a), a - centre) < 0:
                t = [t[0], t[2], t[1]]
            out.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else "."
    best = None
    for name, twist in (("prism", 0.0), ("antiprism", np.pi / 4)):
        fit = minimize(lambda q: mean_symmetric_pct(square_pair(*q)), [4.3, twist, 0.3, HEIGHT - 0.3],
                       method="Nelder-Mead", options={"maxiter": 400, "xatol": 1e-4, "fatol": 1e-6})
        print(f"{name}: radius {fit.x[0]:.3f} m, twist {np.degrees(fit.x[1]):.1f} deg, "
              f"heights {fit.x[2]:.3f}-{fit.x[3]:.3f} m: {fit.fun:.3f}% of the diagonal")
        write_obj(square_pair(*fit.x), f"{out_dir}/tower8_{name}.obj")
        if best is None or fit.fun < best.fun:
            best = fit
    free = minimize(mean_symmetric_pct, square_pair(*best.x).ravel(), method="Nelder-Mead",
                    options={"maxfev": 2000, "xatol": 1e-4, "fatol": 1e-7, "adaptive": True})
    print(f"every coordinate free, from the best of the two ({free.nfev} evaluations): {free.fun:.3f}% of the diagonal")


if __name__ == "__main__":
    main()
