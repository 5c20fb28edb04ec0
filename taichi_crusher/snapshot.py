"""ParaView snapshots of a scene: VTK XML files written with meshio, two .pvd time series.

Each snapshot writes, under ``<out>/snapshots/``:

* ``balls_NNNN.vtu``: the active balls as points (vertex cells) with point data
  ``id``, ``diameter_m``, ``velocity_m_s`` (3), ``spin_rad_s`` (3, angular
  velocity), ``generation``, ``strength_pa`` (0: unbreakable), ``q_pa`` (the
  octahedral shear stress of the last force pass; NaN when breakage is off, the
  engine then keeps no ball stress) and ``q_over_strength`` (NaN where the
  strength is 0; the ball breaks at 0.9);
* ``<wall>_NNNN.vtu`` for every active surface-of-revolution wall (mantle,
  concave, housing, wall 2 until it is deleted): its profile swept about its
  axis in ``AROUND`` steps, triangulated, at the pose the engine gives for the
  snapshot time (the mantle gyrates and spins). Planes (the bin's lid) are
  infinite and left out.

Two time series list the files with their times (``timestep``, s), so ParaView
opens the whole run (File > Open):

* ``<out>/balls.pvd``: the balls files only, so a Glyph filter (Sphere, scale by
  ``diameter_m``, factor 1) on it draws the balls and nothing else;
* ``<out>/walls.pvd``: the wall files, a part per wall, shown as surfaces.

Both are rewritten after each snapshot, so a run that stops early still leaves
series that open. A frame without balls (all exited) has no balls file; ParaView
then keeps showing the last frame that has balls.
"""
import math
import os
from xml.sax.saxutils import quoteattr

import numpy as np

from . import breakage, io, walls

AROUND = 72               # segments of a revolution wall around its axis


def ball_mesh(sim):
    """meshio.Mesh of the active balls (m, m/s, rad/s, Pa); None when there are none."""
    import meshio
    data = sim.all_balls()
    keep = np.flatnonzero(data["active"] == 1)
    if len(keep) == 0:
        return None
    r = data["radius"][keep]
    strength = data["strength"][keep]
    if sim.breakage_criterion:
        sigma = sim.stresses()             # the engine's own stress (a fragment's own size)
        q = breakage.octahedral_shear(sigma[keep])
    else:
        q = np.full(len(keep), np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(strength > 0, q / np.where(strength > 0, strength, 1.0), np.nan)
    point_data = dict(id=data["ident"][keep].astype(np.int32), diameter_m=2.0 * r,
                      velocity_m_s=data["v"][keep], spin_rad_s=data["w"][keep],
                      generation=data["generation"][keep].astype(np.int32),
                      strength_pa=strength, q_pa=q, q_over_strength=ratio)
    return meshio.Mesh(data["x"][keep], [("vertex", np.arange(len(keep)).reshape(-1, 1))],
                       point_data=point_data)


def revolution_surface(profile, origin, frame, around=AROUND):
    """(points, triangles) of profile [(rho, zeta)] swept about frame's third axis
    through origin (world = origin + frame @ (rho cos t, rho sin t, zeta))."""
    prof = np.asarray(profile, float)
    t = 2.0 * math.pi * np.arange(around) / around
    local = np.stack([prof[:, None, 0] * np.cos(t), prof[:, None, 0] * np.sin(t),
                      np.broadcast_to(prof[:, None, 1], (len(prof), around))], axis=-1)
    points = np.asarray(origin, float) + local.reshape(-1, 3) @ np.asarray(frame, float).T
    i, j = np.meshgrid(np.arange(len(prof) - 1), np.arange(around), indexing="ij")
    i, j = i.ravel(), j.ravel()
    jn = (j + 1) % around
    a, b, c, d = i * around + j, (i + 1) * around + j, (i + 1) * around + jn, i * around + jn
    tri = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    p = points[tri]
    area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    return points, tri[area > 1e-14]           # drop the slivers where the profile meets the axis


def wall_meshes(sim, around=AROUND):
    """{name: meshio.Mesh} of the active revolution walls at the pose of sim.time."""
    import meshio
    out = {}
    for spec in sim.wall_specs():
        if not isinstance(spec, walls.Revolution) or not sim.wall_active(spec.name):
            continue
        origin, frame, _ = sim.wall_pose(spec.name, sim.time)
        points, tri = revolution_surface(spec.profile, origin, frame, around)
        out[spec.name] = meshio.Mesh(points, [("triangle", tri)])
    return out


def _write_vtu(mesh, path):
    """meshio VTU written atomically (io.write_through)."""
    import meshio
    io.write_through(path, lambda tmp: meshio.write(tmp, mesh, file_format="vtu"), ".vtu")


class Snapshots:
    """Snapshots every ``every_s`` of simulated time into ``out_dir`` (see the module).

    ``take(sim)`` writes one when sim.time has reached the next multiple of
    every_s (or ``force``); callers call it at the ends of their run chunks, so a
    snapshot lands at the first chunk end at or after each multiple.
    """

    def __init__(self, out_dir, every_s):
        self.out_dir = str(out_dir)
        self.folder = os.path.join(self.out_dir, "snapshots")
        self.every = float(every_s)
        self.next = 0.0
        self.entries = []             # (time, part name, relative path)
        self.parts = []               # part names in order of first appearance
        self.frames = 0
        self.last_time = None

    def state(self):
        """What a checkpoint keeps of the series (restore() takes it back)."""
        return dict(next=self.next, entries=self.entries, parts=self.parts, frames=self.frames,
                    last_time=self.last_time)

    def restore(self, state):
        self.next, self.parts, self.frames = state["next"], list(state["parts"]), state["frames"]
        self.entries = [tuple(e) for e in state["entries"]]
        self.last_time = state["last_time"]

    def take(self, sim, force=False):
        t = sim.time
        if t == self.last_time or not (force or t >= self.next - 1e-9 * self.every):
            return False
        os.makedirs(self.folder, exist_ok=True)
        meshes = {"balls": ball_mesh(sim), **wall_meshes(sim)}
        for name, mesh in meshes.items():
            if mesh is None:
                continue
            rel = f"snapshots/{name}_{self.frames:04d}.vtu"
            _write_vtu(mesh, os.path.join(self.out_dir, rel))
            if name not in self.parts:
                self.parts.append(name)
            self.entries.append((t, name, rel))
        self.frames += 1
        self.last_time = t
        self.next = (math.floor(t / self.every + 1e-9) + 1) * self.every
        self._write_pvd()
        return True

    def _write_pvd(self):
        for series in ("balls", "walls"):
            parts = [p for p in self.parts if (p == "balls") == (series == "balls")]
            lines = ['<?xml version="1.0"?>',
                     '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                     "  <Collection>"]
            for t, name, rel in self.entries:
                if name in parts:
                    lines.append(f'    <DataSet timestep="{t!r}" group="" '
                                 f'part="{parts.index(name)}" name={quoteattr(name)} '
                                 f'file={quoteattr(rel)}/>')
            lines += ["  </Collection>", "</VTKFile>", ""]
            io.write_text("\n".join(lines), os.path.join(self.out_dir, f"{series}.pvd"))


def read_pvd(path):
    """[(time, part name, absolute file path)] of a .pvd written here."""
    import xml.etree.ElementTree as ET
    folder = os.path.dirname(os.path.abspath(path))
    return [(float(d.get("timestep")), d.get("name"), os.path.join(folder, d.get("file")))
            for d in ET.parse(path).getroot().iter("DataSet")]
