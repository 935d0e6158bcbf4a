"""Radial outline of a compressed sample by height, from snow-dem grain VTK files.

For each file: the grains are split into five equal height bins between the
lowest and highest grain; in each bin the radial extent is the 90th
percentile of (distance from the axis + radius). Printed relative to the
first file's (the start), as radial strain per bin, bottom first.
"""
import sys, math

def read(path):
    with open(path) as f:
        lines = f.read().split('\n')
    n = int(lines[4].split()[1])
    pts = [tuple(map(float, l.split())) for l in lines[5:5 + n]]
    i = lines.index('SCALARS radius double 1')
    rad = [float(x) for x in lines[i + 2:i + 2 + n]]
    return pts, rad

def profile(pts, rad, bins=5):
    cx = sum(p[0] for p in pts) / len(pts)
    cy = sum(p[1] for p in pts) / len(pts)
    zs = [p[2] for p in pts]
    lo, hi = min(zs), max(zs)
    out = []
    for b in range(bins):
        a, c = lo + (hi - lo) * b / bins, lo + (hi - lo) * (b + 1) / bins
        ext = sorted(math.hypot(p[0] - cx, p[1] - cy) + r for p, r in zip(pts, rad) if a <= p[2] <= c)
        out.append(ext[int(0.9 * (len(ext) - 1))])
    return out, hi - lo

files = sys.argv[1:]
base, h0 = profile(*read(files[0]))
for f in files:
    p, h = profile(*read(f))
    print(f.split('/')[-1], 'height %.4f' % (h / h0 - 1), 'radial strain by fifth, bottom first:',
          ' '.join('%+.3f' % (x / y - 1) for x, y in zip(p, base)))
