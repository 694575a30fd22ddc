#!/usr/bin/env python3
"""Write a model of ten separate closed meshes (UV spheres, tori and boxes of different
sizes) as an OBJ, for measuring and testing multi-part `patches`.

usage: make_parts.py OUT.obj [DETAIL]

DETAIL scales the tessellation: 1 gives about 2,000 triangles (examples/models/ten-parts.obj),
4.5 about 40,000 (the benchmark's ten-part model, kept out of the repository).
Deterministic: same arguments, same bytes.
"""
import math
import sys


def sphere(c, r, nu, nv):
    v = [(c[0], c[1] + r, c[2])]
    for j in range(1, nv):
        th = math.pi * j / nv
        for i in range(nu):
            ph = 2 * math.pi * i / nu
            v.append((c[0] + r * math.sin(th) * math.cos(ph), c[1] + r * math.cos(th),
                      c[2] + r * math.sin(th) * math.sin(ph)))
    v.append((c[0], c[1] - r, c[2]))
    last = len(v) - 1
    ring = lambda j, i: 1 + (j - 1) * nu + i % nu
    f = []
    for i in range(nu):
        f.append((0, ring(1, i + 1), ring(1, i)))
        f.append((last, ring(nv - 1, i), ring(nv - 1, i + 1)))
    for j in range(1, nv - 1):
        for i in range(nu):
            f.append((ring(j, i), ring(j, i + 1), ring(j + 1, i + 1)))
            f.append((ring(j, i), ring(j + 1, i + 1), ring(j + 1, i)))
    return v, f


def torus(c, big, small, nu, nv):
    v = []
    for i in range(nu):
        a = 2 * math.pi * i / nu
        for j in range(nv):
            b = 2 * math.pi * j / nv
            rr = big + small * math.cos(b)
            v.append((c[0] + rr * math.cos(a), c[1] + small * math.sin(b), c[2] + rr * math.sin(a)))
    idx = lambda i, j: (i % nu) * nv + j % nv
    f = []
    for i in range(nu):
        for j in range(nv):
            a, b, cc, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            f.append((a, cc, b))
            f.append((a, d, cc))
    return v, f


def box(c, h, n):
    """A box of half sizes h about c, each face an n x n grid, outward winding."""
    v, f, key = [], [], {}

    def vid(p):
        k = tuple(round(x, 12) for x in p)
        if k not in key:
            key[k] = len(v)
            v.append(p)
        return key[k]

    for axis in range(3):
        for side in (-1.0, 1.0):
            u_ax, w_ax = (axis + 1) % 3, (axis + 2) % 3
            grid = []
            for a in range(n + 1):
                row = []
                for b in range(n + 1):
                    p = [0.0, 0.0, 0.0]
                    p[axis] = side
                    p[u_ax] = -1 + 2 * a / n
                    p[w_ax] = -1 + 2 * b / n
                    row.append(vid(tuple(c[k] + p[k] * h[k] for k in range(3))))
                grid.append(row)
            for a in range(n):
                for b in range(n):
                    q = (grid[a][b], grid[a + 1][b], grid[a + 1][b + 1], grid[a][b + 1])
                    if side > 0:
                        f += [(q[0], q[1], q[2]), (q[0], q[2], q[3])]
                    else:
                        f += [(q[0], q[2], q[1]), (q[0], q[3], q[2])]
    return v, f


def main():
    out = sys.argv[1]
    d = float(sys.argv[2]) if len(sys.argv) > 2 else 1.0
    k = lambda x: max(3, int(round(x * d)))
    parts = [
        sphere((0, 0, 0), 1.0, k(16), k(8)),
        torus((3.2, 0, 0), 1.0, 0.3, k(20), k(8)),
        box((0, 0, 3.2), (0.9, 0.6, 0.5), k(4)),
        sphere((3.2, 0, 3.2), 0.6, k(12), k(6)),
        torus((-3.0, 0.2, 0), 0.7, 0.25, k(16), k(6)),
        box((-3.0, 0, 3.2), (0.4, 0.8, 0.4), k(3)),
        sphere((0, 0, -3.0), 0.45, k(10), k(5)),
        box((3.2, 0, -3.0), (0.6, 0.3, 0.6), k(3)),
        torus((-3.0, 0, -3.0), 0.5, 0.2, k(14), k(6)),
        sphere((0, 1.9, 0), 0.35, k(10), k(5)),
    ]
    lines = ["# ten-parts: ten separate closed meshes (spheres, tori, boxes), made by",
             "# examples/make_parts.py; public domain (CC0)."]
    off = 0
    tris = 0
    for v, f in parts:
        lines += ["v %.6f %.6f %.6f" % p for p in v]
        lines += ["f %d %d %d" % (a + off + 1, b + off + 1, c + off + 1) for a, b, c in f]
        off += len(v)
        tris += len(f)
    with open(out, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print("%s: %d parts, %d vertices, %d triangles" % (out, len(parts), off, tris))


if __name__ == "__main__":
    main()
