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
    # k rows of 3 uniforms: the numbers k draws of one centre each would take
    return _place(diameters, lambda r, k: rng.uniform(lo + r, hi - r, size=(k, 3)), rng, gap,
                  max_tries, f"box {lo}..{hi}")


def place_in_cylinder(diameters, centre, radius, z0, z1, rng, gap=0.0, max_tries=2000):
    """Centres inside the vertical cylinder (axis through ``centre`` xy, z0..z1)."""
    return _place(diameters, _cylinder_draw(centre, radius, z0, z1, rng), rng, gap, max_tries,
                  f"cylinder r={radius} z={z0}..{z1}")


def _cylinder_draw(centre, radius, z0, z1, rng):
    """draw(r, k): k centres of balls of radius r uniform in the part of the vertical
    cylinder (axis through ``centre`` xy, z0..z1) that holds them whole, each from three
    uniforms in turn (its radius, angle and height: rng.uniform's arithmetic, so a batch
    of k takes the numbers k draws of one would)."""
    cx, cy = float(centre[0]), float(centre[1])

    def draw(r, k):
        u = rng.random((k, 3))
        rr = (radius - r) * np.sqrt(u[:, 0])
        phi = 2 * np.pi * u[:, 1]
        zlo = z0 + r
        return np.column_stack([cx + rr * np.cos(phi), cy + rr * np.sin(phi),
                                zlo + ((z1 - r) - zlo) * u[:, 2]])
    return draw


#: uniforms one candidate centre takes, and the most candidates drawn and tested at once
DRAWS_PER_CENTRE = 3
MAX_BATCH = 64


def _place(diameters, draw, rng, gap, max_tries, what, obstacles=None, partial=False,
           max_batch=MAX_BATCH):
    """Random sequential addition of ``diameters`` (largest first) at centres from
    ``draw(r, k)``, clear of each other and of ``obstacles`` ((centres (m, 3), radii
    (m,)): balls already in the scene) by ``gap``. partial: return (centres, placed
    mask), leaving out the balls that found no room; otherwise raise PlacementError.

    Each ball tries up to max_tries centres in turn and takes the first that is free.
    They are drawn and tested in batches (1, 2, 4, ... up to max_batch): when one is
    taken, the generator is set back to just after it, so the centres, the choices and
    the generator's state after are those of drawing and testing one at a time
    (max_batch=1; a generator that cannot advance gets that)."""
    d = np.asarray(diameters, float)
    ox, orad = (np.zeros((0, 3)), np.zeros(0)) if obstacles is None else \
        (np.asarray(obstacles[0], float).reshape(-1, 3), np.asarray(obstacles[1], float))
    cell = max(d.max() if len(d) else 0.0, 2 * orad.max() if len(orad) else 0.0) + gap
    bits = rng.bit_generator
    if not hasattr(bits, "advance"):
        max_batch = 1
    grid = {}
    n = len(d)
    pos = np.zeros((n + len(ox), 3))
    rad = np.concatenate([d / 2, orad])
    pos[n:] = ox

    def key(c):
        return tuple(np.floor(c / cell).astype(int).tolist())

    for j in range(n, n + len(ox)):
        grid.setdefault(key(pos[j]), []).append(j)
    offsets = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)]

    def first_free(cs, r):
        """Index of the first centre of cs (radius r) that clears every ball in the 27
        cells around it (cells wider than any contact distance), or None."""
        for a, c in enumerate(cs):
            kx, ky, kz = key(c)
            near = []
            for o in offsets:
                near += grid.get((kx + o[0], ky + o[1], kz + o[2]), ())
            js = np.array(near, int)
            if not np.any(((pos[js] - c) ** 2).sum(axis=1) < (r + rad[js] + gap) ** 2):
                return a
        return None

    placed = np.zeros(n, bool)
    for idx in np.argsort(-d, kind="stable"):
        r = d[idx] / 2
        tried, batch = 0, 1
        while tried < max_tries:
            k = min(batch, max_tries - tried)
            before = bits.state if k > 1 else None
            cs = draw(r, k)
            hit = first_free(cs, r)
            if hit is not None:
                if hit < k - 1:                     # as if the rest were never drawn
                    bits.state = before
                    bits.advance(DRAWS_PER_CENTRE * (hit + 1))
                pos[idx] = cs[hit]
                placed[idx] = True
                grid.setdefault(key(cs[hit]), []).append(idx)
                break
            tried += k
            batch = min(2 * batch, max_batch)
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
