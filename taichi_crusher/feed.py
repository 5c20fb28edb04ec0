"""Seeded feed generation: non-overlapping spheres placed in a region.

Random sequential addition with a hash grid: each candidate centre, drawn
uniformly in the region, is kept if it overlaps no ball already placed.
Diameters are drawn first (uniform in [d_min, d_max] by default) and placed
largest first, which packs denser before the attempts run out.
"""
import numpy as np


class PlacementError(RuntimeError):
    pass


#: choke mode: room above the choke level where new feed is dropped, and between that
#: slab and the bin's lid, in largest feed diameters
TOP_UP_SLAB_BALLS = 2.0
LID_CLEARANCE_BALLS = 1.0


def choke_bin_height(level, d_max):
    """Height (m) of a choke-fed bin: the choke level (m above the concave top), the
    top-up slab and the lid clearance."""
    return level + (TOP_UP_SLAB_BALLS + LID_CLEARANCE_BALLS) * d_max


def uniform_diameters(n, d_min, d_max, rng):
    """n diameters uniform in [d_min, d_max] (m)."""
    return rng.uniform(d_min, d_max, size=n)


def place_in_box(diameters, lo, hi, rng, gap=0.0, max_tries=2000):
    """Centres for ``diameters`` (m) inside the box lo..hi without overlap.

    gap: extra clearance between balls (m). Raises PlacementError if the box
    is too crowded.
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return _place(diameters, lambda r, k: rng.uniform(lo + r, hi - r, size=(k, 3)), rng, gap,
                  max_tries, f"box {lo}..{hi}")


def place_in_cylinder(diameters, centre, radius, z0, z1, rng, gap=0.0, max_tries=2000):
    """Centres inside the vertical cylinder (axis through ``centre`` xy, z0..z1)."""
    return _place(diameters, _cylinder_draw(centre, radius, z0, z1, rng), rng, gap, max_tries,
                  f"cylinder r={radius} z={z0}..{z1}")


def _cylinder_draw(centre, radius, z0, z1, rng):
    """draw(r, k): k centres of balls of radius r uniform in the part of the vertical
    cylinder (axis through ``centre`` xy, z0..z1) that holds them whole."""
    cx, cy = float(centre[0]), float(centre[1])

    def draw(r, k):
        rr = (radius - r) * np.sqrt(rng.uniform(0, 1, k))
        phi = rng.uniform(0, 2 * np.pi, k)
        return np.column_stack([cx + rr * np.cos(phi), cy + rr * np.sin(phi),
                                rng.uniform(z0 + r, z1 - r, k)])
    return draw


def _place(diameters, draw, rng, gap, max_tries, what, obstacles=None, partial=False):
    """Random sequential addition of ``diameters`` (largest first) at centres from
    ``draw(r, 1)``, clear of each other and of ``obstacles`` ((centres (m, 3), radii
    (m,)): balls already in the scene) by ``gap``. partial: return (centres, placed
    mask), leaving out the balls that found no room; otherwise raise PlacementError."""
    d = np.asarray(diameters, float)
    ox, orad = (np.zeros((0, 3)), np.zeros(0)) if obstacles is None else \
        (np.asarray(obstacles[0], float).reshape(-1, 3), np.asarray(obstacles[1], float))
    cell = max(d.max() if len(d) else 0.0, 2 * orad.max() if len(orad) else 0.0) + gap
    grid = {}
    n = len(d)
    pos = np.zeros((n + len(ox), 3))
    rad = np.concatenate([d / 2, orad])
    pos[n:] = ox
    for j in range(n, n + len(ox)):
        grid.setdefault(tuple(np.floor(pos[j] / cell).astype(int)), []).append(j)
    offsets = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)]

    def free(c, r):
        key = np.floor(c / cell).astype(int)
        for o in offsets:
            for j in grid.get((key[0] + o[0], key[1] + o[1], key[2] + o[2]), ()):
                if np.sum((pos[j] - c) ** 2) < (r + rad[j] + gap) ** 2:
                    return False
        return True

    placed = np.zeros(n, bool)
    for idx in np.argsort(-d, kind="stable"):
        r = d[idx] / 2
        for attempt in range(max_tries):
            c = draw(r, 1)[0]
            if free(c, r):
                pos[idx] = c
                placed[idx] = True
                grid.setdefault(tuple(np.floor(c / cell).astype(int)), []).append(idx)
                break
        else:
            if not partial:
                raise PlacementError(f"could not place ball {idx} (d = {d[idx] * 1e3:.2f} mm) in "
                                     f"the {what} after {max_tries} attempts: the region is too "
                                     f"crowded")
    return (pos[:n], placed) if partial else pos[:n]


def psd_diameters(n, sizes_mm, passing_pct, rng):
    """n diameters (m) whose mass distribution follows a cumulative PSD table (sieve
    sizes mm ascending, % passing by mass): a size class [s_i, s_i+1] is drawn with
    probability proportional to its mass share over the mean d^3 of a diameter
    uniform in it, then the diameter uniform in the class."""
    s = np.asarray(sizes_mm, float) * 1e-3
    f = np.diff(np.asarray(passing_pct, float))
    if len(s) < 2 or np.any(np.diff(s) <= 0) or np.any(f < 0) or f.sum() <= 0:
        raise ValueError("a feed PSD needs ascending sizes and non-decreasing % passing")
    lo, hi = s[:-1], s[1:]
    mean_d3 = (hi ** 4 - lo ** 4) / (4 * (hi - lo))
    w = f / mean_d3
    k = rng.choice(len(w), size=n, p=w / w.sum())
    return rng.uniform(lo[k], hi[k])


def top_up(diameters, centre, radius, z0, z1, others, rng, gap):
    """Centres for new feed balls in the cylinder (axis through ``centre`` xy, radius,
    z0..z1), clear of the balls already there (``others``: centres, radii) by gap;
    returns (centres, placed mask): balls without room are left for the next top-up."""
    return _place(diameters, _cylinder_draw(centre, radius, z0, z1, rng), rng, gap, 200,
                  "feed bin", obstacles=others, partial=True)


def crusher_feed(n, d_min, d_max, seed, geo):
    """The crusher's feed: n diameters uniform in [d_min, d_max] (m) and centres in the
    feed bin of geometry ``geo`` (from 2 mm above the concave top to the bin top),
    seeded. Raises PlacementError when they do not fit."""
    rng = np.random.default_rng(seed)
    d = uniform_diameters(n, d_min, d_max, rng)
    x = place_in_cylinder(d, (0.0, 0.0), geo.bin_radius, geo.z_top + 0.002,
                          geo.z_top + geo.bin_height, rng, gap=0.05 * d.min())
    return d, x


def box_feed(n, d_min, d_max, seed, size):
    """The settling box's feed: n diameters uniform in [d_min, d_max] (m) and centres in
    the box 0..size (m), seeded. Raises PlacementError when they do not fit."""
    rng = np.random.default_rng(seed)
    d = uniform_diameters(n, d_min, d_max, rng)
    return d, place_in_box(d, [0, 0, 0], size, rng, gap=0.05 * d.min())
