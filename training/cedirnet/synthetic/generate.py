"""Synthetic hanging-cloth samples in the ICRA 2024 Cloth Competition dataset format.

Each sample: a random rectangular cloth (towel- or shirt-like proportions) is pinned at
one vertex (a corner or a random boundary point) at the left (holding) gripper's TCP,
simulated to rest (:mod:`.cloth_sim`), turned about the vertical through the held point
(mostly facing the camera), and rendered with the real camera's intrinsics and pose
over a background cut from real frames of the cell (:mod:`.render`).  Written per
sample (SPEC §3)::

    sample_NNNNNN/observation_start/image_left.png             RGB 8-bit
    sample_NNNNNN/observation_start/depth_map.tiff             float32 camera Z (m)
    sample_NNNNNN/observation_start/cloth_mask.png             uint8 0/255 (ours)
    sample_NNNNNN/observation_start/camera_intrinsics.json     scaled to the image size
    sample_NNNNNN/observation_start/camera_pose_in_world.json  copied from the template
    sample_NNNNNN/observation_start/arm_{left,right}_pose_in_world.json       copied
    sample_NNNNNN/observation_start/arm_{left,right}_tcp_pose_in_world.json   copied;
                                    the left TCP's position = the simulated held point
    sample_NNNNNN/grasp/grasp_pose.json                        world frame
    sample_NNNNNN/grasp/grasp_annotation.json                  clicked_point_frontal, grasp_depth
    sample_NNNNNN/synthetic.json                               generator parameters (ours)

Labelling rule (the grasp that unfolds the cloth)
-------------------------------------------------
The held point lies on the cloth's boundary.  Its two neighbouring corners along the
boundary are the candidates: for a held corner, the two adjacent corners (one along
the width edge, one along the height edge); for a held non-corner boundary point, the
two corners at the ends of the edge it lies on.  The candidate at the end of the
longer boundary segment from the held point (for a corner: along the longer cloth
edge) comes first: held together with the current point, it spreads that edge.  The
first candidate that is visible from the camera is the grasp point.  A candidate is
visible when some pixel within a few pixels (8 at full resolution, at least 2) of its
projection shows, in the z-buffer, one of the triangles of its corner region (the
2 x 2 grid quads at the corner, about 3-5 cm square) or cloth within 1 cm of the
corner's depth (the simulation has no self-collision, so layers may lie in each
other).  If neither is visible, the resting cloth is turned by 180 degrees about the
vertical through the held point (still at rest) and rendered once more; if neither is
visible then either, the attempt is skipped (logged, counted in generation.json).

The clicked point is the nearest such pixel to the corner's projection; the surface
point is that pixel's centre unprojected at its rendered depth, so projecting it gives
the clicked point exactly.  Grasp orientation: the approach axis z is minus the
interpolated surface normal there, turned to point away from the camera, made
horizontal (the dataset's annotations have Y along world Z exactly, so z is
horizontal; with ``--tilted-approach`` z keeps its vertical component and Y is world +Z
made orthogonal to z); where the normal is too close to vertical, or its horizontal
part does not point away from the camera, z is the horizontal viewing ray.
Y = world +Z (orthogonalised), X = Y x Z; position = surface point + grasp_depth * z
with grasp_depth ~ U(0.03, 0.06) m.

Determinism: attempt k of a run with seed S uses ``numpy.random.default_rng([S, k])``;
skipped attempts are followed by the next attempt number, so the same seed (and the
same options) writes identical files.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from ..geometry import Intrinsics, Pose, read_pose, write_pose
from . import cloth_sim, render

log = logging.getLogger(__name__)

DATA = Path("/work/shared/data/icra2024")
DEFAULT_TEMPLATE = DATA / "sample_000005"

# Real frames of the cell used as backgrounds, with the box (u0, v0, u1, v1; full-res
# pixels) of the real cloth hanging in them, which is painted over before use.
DEFAULT_BACKGROUNDS = (
    (DATA / "sample_000005" / "observation_start" / "image_left.png", (985, 175, 1225, 790)),
    (DATA / "sample_000004" / "observation_start" / "image_right.png", (910, 170, 1110, 700)),
)

RULE = (
    "grasp = the boundary-neighbour corner of the held point at the end of the longer boundary "
    "segment from it (held corner: the adjacent corner along the longer cloth edge; held edge "
    "point: the corner at the far end of the longer part of its edge), else the other neighbour "
    "corner if only that one is visible; skip if neither is visible. Approach z = -surface normal "
    "pointing away from the camera, horizontal; Y = world +Z, X = Y x Z; position = surface point "
    "+ grasp_depth * z."
)

TEMPLATE_FILES = (
    "camera_pose_in_world.json",
    "arm_left_pose_in_world.json",
    "arm_right_pose_in_world.json",
    "arm_left_tcp_pose_in_world.json",
    "arm_right_tcp_pose_in_world.json",
)


class SkipSample(Exception):
    """An attempt that does not give a usable sample; the message is the reason key."""

    def __init__(self, reason: str, detail: str = ""):
        super().__init__(reason)
        self.reason = reason
        self.detail = detail


# --------------------------------------------------------------------------- inputs

@dataclass
class Template:
    directory: Path
    intrinsics: Intrinsics  # full resolution
    camera: Pose
    left_tcp: Pose
    poses: dict  # file name -> Pose, for TEMPLATE_FILES

    @staticmethod
    def read(sample_dir: Path) -> "Template":
        obs = Path(sample_dir) / "observation_start"
        poses = {name: read_pose(obs / name) for name in TEMPLATE_FILES}
        return Template(
            Path(sample_dir),
            Intrinsics.read(obs / "camera_intrinsics.json"),
            poses["camera_pose_in_world.json"],
            poses["arm_left_tcp_pose_in_world.json"],
            poses,
        )


def _inpaint_box(img: np.ndarray, box: tuple[int, int, int, int], rng: np.random.Generator, band: int = 40) -> np.ndarray:
    """Paints over a box: per row, a linear blend between the median colours of the
    `band` columns left and right of it (the cell's horizontal shelves continue), lightly
    smoothed along the columns, plus mild noise.  No cloth and no copied objects remain."""
    h, w = img.shape[:2]
    u0, v0, u1, v1 = box
    u0, u1 = max(u0, 1), min(u1, w - 1)
    v0, v1 = max(v0, 0), min(v1, h)
    out = img.astype(np.float32)
    left = np.median(out[v0:v1, max(0, u0 - band) : u0], axis=1)  # (rows, 3)
    right = np.median(out[v0:v1, u1 : min(w, u1 + band)], axis=1)
    k = 5  # smooth the row colours over a few rows
    pad = lambda a: np.pad(a, ((k // 2, k // 2), (0, 0)), mode="edge")
    kern = np.ones(k, dtype=np.float32) / k
    left = np.stack([np.convolve(pad(left)[:, c], kern, mode="valid") for c in range(3)], axis=1)
    right = np.stack([np.convolve(pad(right)[:, c], kern, mode="valid") for c in range(3)], axis=1)
    t = np.linspace(0.0, 1.0, u1 - u0, dtype=np.float32)[None, :, None]
    fill = left[:, None, :] * (1 - t) + right[:, None, :] * t
    fill += rng.normal(0.0, 2.0, fill.shape).astype(np.float32)
    out[v0:v1, u0:u1] = fill
    return np.clip(out + 0.5, 0, 255).astype(np.uint8)


class Backgrounds:
    """Background images: random crops (aspect of the output), flips, resize to the
    output size, brightness/contrast jitter."""

    def __init__(self, directory: Path | None = None):
        self._cache: dict[int, np.ndarray] = {}
        if directory is None:
            self.paths = [p for p, _ in DEFAULT_BACKGROUNDS]
            self.boxes = [b for _, b in DEFAULT_BACKGROUNDS]
        else:
            d = Path(directory)
            exts = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp"}
            self.paths = sorted(p for p in d.rglob("*") if p.is_file() and p.suffix.lower() in exts)
            self.boxes = [None] * len(self.paths)
            if not self.paths:
                raise FileNotFoundError(f"--backgrounds {d}: no images (.png/.jpg/...) found")
        for p in self.paths:
            name = p.name.lower()
            if "grasp" in name or name.startswith("depth_image"):
                raise ValueError(f"{p}: annotated or depth images are not usable as backgrounds")

    def _image(self, k: int) -> np.ndarray:
        if k not in self._cache:
            img = np.asarray(Image.open(self.paths[k]).convert("RGB"))
            if self.boxes[k] is not None:
                # the box is in full-resolution (2208 x 1242) pixels of the real frame
                sx, sy = img.shape[1] / 2208.0, img.shape[0] / 1242.0
                u0, v0, u1, v1 = self.boxes[k]
                box = (int(u0 * sx), int(v0 * sy), int(np.ceil(u1 * sx)), int(np.ceil(v1 * sy)))
                img = _inpaint_box(img, box, np.random.default_rng(k))
            if len(self.paths) > 16:  # user folders: keep memory bounded
                self._cache.clear()
            self._cache[k] = img
        return self._cache[k]

    def sample(self, rng: np.random.Generator, width: int, height: int) -> np.ndarray:
        k = int(rng.integers(len(self.paths)))
        img = self._image(k)
        h, w = img.shape[:2]
        aspect = width / height * rng.uniform(0.9, 1.1)
        frac = rng.uniform(0.45, 1.0)
        cw = min(w, frac * w)
        ch = cw / aspect
        if ch > h:
            ch = h
            cw = min(w, ch * aspect)
        u0 = rng.uniform(0, w - cw)
        v0 = rng.uniform(0, h - ch)
        crop = Image.fromarray(img).crop((int(u0), int(v0), int(u0 + cw), int(v0 + ch)))
        crop = crop.resize((width, height), Image.BILINEAR)
        out = np.asarray(crop, dtype=np.float32)
        if rng.random() < 0.5:
            out = out[:, ::-1]
        if rng.random() < 0.1:
            out = out[::-1]
        gain = rng.uniform(0.6, 1.3)
        contrast = rng.uniform(0.8, 1.2)
        mean = out.mean()
        out = (out - mean) * contrast + mean * gain
        return np.clip(out, 0, 255).astype(np.uint8)


# --------------------------------------------------------------------------- scene

def gripper_meshes(tcp: Pose, colour: np.ndarray) -> list[render.FlatMesh]:
    """A crude parallel gripper around the TCP (TCP frame: z approach, x closing):
    two closed fingers, a palm and a wrist, as boxes."""
    parts = [
        ((0.003, -0.011, -0.045), (0.013, 0.011, 0.004)),
        ((-0.013, -0.011, -0.045), (-0.003, 0.011, 0.004)),
        ((-0.045, -0.035, -0.10), (0.045, 0.035, -0.045)),
        ((-0.04, -0.04, -0.24), (0.04, 0.04, -0.10)),
    ]
    out = []
    for k, (lo, hi) in enumerate(parts):
        v, f = render.box_mesh(lo, hi)
        shade = 1.0 if k < 3 else 1.15
        out.append(render.FlatMesh(tcp.apply(v), f, np.clip(colour * shade, 0, 1)))
    return out


def _turn_about_vertical(positions: np.ndarray, pivot: np.ndarray, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return (positions - pivot) @ rz.T + pivot


def face_camera(positions: np.ndarray, pivot: np.ndarray, camera: Pose, rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """Turns the resting cloth about the vertical through `pivot` so that its broad
    horizontal axis lies within +-60 degrees of the camera's image plane (85 %), or at
    any angle (15 %), either side towards the camera.  Gravity and the pin are invariant
    under this turn, so the cloth stays at rest."""
    rel = positions[:, :2] - pivot[:2]
    cov = rel.T @ rel
    evals, evecs = np.linalg.eigh(cov)
    axis = evecs[:, 1]
    current = np.arctan2(axis[1], axis[0])
    right = camera.rotation[:2, 0]
    target_base = np.arctan2(right[1], right[0])
    spread = np.radians(60.0) if rng.random() < 0.85 else np.radians(90.0)
    target = target_base + rng.uniform(-spread, spread) + (np.pi if rng.random() < 0.5 else 0.0)
    angle = float(target - current)
    return _turn_about_vertical(positions, pivot, angle), angle


# --------------------------------------------------------------------------- labelling

def candidate_corners(mesh: cloth_sim.ClothMesh, held: int) -> list[tuple[int, float, str]]:
    """The held point's two neighbouring corners along the boundary, as (vertex, boundary
    distance from the held point, edge name), the longer segment first."""
    nu, nv = mesh.nu, mesh.nv
    r, c = divmod(held, nu)
    du = mesh.width / (nu - 1)
    dv = mesh.height / (nv - 1)
    on_row = r in (0, nv - 1)
    on_col = c in (0, nu - 1)
    if not (on_row or on_col):
        raise ValueError(f"vertex {held} (row {r}, column {c}) is not on the boundary")
    cands = []
    if on_row and on_col:  # a corner: the other ends of its two edges
        cands.append((mesh.index(r, nu - 1 - c), mesh.width, "width edge"))
        cands.append((mesh.index(nv - 1 - r, c), mesh.height, "height edge"))
    elif on_row:
        cands.append((mesh.index(r, 0), c * du, "towards column 0"))
        cands.append((mesh.index(r, nu - 1), (nu - 1 - c) * du, f"towards column {nu - 1}"))
    else:
        cands.append((mesh.index(0, c), r * dv, "towards row 0"))
        cands.append((mesh.index(nv - 1, c), (nv - 1 - r) * dv, f"towards row {nv - 1}"))
    cands.sort(key=lambda t: -t[1])  # stable: ties keep the width edge / lower index first
    return cands


def corner_faces(mesh: cloth_sim.ClothMesh, corner: int, quads: int = 2) -> np.ndarray:
    """Indices of the triangles of the `quads` x `quads` grid quads at a corner vertex
    (the corner region: about 3-5 cm square for quads = 2)."""
    r, c = divmod(corner, mesh.nu)
    sr = 1 if r == 0 else -1
    sc = 1 if c == 0 else -1
    region = np.array([mesh.index(r + sr * a, c + sc * b) for a in range(quads + 1) for b in range(quads + 1)])
    return np.nonzero(np.all(np.isin(mesh.faces, region), axis=1))[0]


def find_visible_pixel(raster: render.Raster, faces: np.ndarray, uv: np.ndarray, radius: int,
                       depth: float | None = None, n_cloth_faces: int | None = None, depth_tol: float = 0.01) -> tuple[int, int] | None:
    """The pixel within `radius` of `uv` (u, v) that shows the corner: one of `faces`
    (the corner region), or, with `depth` given, any cloth triangle (index below
    `n_cloth_faces`) within `depth_tol` metres of that camera depth (layers lying on
    each other); the nearest such pixel, None if there is none (occluded or outside)."""
    h, w = raster.triangle.shape
    u, v = float(uv[0]), float(uv[1])
    if not (np.isfinite(u) and np.isfinite(v)):
        return None
    u0, u1 = max(0, int(np.floor(u)) - radius), min(w - 1, int(np.ceil(u)) + radius)
    v0, v1 = max(0, int(np.floor(v)) - radius), min(h - 1, int(np.ceil(v)) + radius)
    if u0 > u1 or v0 > v1:
        return None
    win = raster.triangle[v0 : v1 + 1, u0 : u1 + 1]
    hit = np.isin(win, faces)
    if depth is not None:
        cloth = (win >= 0) if n_cloth_faces is None else ((win >= 0) & (win < n_cloth_faces))
        hit |= cloth & (np.abs(raster.depth[v0 : v1 + 1, u0 : u1 + 1] - depth) < depth_tol)
    if not hit.any():
        return None
    vv, uu = np.nonzero(hit)
    uu, vv = uu + u0, vv + v0
    d2 = (uu - u) ** 2 + (vv - v) ** 2
    k = int(np.argmin(d2))
    if d2[k] > radius * radius:
        return None
    return int(uu[k]), int(vv[k])


def grasp_rotation(approach: np.ndarray, ray: np.ndarray, horizontal: bool = True) -> tuple[np.ndarray, bool]:
    """Grasp rotation [x y z] for an approach direction (unit, pointing away from the
    camera) and the viewing ray (camera -> point): Y = world +Z (orthogonalised), X = Y x Z.
    Returns (R, fallback) where fallback says the horizontal viewing ray was used."""
    ez = np.array([0.0, 0.0, 1.0])
    ray_h = ray - ray[2] * ez
    ray_h /= np.linalg.norm(ray_h)
    fallback = False
    if horizontal:
        z = approach - approach[2] * ez
        nz = np.linalg.norm(z)
        if nz < 0.3 or float(z @ ray_h) / max(nz, 1e-12) < 0.2:
            z, fallback = ray_h, True
        else:
            z = z / nz
    else:
        z = approach / np.linalg.norm(approach)
        if abs(z[2]) > 0.95 or float(z @ ray) < 0.1:
            z, fallback = ray_h, True
    y = ez - (ez @ z) * z
    y /= np.linalg.norm(y)
    x = np.cross(y, z)
    return np.stack([x, y, z], axis=1), fallback


# --------------------------------------------------------------------------- one sample

@dataclass
class Options:
    scale: float = 1.0
    horizontal_approach: bool = True
    draw_gripper: bool = True


def _write_png(path: Path, arr: np.ndarray) -> None:
    Image.fromarray(arr).save(path, compress_level=3)


def make_sample(rng: np.random.Generator, template: Template, backgrounds: Backgrounds, opts: Options) -> dict:
    """Simulates, renders and labels one sample; returns the arrays and JSON payloads
    (raises SkipSample)."""
    intr = render.scaled_intrinsics(template.intrinsics, opts.scale)
    cam = template.camera
    # The holding TCP: around the template's, as in the protocol's holding configurations.
    tcp_pos = template.left_tcp.position + np.array([rng.uniform(-0.03, 0.03), rng.uniform(-0.12, 0.12), rng.uniform(-0.04, 0.04)])
    tcp = Pose(template.left_tcp.rotation, tcp_pos)
    hc = cloth_sim.random_hanging_cloth(rng, tcp_pos)
    if not hc.sim.settled and hc.sim.max_speed > 0.15:
        raise SkipSample("not_at_rest", f"max vertex speed {hc.sim.max_speed:.3f} m/s after {hc.sim.steps} steps")
    positions, turn = face_camera(hc.positions, tcp_pos, cam, rng)
    texture, tex_kind = render.make_texture(rng)
    lighting = render.Lighting.random(rng)
    bg_rgb = backgrounds.sample(rng, intr.width, intr.height)
    wall = rng.uniform(1.6, 2.5)
    bg_depth = render.background_depth(cam, intr, wall, wall_yaw=rng.uniform(-0.3, 0.3), table_z=rng.uniform(-0.03, 0.01))
    bg_depth *= 1.0 + np.float32(0.003) * rng.standard_normal(bg_depth.shape, dtype=np.float32)
    extra = gripper_meshes(tcp, np.full(3, rng.uniform(0.08, 0.6))) if opts.draw_gripper else []
    world_to_cam = cam.inverse()
    radius = max(2, int(np.ceil(8 * opts.scale)))
    min_pixels = max(50, int(2000 * opts.scale * opts.scale))

    # Labelling (module docstring).  If neither candidate corner is visible, the cloth
    # is turned by 180 degrees about the vertical (still at rest) and tried once more.
    chosen = None
    tries = []
    for flip in (False, True):
        if flip:
            positions = _turn_about_vertical(positions, tcp_pos, np.pi)
            turn += np.pi
        normals = cloth_sim.vertex_normals(positions, hc.mesh.faces)
        out = render.render_scene(
            positions, hc.mesh.faces, hc.mesh.uv, normals, texture, cam, intr,
            lighting=lighting, background_rgb=bg_rgb, background_depth_map=bg_depth, extra=extra,
        )
        if out.mask.sum() < min_pixels:
            raise SkipSample("cloth_not_in_image", f"{int(out.mask.sum())} cloth pixels")
        tried = []
        for rank, (corner, seg_len, edge) in enumerate(candidate_corners(hc.mesh, hc.held)):
            pc = world_to_cam.apply(positions[corner])
            uv = intr.project(pc)
            px = find_visible_pixel(out.raster, corner_faces(hc.mesh, corner), uv, radius,
                                    depth=float(pc[2]), n_cloth_faces=len(hc.mesh.faces))
            tried.append({"vertex": int(corner), "segment_m": float(seg_len), "edge": edge, "projected": [float(uv[0]), float(uv[1])], "visible": px is not None})
            if px is not None:
                chosen = (rank, corner, px)
                break
        tries.append(tried)
        if chosen is not None:
            break
    if chosen is None:
        raise SkipSample("no_adjacent_corner_visible", json.dumps(tries))
    rank, corner, (u, v) = chosen
    if not (0 <= u < intr.width and 0 <= v < intr.height):
        raise SkipSample("grasp_point_outside_image", f"pixel ({u}, {v})")
    if not out.mask[v, u]:  # cannot happen: the pixel shows a cloth triangle
        raise SkipSample("grasp_point_not_on_cloth", f"pixel ({u}, {v})")
    z_pix = float(out.raster.depth[v, u])
    p_cam = np.array([(u - intr.cx) / intr.fx * z_pix, (v - intr.cy) / intr.fy * z_pix, z_pix])
    surface = cam.apply(p_cam)
    tri = int(out.raster.triangle[v, u])
    n = out.raster.bary[v, u] @ normals[hc.mesh.faces[tri]]
    n /= np.linalg.norm(n)
    ray = surface - cam.position
    ray /= np.linalg.norm(ray)
    if float(n @ ray) > 0:  # make the normal point towards the camera
        n = -n
    rot, fallback = grasp_rotation(-n, ray, opts.horizontal_approach)
    grasp_depth = float(rng.uniform(0.03, 0.06))
    grasp = Pose(rot, surface + grasp_depth * rot[:, 2])

    # Image noise (after labelling; the mask and depth are untouched).
    rgb = out.rgb.astype(np.float32)
    rgb += np.float32(rng.uniform(0.5, 3.0)) * rng.standard_normal(rgb.shape, dtype=np.float32)
    rgb = np.clip(rgb + 0.5, 0, 255).astype(np.uint8)
    r, c = divmod(hc.held, hc.mesh.nu)
    meta = {
        "generator": "cedirnet.synthetic",
        "rule": RULE,
        "scale": opts.scale,
        "cloth": {
            "width_m": hc.mesh.width,
            "height_m": hc.mesh.height,
            "grid": [hc.mesh.nu, hc.mesh.nv],
            "held_vertex": int(hc.held),
            "held_row_col": [int(r), int(c)],
            "held_kind": hc.held_kind,
            "texture": tex_kind,
            "turn_about_vertical_rad": turn,
            "sim_steps": int(hc.sim.steps),
            "sim_settled": bool(hc.sim.settled),
            "sim_max_speed_m_s": float(hc.sim.max_speed),
        },
        "grasp": {
            "corner_vertex": int(corner),
            "candidate_rank": int(rank),  # 0: the longer-segment corner, 1: the other one
            "candidates": tried,
            "turned_180_for_visibility": len(tries) > 1,
            "approach_fallback_to_viewing_ray": bool(fallback),
            "horizontal_approach": opts.horizontal_approach,
            "cloth_pixels": int(out.mask.sum()),
        },
    }
    return {
        "intrinsics": intr,
        "tcp": tcp,
        "rgb": rgb,
        "depth": out.depth.astype(np.float32),
        "mask": out.mask,
        "grasp": grasp,
        "annotation": {"clicked_point_frontal": [int(u), int(v)], "grasp_depth": grasp_depth},
        "meta": meta,
        "positions": positions,
    }


def write_sample(sample_dir: Path, template: Template, s: dict) -> None:
    import tifffile

    obs = sample_dir / "observation_start"
    grasp_dir = sample_dir / "grasp"
    obs.mkdir(parents=True, exist_ok=True)
    grasp_dir.mkdir(parents=True, exist_ok=True)
    _write_png(obs / "image_left.png", s["rgb"])
    tifffile.imwrite(obs / "depth_map.tiff", s["depth"])
    _write_png(obs / "cloth_mask.png", (s["mask"].astype(np.uint8) * 255))
    (obs / "camera_intrinsics.json").write_text(json.dumps(s["intrinsics"].to_json(), indent=4))
    for name in TEMPLATE_FILES:
        pose = s["tcp"] if name == "arm_left_tcp_pose_in_world.json" else template.poses[name]
        write_pose(obs / name, pose)
    write_pose(grasp_dir / "grasp_pose.json", s["grasp"])
    (grasp_dir / "grasp_annotation.json").write_text(json.dumps(s["annotation"], indent=4))
    (sample_dir / "synthetic.json").write_text(json.dumps(s["meta"], indent=2))


# --------------------------------------------------------------------------- CLI

def generate(out: Path, count: int, seed: int = 0, scale: float = 1.0, template_dir: Path = DEFAULT_TEMPLATE,
             backgrounds_dir: Path | None = None, horizontal_approach: bool = True, draw_gripper: bool = True,
             max_attempts: int | None = None, progress: bool = True) -> dict:
    """Writes `count` samples under `out`; returns the generation.json summary."""
    from tqdm import tqdm

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    template = Template.read(template_dir)
    backgrounds = Backgrounds(backgrounds_dir)
    opts = Options(scale=scale, horizontal_approach=horizontal_approach, draw_gripper=draw_gripper)
    max_attempts = max_attempts if max_attempts is not None else max(10, 5 * count)
    skipped: dict[str, int] = {}
    skipped_list = []
    samples = []
    attempt = 0
    bar = tqdm(total=count, desc="synthetic samples", unit="sample", disable=not progress)
    while len(samples) < count and attempt < max_attempts:
        rng = np.random.default_rng([seed, attempt])
        try:
            s = make_sample(rng, template, backgrounds, opts)
        except SkipSample as e:
            log.info("attempt %d skipped: %s %s", attempt, e.reason, e.detail)
            skipped[e.reason] = skipped.get(e.reason, 0) + 1
            skipped_list.append({"attempt": attempt, "reason": e.reason})
            attempt += 1
            continue
        name = f"sample_{len(samples):06d}"
        write_sample(out / name, template, s)
        samples.append({"sample": name, "attempt": attempt, "held_kind": s["meta"]["cloth"]["held_kind"],
                        "candidate_rank": s["meta"]["grasp"]["candidate_rank"]})
        bar.update(1)
        attempt += 1
    bar.close()
    summary = {
        "generator": "cedirnet.synthetic",
        "seed": seed,
        "count_requested": count,
        "count_written": len(samples),
        "attempts": attempt,
        "skipped": skipped,
        "skipped_attempts": skipped_list,
        "rule": RULE,
        "scale": scale,
        "horizontal_approach": horizontal_approach,
        "template": str(template_dir),
        "backgrounds": str(backgrounds_dir) if backgrounds_dir else [str(p) for p, _ in DEFAULT_BACKGROUNDS],
        "samples": samples,
    }
    (out / "generation.json").write_text(json.dumps(summary, indent=2))
    if len(samples) < count:
        log.warning("wrote %d of %d samples: %d attempts, skipped %s", len(samples), count, attempt, skipped)
    return summary


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="generate-synthetic", description="Synthetic hanging-cloth samples in the ICRA 2024 dataset format.")
    p.add_argument("--out", type=Path, required=True, help="output folder (sample_NNNNNN/ and generation.json)")
    p.add_argument("--count", type=int, required=True, help="number of samples to write")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--scale", type=float, default=1.0, help="image scale (intrinsics scaled to match); 1 = 2208x1242")
    p.add_argument("--template", type=Path, default=DEFAULT_TEMPLATE, help="real sample whose camera and arm poses are copied")
    p.add_argument("--backgrounds", type=Path, default=None, help="folder of background images (default: real frames of the cell)")
    p.add_argument("--tilted-approach", action="store_true", help="keep the normal's vertical component in the approach axis")
    p.add_argument("--no-gripper", action="store_true", help="do not draw the holding gripper")
    p.add_argument("--max-attempts", type=int, default=None, help="give up after this many attempts (default 5 x count)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.count < 0:
        raise SystemExit("--count must be >= 0")
    if not (0.05 <= args.scale <= 1.0):
        raise SystemExit("--scale must be in [0.05, 1]")
    if not logging.getLogger().handlers:
        logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    summary = generate(args.out, args.count, seed=args.seed, scale=args.scale, template_dir=args.template,
                       backgrounds_dir=args.backgrounds, horizontal_approach=not args.tilted_approach,
                       draw_gripper=not args.no_gripper, max_attempts=args.max_attempts, progress=not args.quiet)
    print(f"wrote {summary['count_written']} samples to {args.out} ({summary['attempts']} attempts, skipped {summary['skipped']})")
    return 0 if summary["count_written"] == args.count else 1


if __name__ == "__main__":
    sys.exit(main())
