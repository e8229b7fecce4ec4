"""Tests of the synthetic hanging-cloth generator (cedirnet.synthetic)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import tifffile
from PIL import Image

from cedirnet.geometry import Intrinsics, Pose, read_pose
from cedirnet.synthetic import cloth_sim, generate, render

TEMPLATE = generate.DEFAULT_TEMPLATE
needs_data = pytest.mark.skipif(
    not (TEMPLATE / "observation_start" / "camera_pose_in_world.json").exists()
    or not all(p.exists() for p, _ in generate.DEFAULT_BACKGROUNDS),
    reason="the real ICRA 2024 samples (template, background frames) are not available",
)
TCP = np.array([-0.0025, 0.03, 0.9])


# --------------------------------------------------------------------------- simulation

@pytest.fixture(scope="module")
def hanging():
    return [cloth_sim.random_hanging_cloth(np.random.default_rng(seed), TCP) for seed in (0, 1)]


def test_mesh_constraint_groups_are_independent():
    mesh = cloth_sim.make_cloth(0.4, 0.6, 13, 17)
    for groups in (mesh.structural, mesh.shear, mesh.bending):
        assert len(groups) == 4
        for g in groups:
            both = np.concatenate([g.i, g.j])
            assert len(np.unique(both)) == len(both), "a vertex appears twice in one colour group"
    nu, nv = 13, 17
    assert sum(len(g.i) for g in mesh.structural) == nv * (nu - 1) + nu * (nv - 1)
    assert sum(len(g.i) for g in mesh.shear) == 2 * (nu - 1) * (nv - 1)
    assert sum(len(g.i) for g in mesh.bending) == nv * (nu - 2) + nu * (nv - 2)
    assert len(mesh.faces) == 2 * (nu - 1) * (nv - 1)
    assert set(mesh.corners().tolist()) == {0, nu - 1, nu * nv - 1, (nv - 1) * nu}


def test_cloth_hangs_at_rest(hanging):
    for hc in hanging:
        x = hc.positions
        np.testing.assert_allclose(x[hc.held], TCP, atol=1e-12)
        assert x[:, 2].min() < TCP[2] - 0.15, "the cloth does not hang down"
        assert np.all(x[:, 2] <= TCP[2] + 0.02), "cloth above the holding gripper"
        # lengths of the structural edges stay close to their rest lengths
        i, j, rest = hc.mesh.structural_edges()
        ratio = np.linalg.norm(x[j] - x[i], axis=1) / rest
        assert np.percentile(ratio, 99) < 1.03 and ratio.max() < 1.06, ratio.max()
        assert ratio.min() > 0.95
        # static equilibrium of a body pinned at one point: centre of mass below the pin
        com = x.mean(axis=0)
        assert np.linalg.norm(com[:2] - TCP[:2]) < 0.01
        assert hc.sim.max_speed < 0.05
        # and it stays (nearly) where it is when simulated further
        more = cloth_sim.simulate_hanging(hc.mesh, hc.held, x, max_time=0.25, min_time=0.25, relax_sweeps=0)
        assert np.abs(more.positions - x).max() < 0.03


def test_initial_state_is_far_from_rest(hanging):
    hc = hanging[0]
    start = cloth_sim.initial_state(hc.mesh, hc.held, TCP, np.random.default_rng(0))
    np.testing.assert_allclose(start[hc.held], TCP, atol=1e-12)
    assert np.abs(start - hc.positions).max() > 0.05


def test_different_seeds_give_different_cloths(hanging):
    a, b = hanging
    assert (a.mesh.width, a.mesh.height) != (b.mesh.width, b.mesh.height)


# --------------------------------------------------------------------------- rendering

def _camera(k: int = 1) -> tuple[Pose, Intrinsics]:
    # looking along world +x from 1.3 m in front of the TCP, like the cell's camera
    rot = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # columns: cam x, y, z in world
    return Pose(rot, np.array([-1.3, 0.0, 0.9])), Intrinsics(320 * k, 180 * k, 150.0 * k, 150.0 * k, 160 * k - 0.5, 90 * k - 0.5)


def _ray_hits(dirs: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Camera Z of the nearest intersection of rays (P, 3) through the camera centre with
    triangles (T, 3, 3) (camera frame), inf where none; brute force (Moller-Trumbore)."""
    if len(dirs) > 50:
        return np.concatenate([_ray_hits(dirs[k : k + 50], tri) for k in range(0, len(dirs), 50)])
    d = dirs[:, None, :]
    v0, v1, v2 = tri[None, :, 0], tri[None, :, 1], tri[None, :, 2]
    e1, e2 = v1 - v0, v2 - v0
    pvec = np.cross(d, e2)
    det = np.einsum("ptk,ptk->pt", e1, pvec)
    ok = np.abs(det) > 1e-14
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    tvec = -v0
    u = np.einsum("ptk,ptk->pt", tvec, pvec) * inv
    qvec = np.cross(tvec, e1)
    v = np.einsum("ptk,ptk->pt", d, qvec) * inv
    t = np.einsum("ptk,ptk->pt", e2, qvec) * inv
    hit = ok & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9) & (t > 0)
    z = np.where(hit, t * d[..., 2], np.inf)
    return z.min(axis=1)


def test_render_plane_depth_and_mask():
    cam, intr = _camera()
    # a vertical square 1.0 m in front of the camera, normal towards it
    ys, zs = np.meshgrid(np.linspace(-0.2, 0.2, 5), np.linspace(0.7, 1.1, 5))
    pts = np.stack([np.full(ys.size, -0.3), ys.ravel(), zs.ravel()], axis=1)
    mesh = cloth_sim.make_cloth(0.4, 0.4, 5, 5)
    out = render.render_scene(pts, mesh.faces, mesh.uv, np.tile([-1.0, 0, 0], (25, 1)), np.ones((8, 8, 3)), cam, intr)
    m = out.mask
    # pixels whose centres project inside the square: |x_cam| <= 0.2 m at Z = 1.0
    u = (np.arange(intr.width) - intr.cx) / intr.fx
    v = (np.arange(intr.height) - intr.cy) / intr.fy
    inside = (np.abs(u)[None, :] < 0.2 - 1e-6) & (np.abs(v)[:, None] < 0.2 - 1e-6)
    outside = (np.abs(u)[None, :] > 0.2 + 1e-6) | (np.abs(v)[:, None] > 0.2 + 1e-6)
    assert m[inside].all() and not m[outside].any()
    np.testing.assert_allclose(out.depth[m], 1.0, rtol=1e-6)
    assert np.all(out.depth[~m] == 0.0)
    # both sides are drawn: seen from behind, the same pixels are covered
    back = Pose(cam.rotation @ np.diag([-1.0, 1.0, -1.0]), np.array([0.7, 0.0, 0.9]))
    out_b = render.render_scene(pts, mesh.faces, mesh.uv, np.tile([-1.0, 0, 0], (25, 1)), np.ones((8, 8, 3)), back, intr)
    assert out_b.mask.sum() == pytest.approx(m.sum(), rel=0.02)
    assert out_b.rgb[out_b.mask].mean() > 30  # lit from the camera side on the back too


def test_rendered_depth_equals_mesh_depth(hanging):
    hc = hanging[0]
    cam, intr = _camera(3)
    normals = cloth_sim.vertex_normals(hc.positions, hc.mesh.faces)
    tex, _ = render.make_texture(np.random.default_rng(0), 64)
    out = render.render_scene(hc.positions, hc.mesh.faces, hc.mesh.uv, normals, tex, cam, intr)
    assert out.mask.sum() > 500
    pc = cam.inverse().apply(hc.positions)
    tri = pc[hc.mesh.faces]
    rng = np.random.default_rng(0)
    vs, us = np.nonzero(out.mask)
    v0, v1, u0, u1 = vs.min() - 3, vs.max() + 3, us.min() - 3, us.max() + 3
    # random pixels of the cloth's bounding box: inside and outside the mask
    pu = rng.integers(max(u0, 0), min(u1, intr.width - 1) + 1, 400)
    pv = rng.integers(max(v0, 0), min(v1, intr.height - 1) + 1, 400)
    # and random cloth pixels
    k = rng.integers(0, len(us), 400)
    pu, pv = np.concatenate([pu, us[k]]), np.concatenate([pv, vs[k]])
    rays = np.stack([(pu - intr.cx) / intr.fx, (pv - intr.cy) / intr.fy, np.ones(len(pu))], axis=1)
    z_true = _ray_hits(rays, tri)
    hit = np.isfinite(z_true)
    assert hit.sum() > 400 and (~hit).sum() > 20
    np.testing.assert_array_equal(out.mask[pv, pu], hit)
    np.testing.assert_allclose(out.depth[pv[hit], pu[hit]], z_true[hit], rtol=2e-7, atol=0)
    np.testing.assert_allclose(out.cloth_depth[pv[hit], pu[hit]], z_true[hit], rtol=1e-12)


@needs_data
def test_background_depth_lies_on_the_planes():
    t = generate.Template.read(TEMPLATE)
    intr = render.scaled_intrinsics(t.intrinsics, 0.1)
    d = render.background_depth(t.camera, intr, 2.0, wall_yaw=0.0, table_z=0.0)
    assert d.shape == (intr.height, intr.width) and d.dtype == np.float32
    assert np.all(d > 0.5) and np.all(d < 4.0)
    vv, uu = np.mgrid[0 : intr.height, 0 : intr.width]
    pc = np.stack([(uu - intr.cx) / intr.fx * d, (vv - intr.cy) / intr.fy * d, d], axis=-1)
    pw = t.camera.apply(pc.reshape(-1, 3))
    fwd = t.camera.rotation[:, 2].copy()
    fwd[2] = 0
    fwd /= np.linalg.norm(fwd)
    on_wall = np.abs((pw - t.camera.position) @ fwd - 2.0) < 1e-4
    on_table = np.abs(pw[:, 2]) < 1e-4
    assert np.all(on_wall | on_table) and on_wall.any() and on_table.any()


# --------------------------------------------------------------------------- labelling

def test_candidate_corners_follow_the_longer_edge():
    wide = cloth_sim.make_cloth(0.6, 0.3, 13, 7)  # width > height
    tall = cloth_sim.make_cloth(0.3, 0.6, 7, 13)
    # held corner r0c0: the adjacent corner along the longer edge first
    assert [c for c, _, _ in generate.candidate_corners(wide, 0)] == [12, 6 * 13]
    assert [c for c, _, _ in generate.candidate_corners(tall, 0)] == [12 * 7, 6]
    # held corner rNcN of the wide cloth: r N c0 (along the width), then r0 cN
    assert generate.candidate_corners(wide, 7 * 13 - 1)[0][0] == 6 * 13
    # held point on row 0 at column 3: the far corner (column 12) first
    assert [c for c, _, _ in generate.candidate_corners(wide, 3)] == [12, 0]
    # held point on column 0 at row 9 of the tall cloth: the corner at row 0 first
    assert [c for c, _, _ in generate.candidate_corners(tall, 9 * 7)] == [0, 12 * 7]
    with pytest.raises(ValueError):
        generate.candidate_corners(wide, 2 * 13 + 3)  # interior vertex


def test_grasp_rotation_convention():
    ray = np.array([1.0, 0.2, -0.3])
    ray /= np.linalg.norm(ray)
    r, fallback = generate.grasp_rotation(np.array([0.8, -0.5, 0.33]) / np.linalg.norm([0.8, -0.5, 0.33]), ray)
    assert not fallback
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    np.testing.assert_allclose(r[:, 1], [0, 0, 1], atol=1e-12)  # Y = world +Z
    np.testing.assert_allclose(r[:, 0], np.cross(r[:, 1], r[:, 2]), atol=1e-12)
    assert r[:, 2] @ ray > 0
    # a normal facing the camera's way (approach towards the camera) falls back to the ray
    r2, fallback2 = generate.grasp_rotation(np.array([-1.0, 0.0, 0.0]), ray)
    assert fallback2 and r2[:, 2] @ ray > 0.9


# --------------------------------------------------------------------------- samples

SAMPLE_FILES = [
    "observation_start/image_left.png",
    "observation_start/depth_map.tiff",
    "observation_start/cloth_mask.png",
    "observation_start/camera_intrinsics.json",
    "observation_start/camera_pose_in_world.json",
    "observation_start/arm_left_pose_in_world.json",
    "observation_start/arm_right_pose_in_world.json",
    "observation_start/arm_left_tcp_pose_in_world.json",
    "observation_start/arm_right_tcp_pose_in_world.json",
    "grasp/grasp_pose.json",
    "grasp/grasp_annotation.json",
]


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    if not (TEMPLATE / "observation_start").exists():
        pytest.skip("template sample not available")
    out = tmp_path_factory.mktemp("synthetic") / "a"
    rc = generate.main(["--out", str(out), "--count", "3", "--seed", "5", "--scale", "0.25", "--quiet"])
    assert rc == 0
    return out


@needs_data
def test_written_samples_are_complete_and_consistent(generated):
    summary = json.loads((generated / "generation.json").read_text())
    assert summary["count_written"] == 3 and summary["seed"] == 5 and "rule" in summary
    assert summary["attempts"] == 3 + sum(summary["skipped"].values())
    dirs = sorted(p.name for p in generated.iterdir() if p.is_dir())
    assert dirs == ["sample_000000", "sample_000001", "sample_000002"]
    template_cam = read_pose(TEMPLATE / "observation_start" / "camera_pose_in_world.json")
    for name in dirs:
        sd = generated / name
        for f in SAMPLE_FILES:
            assert (sd / f).is_file(), f"{name}/{f} missing"
        obs = sd / "observation_start"
        intr = Intrinsics.read(obs / "camera_intrinsics.json")
        poses = {f: read_pose(obs / f) for f in generate.TEMPLATE_FILES}
        cam = poses["camera_pose_in_world.json"]
        np.testing.assert_allclose(cam.matrix(), template_cam.matrix(), atol=1e-12)
        assert (intr.width, intr.height) == (552, 310)
        img = Image.open(obs / "image_left.png")
        assert img.mode == "RGB" and img.size == (intr.width, intr.height)
        depth = tifffile.imread(obs / "depth_map.tiff")
        assert depth.dtype == np.float32 and depth.shape == (intr.height, intr.width)
        mask = np.asarray(Image.open(obs / "cloth_mask.png"))
        assert mask.dtype == np.uint8 and mask.shape == depth.shape and set(np.unique(mask)) <= {0, 255}
        assert (mask == 255).sum() > 100
        valid = np.isfinite(depth) & (depth > 0)
        assert valid[mask == 255].all()
        assert np.all(depth[valid] < 5.0)

        # annotation round trip: project (grasp position - grasp_depth * z) -> clicked point
        grasp = read_pose(sd / "grasp" / "grasp_pose.json")
        ann = json.loads((sd / "grasp" / "grasp_annotation.json").read_text())
        assert set(ann) == {"clicked_point_frontal", "grasp_depth"}
        assert 0.03 <= ann["grasp_depth"] <= 0.06
        surface = grasp.position - ann["grasp_depth"] * grasp.rotation[:, 2]
        p_cam = cam.inverse().apply(surface)
        uv = intr.project(p_cam)
        u, v = ann["clicked_point_frontal"]
        assert np.hypot(uv[0] - u, uv[1] - v) < 0.5
        assert 0 <= u < intr.width and 0 <= v < intr.height
        assert mask[v, u] == 255, "grasp pixel outside the cloth mask"
        assert depth[v, u] == pytest.approx(p_cam[2], abs=1e-5), "the grasp point is not on the rendered surface"
        # grasp frame: Y = world +Z, X = Y x Z, approach away from the camera
        r = grasp.rotation
        np.testing.assert_allclose(r[:, 1], [0, 0, 1], atol=1e-9)
        np.testing.assert_allclose(r[:, 0], np.cross(r[:, 1], r[:, 2]), atol=1e-9)
        assert r[:, 2] @ (surface - cam.position) > 0
        # left TCP: the template's rotation at the held point, near the template position
        tcp = poses["arm_left_tcp_pose_in_world.json"]
        tmpl_tcp = read_pose(TEMPLATE / "observation_start" / "arm_left_tcp_pose_in_world.json")
        np.testing.assert_allclose(tcp.rotation, tmpl_tcp.rotation, atol=1e-9)
        assert np.linalg.norm(tcp.position - tmpl_tcp.position) < 0.2
        meta = json.loads((sd / "synthetic.json").read_text())
        assert meta["grasp"]["candidate_rank"] in (0, 1)


@needs_data
def test_grasp_is_at_the_labelled_corner_and_tcp_at_held_point():
    t = generate.Template.read(TEMPLATE)
    bgs = generate.Backgrounds()
    opts = generate.Options(scale=0.25)
    made = 0
    for attempt in range(6):
        rng = np.random.default_rng([21, attempt])
        try:
            s = generate.make_sample(rng, t, bgs, opts)
        except generate.SkipSample:
            continue
        made += 1
        meta = s["meta"]
        held = meta["cloth"]["held_vertex"]
        np.testing.assert_allclose(s["positions"][held], s["tcp"].position, atol=1e-9)
        corner = meta["grasp"]["corner_vertex"]
        surface = s["grasp"].position - s["annotation"]["grasp_depth"] * s["grasp"].rotation[:, 2]
        # within a few cm of the chosen corner (the nearest visible pixel of its region)
        assert np.linalg.norm(surface - s["positions"][corner]) < 0.06
        # the chosen corner is a boundary neighbour of the held point
        mesh_nu, mesh_nv = meta["cloth"]["grid"]
        corners = {0, mesh_nu - 1, mesh_nu * mesh_nv - 1, (mesh_nv - 1) * mesh_nu}
        assert corner in corners and corner != held
        cands = meta["grasp"]["candidates"]  # in rule order; the last one tried was chosen
        assert cands[-1]["vertex"] == corner and cands[-1]["visible"]
        assert all(not c["visible"] for c in cands[:-1])
        assert len(cands) == 1 + meta["grasp"]["candidate_rank"]
        if made == 2:
            break
    assert made == 2


@needs_data
def test_same_seed_same_files_other_seed_other_cloth(generated, tmp_path):
    again = tmp_path / "b"
    other = tmp_path / "c"
    assert generate.main(["--out", str(again), "--count", "1", "--seed", "5", "--scale", "0.25", "--quiet"]) == 0
    assert generate.main(["--out", str(other), "--count", "1", "--seed", "6", "--scale", "0.25", "--quiet"]) == 0
    for f in SAMPLE_FILES + ["synthetic.json"]:
        assert (again / "sample_000000" / f).read_bytes() == (generated / "sample_000000" / f).read_bytes(), f
    a = json.loads((generated / "sample_000000" / "synthetic.json").read_text())["cloth"]
    c = json.loads((other / "sample_000000" / "synthetic.json").read_text())["cloth"]
    assert (a["width_m"], a["height_m"]) != (c["width_m"], c["height_m"])
    ma = np.asarray(Image.open(generated / "sample_000000" / "observation_start" / "cloth_mask.png"))
    mc = np.asarray(Image.open(other / "sample_000000" / "observation_start" / "cloth_mask.png"))
    assert (ma != mc).sum() > 50


def test_backgrounds_folder(tmp_path):
    rng = np.random.default_rng(0)
    for k in range(2):
        Image.fromarray(rng.integers(0, 255, (40, 60, 3), dtype=np.uint8)).save(tmp_path / f"bg{k}.jpg")
    bgs = generate.Backgrounds(tmp_path)
    img = bgs.sample(np.random.default_rng(1), 120, 68)
    assert img.shape == (68, 120, 3) and img.dtype == np.uint8
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(FileNotFoundError):
        generate.Backgrounds(empty)
    bad = tmp_path / "bad"
    bad.mkdir()
    Image.fromarray(img).save(bad / "frontal_image_grasp.jpg")
    with pytest.raises(ValueError):
        generate.Backgrounds(bad)
