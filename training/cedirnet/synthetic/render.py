"""A numpy z-buffer triangle rasteriser for the synthetic hanging-cloth samples.

Pinhole camera with the dataset's intrinsics and camera pose (camera frame: Z forward,
X right, Y down); pixel centres at integer coordinates, the convention of
:meth:`cedirnet.geometry.Intrinsics.project`.  Per triangle the pixels of its
bounding box are tested with edge functions, all triangles of a chunk at once; the
nearest fragment per pixel wins.  Depth (camera Z) is interpolated perspective-correctly
(1/z is linear in the image), and so are the texture coordinates and vertex normals.
Both sides of the cloth are drawn: the normal is flipped towards the camera on the back
side, which also gets its own (darker) albedo.  Shading: ambient + Lambert from one
directional light.  Extra flat-coloured meshes (the holding gripper) are drawn in the
same z-buffer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import Intrinsics, Pose

NEAR = 0.05  # m: triangles with a vertex closer to the camera plane are dropped
_CHUNK_FRAGMENTS = 3_000_000


def scaled_intrinsics(intrinsics: Intrinsics, scale: float) -> Intrinsics:
    """The intrinsics of the image resized by `scale` (what generate.py writes)."""
    if scale == 1.0:
        return intrinsics
    return intrinsics.scaled(scale, scale)


@dataclass
class Raster:
    """Per-pixel z-buffer result; triangle = -1 where nothing was drawn."""

    depth: np.ndarray  # (H, W) float64 camera Z, inf where empty
    triangle: np.ndarray  # (H, W) int64
    bary: np.ndarray  # (H, W, 3) perspective-correct barycentric weights of the triangle's vertices

    @property
    def covered(self) -> np.ndarray:
        return self.triangle >= 0


def rasterize(points_camera: np.ndarray, faces: np.ndarray, intrinsics: Intrinsics) -> Raster:
    """Z-buffers triangles (`faces` into camera-frame `points_camera`)."""
    w_img, h_img = intrinsics.width, intrinsics.height
    n_pix = w_img * h_img
    zbuf = np.full(n_pix, np.inf)
    tbuf = np.full(n_pix, -1, dtype=np.int64)
    lbuf = np.zeros((n_pix, 2))

    pts = np.asarray(points_camera, dtype=float)
    faces = np.asarray(faces, dtype=np.int64)
    z = pts[:, 2]
    uv = np.empty((len(pts), 2))
    front = z > NEAR
    uv[front] = intrinsics.project(pts[front])
    uv[~front] = np.nan
    tz = z[faces]  # (F, 3)
    keep = np.all(tz > NEAR, axis=1)
    tri_ids = np.nonzero(keep)[0]
    tuv = uv[faces[tri_ids]]  # (T, 3, 2)
    tz = tz[tri_ids]
    x0, y0 = tuv[:, 0, 0], tuv[:, 0, 1]
    x1, y1 = tuv[:, 1, 0], tuv[:, 1, 1]
    x2, y2 = tuv[:, 2, 0], tuv[:, 2, 1]
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    umin = np.clip(np.ceil(tuv[:, :, 0].min(1)), 0, w_img).astype(np.int64)
    umax = np.clip(np.floor(tuv[:, :, 0].max(1)), -1, w_img - 1).astype(np.int64)
    vmin = np.clip(np.ceil(tuv[:, :, 1].min(1)), 0, h_img).astype(np.int64)
    vmax = np.clip(np.floor(tuv[:, :, 1].max(1)), -1, h_img - 1).astype(np.int64)
    nx = umax - umin + 1
    ny = vmax - vmin + 1
    ok = (nx > 0) & (ny > 0) & (np.abs(area) > 1e-12)
    sel = np.nonzero(ok)[0]
    if len(sel) == 0:
        return Raster(zbuf.reshape(h_img, w_img), tbuf.reshape(h_img, w_img), np.zeros((h_img, w_img, 3)))
    # Edge functions as linear forms l_k = a_k u + b_k v + c_k (l0 + l1 + l2 = 1).
    inv = 1.0 / area
    a0, b0 = (y1 - y2) * inv, (x2 - x1) * inv
    c0 = (x1 * y2 - x2 * y1) * inv
    a1, b1 = (y2 - y0) * inv, (x0 - x2) * inv
    c1 = (x2 * y0 - x0 * y2) * inv
    counts = nx[sel] * ny[sel]
    bounds = np.concatenate([[0], np.cumsum(counts)])
    start = 0
    while start < len(sel):
        # as many triangles as fit the fragment budget (at least one)
        stop = int(np.searchsorted(bounds, bounds[start] + _CHUNK_FRAGMENTS, side="right")) - 1
        stop = max(stop, start + 1)
        s = sel[start:stop]
        cnt = counts[start:stop]
        rep = np.repeat(np.arange(len(s)), cnt)
        k = np.arange(int(cnt.sum())) - np.repeat(bounds[start:stop] - bounds[start], cnt)
        ts = s[rep]
        nxr = nx[ts]
        pu = (umin[ts] + k % nxr).astype(float)
        pv = (vmin[ts] + k // nxr).astype(float)
        l0 = a0[ts] * pu + b0[ts] * pv + c0[ts]
        l1 = a1[ts] * pu + b1[ts] * pv + c1[ts]
        l2 = 1.0 - l0 - l1
        eps = -1e-9
        inside = (l0 >= eps) & (l1 >= eps) & (l2 >= eps)
        ts, pu, pv, l0, l1, l2 = ts[inside], pu[inside], pv[inside], l0[inside], l1[inside], l2[inside]
        zt = tz[ts]
        depth = 1.0 / (l0 / zt[:, 0] + l1 / zt[:, 1] + l2 / zt[:, 2])
        pix = pv.astype(np.int64) * w_img + pu.astype(np.int64)
        order = np.lexsort((depth, pix))
        pix_s = pix[order]
        first = np.ones(len(pix_s), dtype=bool)
        first[1:] = pix_s[1:] != pix_s[:-1]
        win = order[first]
        pw = pix[win]
        better = depth[win] < zbuf[pw]
        win, pw = win[better], pw[better]
        zbuf[pw] = depth[win]
        tbuf[pw] = tri_ids[ts[win]]
        lbuf[pw, 0] = l0[win]
        lbuf[pw, 1] = l1[win]
        start = stop
    zbuf = zbuf.reshape(h_img, w_img)
    tbuf = tbuf.reshape(h_img, w_img)
    lbuf = lbuf.reshape(h_img, w_img, 2)
    bary = np.zeros((h_img, w_img, 3))
    cov = tbuf >= 0
    if cov.any():
        t = tbuf[cov]
        zv = z[faces[t]]  # (M, 3)
        ls = np.stack([lbuf[cov, 0], lbuf[cov, 1], 1.0 - lbuf[cov, 0] - lbuf[cov, 1]], axis=1)
        # perspective-correct weights: (l_k / z_k) * z_pixel
        bary[cov] = ls / zv * zbuf[cov][:, None]
    return Raster(zbuf, tbuf, bary)


# --------------------------------------------------------------------------- texture

def _hsv_to_rgb(h: float, s: float, v: float) -> np.ndarray:
    i = int(h * 6.0) % 6
    f = h * 6.0 - int(h * 6.0)
    p, q, t = v * (1 - s), v * (1 - f * s), v * (1 - (1 - f) * s)
    return np.array([(v, t, p), (q, v, p), (p, v, t), (p, q, v), (t, p, v), (v, p, q)][i])


def _random_colour(rng: np.random.Generator) -> np.ndarray:
    return _hsv_to_rgb(rng.random(), rng.uniform(0.05, 0.9), rng.uniform(0.25, 0.95))


def make_texture(rng: np.random.Generator, size: int = 512) -> tuple[np.ndarray, str]:
    """A procedural cloth texture (size, size, 3) in [0, 1] over UV [0, 1]^2 and its kind:
    plain, stripes, checks, blotches (smooth noise) or border (towel-like band)."""
    kind = str(rng.choice(["plain", "stripes", "checks", "blotches", "border"], p=[0.3, 0.25, 0.15, 0.15, 0.15]))
    c1 = _random_colour(rng)
    c2 = _random_colour(rng)
    g = (np.arange(size) + 0.5) / size
    uu, vv = np.meshgrid(g, g)  # uu along the texture's columns = UV u
    tex = np.broadcast_to(c1, (size, size, 3)).copy()
    if kind == "stripes":
        theta = rng.choice([0.0, np.pi / 2, rng.uniform(0, np.pi)])
        freq = rng.uniform(3, 25)
        duty = rng.uniform(0.2, 0.7)
        phase = (uu * np.cos(theta) + vv * np.sin(theta)) * freq + rng.random()
        m = (phase % 1.0) < duty
        tex[m] = c2
    elif kind == "checks":
        fu, fv = rng.uniform(3, 16), rng.uniform(3, 16)
        m = ((np.floor(uu * fu) + np.floor(vv * fv)) % 2) == 1
        tex[m] = c2
    elif kind == "blotches":
        n = int(rng.integers(3, 9))
        coarse = rng.random((n + 1, n + 1))
        # bilinear upsampling of a coarse random grid
        x = uu * n
        y = vv * n
        i0, j0 = np.floor(y).astype(int).clip(0, n - 1), np.floor(x).astype(int).clip(0, n - 1)
        fy, fx = y - i0, x - j0
        val = (coarse[i0, j0] * (1 - fx) * (1 - fy) + coarse[i0, j0 + 1] * fx * (1 - fy) + coarse[i0 + 1, j0] * (1 - fx) * fy + coarse[i0 + 1, j0 + 1] * fx * fy)
        tex = c1 * (1 - val[..., None]) + c2 * val[..., None]
    elif kind == "border":
        band = rng.uniform(0.03, 0.12)
        m = (uu < band) | (uu > 1 - band) | (vv < band) | (vv > 1 - band)
        tex[m] = c2
    # weave-like fine noise
    tex = tex * (1.0 + rng.uniform(0.01, 0.04) * rng.standard_normal((size, size, 1)))
    return np.clip(tex, 0.0, 1.0), kind


def sample_texture(tex: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Nearest-texel lookup of UV (..., 2) in [0, 1]."""
    size_v, size_u = tex.shape[:2]
    iu = np.clip((uv[..., 0] * size_u).astype(np.int64), 0, size_u - 1)
    iv = np.clip((uv[..., 1] * size_v).astype(np.int64), 0, size_v - 1)
    return tex[iv, iu]


# --------------------------------------------------------------------------- scene

@dataclass
class Lighting:
    direction_camera: np.ndarray  # unit vector from the surface towards the light, camera frame
    ambient: float
    back_factor: float  # albedo factor of the cloth's back side

    @staticmethod
    def random(rng: np.random.Generator) -> "Lighting":
        d = np.array([rng.uniform(-0.6, 0.6), rng.uniform(-0.9, 0.1), -1.0])
        return Lighting(d / np.linalg.norm(d), rng.uniform(0.25, 0.5), rng.uniform(0.75, 1.0))

    @staticmethod
    def default() -> "Lighting":
        d = np.array([0.2, -0.5, -1.0])
        return Lighting(d / np.linalg.norm(d), 0.35, 0.9)


@dataclass
class FlatMesh:
    """An untextured mesh (world frame) drawn with one colour, e.g. the gripper."""

    positions: np.ndarray
    faces: np.ndarray
    colour: np.ndarray  # RGB in [0, 1]


@dataclass
class RenderOutput:
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32 camera Z in metres: cloth, other meshes, background
    mask: np.ndarray  # (H, W) bool: visible cloth pixels
    cloth_depth: np.ndarray  # (H, W) float64: depth where mask, else 0
    raster: Raster  # of the cloth + flat meshes (cloth triangles first)


def background_depth(camera_pose: Pose, intrinsics: Intrinsics, wall_distance: float, wall_yaw: float = 0.0, table_z: float | None = 0.0) -> np.ndarray:
    """Depth (camera Z, float32) of a plausible empty cell: a vertical wall whose nearest
    point on the camera's horizontal forward axis is `wall_distance` ahead, turned by
    `wall_yaw` about the vertical, and a table plane at z = table_z (world frame); 0
    where no plane is hit.

    For a plane n_c . X = d (camera frame) the inverse depth along the ray of pixel
    (u, v) is (n_x x + n_y y + n_z) / d with x = (u - cx) / fx, y = (v - cy) / fy: linear
    in the pixel, so each plane costs one outer sum."""
    rot, o = camera_pose.rotation, camera_pose.position
    fwd = rot[:, 2].copy()
    fwd[2] = 0.0
    fwd /= max(float(np.linalg.norm(fwd)), 1e-9)
    c, s = np.cos(wall_yaw), np.sin(wall_yaw)
    n_wall = np.array([c * fwd[0] - s * fwd[1], s * fwd[0] + c * fwd[1], 0.0])
    planes = [(n_wall, wall_distance * float(n_wall @ fwd))]  # n_w . (X - o) = d
    if table_z is not None:
        planes.append((np.array([0.0, 0.0, 1.0]), float(table_z - o[2])))
    x = ((np.arange(intrinsics.width) - intrinsics.cx) / intrinsics.fx).astype(np.float32)
    y = ((np.arange(intrinsics.height) - intrinsics.cy) / intrinsics.fy).astype(np.float32)
    best = np.zeros((intrinsics.height, intrinsics.width), dtype=np.float32)  # max positive inverse depth
    for n_w, d in planes:
        if abs(d) < 1e-9:
            continue
        n_c = rot.T @ n_w
        inv = (np.float32(n_c[1] / d) * y)[:, None] + (np.float32(n_c[0] / d) * x + np.float32(n_c[2] / d))[None, :]
        np.maximum(best, inv, out=best)
    with np.errstate(divide="ignore"):
        depth = np.where(best > 0, 1.0 / np.maximum(best, 1e-12), 0.0).astype(np.float32)
    return depth


def render_scene(
    cloth_positions: np.ndarray,
    cloth_faces: np.ndarray,
    cloth_uv: np.ndarray,
    cloth_normals: np.ndarray,
    texture: np.ndarray,
    camera_pose: Pose,
    intrinsics: Intrinsics,
    *,
    lighting: Lighting | None = None,
    background_rgb: np.ndarray | None = None,
    background_depth_map: np.ndarray | None = None,
    extra: list[FlatMesh] | None = None,
) -> RenderOutput:
    """Renders the cloth (world-frame vertices, two-sided, textured, Lambert-shaded) and
    the flat `extra` meshes over a background image (default: mid grey) and background
    depth (default: 0 = no measurement)."""
    lighting = lighting or Lighting.default()
    h_img, w_img = intrinsics.height, intrinsics.width
    world_to_cam = camera_pose.inverse()
    n_cloth_v = len(cloth_positions)
    n_cloth_f = len(cloth_faces)
    pos = [np.asarray(cloth_positions, float)]
    fcs = [np.asarray(cloth_faces, np.int64)]
    colours = [np.zeros((n_cloth_f, 3))]
    offset = n_cloth_v
    for m in extra or []:
        pos.append(np.asarray(m.positions, float))
        fcs.append(np.asarray(m.faces, np.int64) + offset)
        colours.append(np.broadcast_to(np.asarray(m.colour, float), (len(m.faces), 3)))
        offset += len(m.positions)
    all_pos = np.concatenate(pos)
    all_faces = np.concatenate(fcs)
    face_colour = np.concatenate(colours)
    pc = world_to_cam.apply(all_pos)
    raster = rasterize(pc, all_faces, intrinsics)

    if background_rgb is None:
        rgb8 = np.full((h_img, w_img, 3), 128, dtype=np.uint8)
    else:
        rgb8 = np.array(background_rgb, dtype=np.uint8)
        if rgb8.shape != (h_img, w_img, 3):
            raise ValueError(f"background image {rgb8.shape}: expected {(h_img, w_img, 3)}")
    if background_depth_map is None:
        depth = np.zeros((h_img, w_img), dtype=np.float32)
    else:
        depth = np.array(background_depth_map, dtype=np.float32)

    cov = raster.covered
    t = raster.triangle[cov]
    bary = raster.bary[cov]
    fv = all_faces[t]  # (M, 3)
    p3 = pc[fv]  # (M, 3, 3)
    face_n = np.cross(p3[:, 1] - p3[:, 0], p3[:, 2] - p3[:, 0])
    point = np.einsum("mk,mkj->mj", bary, p3)
    facing_front = np.einsum("mj,mj->m", face_n, point) < 0  # the face's +normal side towards the camera
    is_cloth = t < n_cloth_f
    # normals: interpolated vertex normals for the cloth, face normals for flat meshes
    normals = face_n / np.maximum(np.linalg.norm(face_n, axis=1, keepdims=True), 1e-12)
    if is_cloth.any():
        vn_cam = np.asarray(cloth_normals, float) @ camera_pose.rotation  # world -> camera (R^T n)
        nc = np.einsum("mk,mkj->mj", bary[is_cloth], vn_cam[fv[is_cloth]])
        normals[is_cloth] = nc / np.maximum(np.linalg.norm(nc, axis=1, keepdims=True), 1e-12)
    # two-sided: turn the normal towards the camera on the back side
    normals = np.where(facing_front[:, None], normals, -normals)
    view = -point / np.linalg.norm(point, axis=1, keepdims=True)
    # interpolated normals may still lean away near silhouettes: clamp to the view plane
    nv = np.einsum("mj,mj->m", normals, view)
    normals = np.where((nv < 0)[:, None], normals - nv[:, None] * view, normals)
    lam = np.clip(normals @ lighting.direction_camera, 0.0, 1.0)
    shade = lighting.ambient + (1.0 - lighting.ambient) * lam
    albedo = face_colour[t].copy()
    if is_cloth.any():
        uvs = np.einsum("mk,mkj->mj", bary[is_cloth], np.asarray(cloth_uv, float)[fv[is_cloth]])
        alb = sample_texture(texture, uvs)
        alb = np.where(facing_front[is_cloth][:, None], alb, alb * lighting.back_factor)
        albedo[is_cloth] = alb
    rgb8[cov] = np.clip(np.round(albedo * shade[:, None] * 255.0), 0, 255).astype(np.uint8)
    depth[cov] = raster.depth[cov]
    mask = np.zeros((h_img, w_img), dtype=bool)
    mask[cov] = is_cloth
    cloth_depth = np.where(mask, raster.depth, 0.0)
    return RenderOutput(rgb8, depth, mask, cloth_depth, raster)


def box_mesh(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """An axis-aligned box (8 vertices, 12 triangles, outward normals) in its own frame."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    corners = np.array([[(hi if (k >> a) & 1 else lo)[a] for a in range(3)] for k in range(8)])
    faces = np.array([
        [0, 2, 1], [1, 2, 3],  # z = lo
        [4, 5, 6], [5, 7, 6],  # z = hi
        [0, 1, 4], [1, 5, 4],  # y = lo
        [2, 6, 3], [3, 6, 7],  # y = hi
        [0, 4, 2], [2, 4, 6],  # x = lo
        [1, 3, 5], [3, 7, 5],  # x = hi
    ])
    return corners, faces
