"""Rectangular cloth mesh and a position-based-dynamics hanging simulation.

The cloth is a regular grid of ``nu`` x ``nv`` vertices spanning ``width`` x ``height``
metres; vertex ``r * nu + c`` sits at row ``r`` (along the height) and column ``c``
(along the width).  Distance constraints: structural (grid neighbours), shear
(diagonals) and bending (two apart).  The solver is position-based dynamics (Müller et
al. 2007) with the "small steps" scheme (many substeps, one constraint sweep each,
Macklin et al. 2019).  Each constraint family is split into four colour groups in which
no vertex appears twice, so each group is projected exactly (Gauss-Seidel between
groups) with a handful of vectorised numpy operations and no per-vertex Python loop.

One vertex (a corner or any boundary vertex) is pinned at the holding gripper's TCP;
long-range attachment constraints (each vertex no farther from the pin than its rest
distance, Kim et al. 2012) stop the stretch along the load path; gravity, velocity
damping and a floor plane with sticking friction act on the rest.
``simulate_hanging`` runs until the cloth is at rest (maximum vertex speed below a
threshold) or a step limit, then a few gravity-free constraint sweeps remove the
residual stretch of the iterative solver.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

GRAVITY = np.array([0.0, 0.0, -9.81])


@dataclass
class ConstraintGroup:
    """Distance constraints with no vertex appearing twice (projected at once)."""

    i: np.ndarray
    j: np.ndarray
    rest: np.ndarray
    stiffness: float


@dataclass
class ClothMesh:
    width: float
    height: float
    nu: int  # vertices along the width (columns)
    nv: int  # vertices along the height (rows)
    rest_positions: np.ndarray  # (N, 3): the flat sheet in its own plane (z = 0)
    uv: np.ndarray  # (N, 2) texture coordinates in [0, 1]
    faces: np.ndarray  # (F, 3) vertex indices, counter-clockwise seen from +z of the rest plane
    structural: list[ConstraintGroup] = field(default_factory=list)
    shear: list[ConstraintGroup] = field(default_factory=list)
    bending: list[ConstraintGroup] = field(default_factory=list)

    @property
    def n_vertices(self) -> int:
        return self.nu * self.nv

    def index(self, row: int, col: int) -> int:
        return row * self.nu + col

    def corners(self) -> np.ndarray:
        """The four corner vertices in boundary order: r0c0, r0cN, rNcN, rNc0."""
        nu, nv = self.nu, self.nv
        return np.array([0, nu - 1, nv * nu - 1, (nv - 1) * nu])

    def boundary_loop(self) -> np.ndarray:
        """Boundary vertices in order, starting at corner r0c0, going along row 0 first."""
        nu, nv = self.nu, self.nv
        top = [self.index(0, c) for c in range(nu)]
        right = [self.index(r, nu - 1) for r in range(1, nv)]
        bottom = [self.index(nv - 1, c) for c in range(nu - 2, -1, -1)]
        left = [self.index(r, 0) for r in range(nv - 2, 0, -1)]
        return np.array(top + right + bottom + left)

    def structural_edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        i = np.concatenate([g.i for g in self.structural])
        j = np.concatenate([g.j for g in self.structural])
        rest = np.concatenate([g.rest for g in self.structural])
        return i, j, rest


def _groups(idx: np.ndarray, a_sel, b_sel, colour, rest_pos: np.ndarray, stiffness: float) -> list[ConstraintGroup]:
    """Constraints between idx[a_sel] and idx[b_sel], split by the `colour` array (0..3)."""
    a = idx[a_sel].ravel()
    b = idx[b_sel].ravel()
    col = np.broadcast_to(colour, idx[a_sel].shape).ravel()
    out = []
    for k in range(4):
        m = col == k
        if not m.any():
            continue
        ia, ib = a[m], b[m]
        rest = np.linalg.norm(rest_pos[ib] - rest_pos[ia], axis=1)
        out.append(ConstraintGroup(ia, ib, rest, stiffness))
    return out


def make_cloth(width: float, height: float, nu: int, nv: int, shear_stiffness: float = 0.8, bend_stiffness: float = 0.2) -> ClothMesh:
    """A flat rectangular grid mesh with its constraint groups."""
    if nu < 3 or nv < 3:
        raise ValueError(f"cloth grid {nu} x {nv}: need at least 3 x 3 vertices")
    cols = np.linspace(0.0, width, nu)
    rows = np.linspace(0.0, height, nv)
    xx, yy = np.meshgrid(cols, rows)  # (nv, nu)
    rest = np.stack([xx.ravel(), yy.ravel(), np.zeros(nu * nv)], axis=1)
    uv = np.stack([xx.ravel() / width, yy.ravel() / height], axis=1)
    idx = np.arange(nu * nv).reshape(nv, nu)

    # Two triangles per quad, alternating the diagonal for a less biased mesh.
    a = idx[:-1, :-1].ravel()
    b = idx[:-1, 1:].ravel()
    c = idx[1:, 1:].ravel()
    d = idx[1:, :-1].ravel()
    rr, cc = np.meshgrid(np.arange(nv - 1), np.arange(nu - 1), indexing="ij")
    alt = ((rr + cc) % 2 == 0).ravel()
    t1 = np.where(alt[:, None], np.stack([a, b, c], 1), np.stack([a, b, d], 1))
    t2 = np.where(alt[:, None], np.stack([a, c, d], 1), np.stack([b, c, d], 1))
    faces = np.concatenate([t1, t2]).astype(np.int64)

    r_idx, c_idx = np.meshgrid(np.arange(nv), np.arange(nu), indexing="ij")
    s = 1.0
    structural = (
        # horizontal (r, c)-(r, c+1) coloured by c % 2, vertical by r % 2 (+2)
        _groups(idx, (slice(None), slice(None, -1)), (slice(None), slice(1, None)), c_idx[:, :-1] % 2, rest, s)
        + _groups(idx, (slice(None, -1), slice(None)), (slice(1, None), slice(None)), r_idx[:-1, :] % 2, rest, s)
    )
    shear = _groups(idx, (slice(None, -1), slice(None, -1)), (slice(1, None), slice(1, None)), r_idx[:-1, :-1] % 2, rest, shear_stiffness) + _groups(
        idx, (slice(None, -1), slice(1, None)), (slice(1, None), slice(None, -1)), r_idx[:-1, 1:] % 2, rest, shear_stiffness
    )
    bending = _groups(idx, (slice(None), slice(None, -2)), (slice(None), slice(2, None)), (c_idx[:, :-2] // 2) % 2, rest, bend_stiffness) + _groups(
        idx, (slice(None, -2), slice(None)), (slice(2, None), slice(None)), (r_idx[:-2, :] // 2) % 2, rest, bend_stiffness
    )
    return ClothMesh(width, height, nu, nv, rest, uv, faces, structural, shear, bending)


def vertex_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals (unit; on the rest sheet's +z side)."""
    p0, p1, p2 = positions[faces[:, 0]], positions[faces[:, 1]], positions[faces[:, 2]]
    fn = np.cross(p1 - p0, p2 - p0)
    n = np.zeros_like(positions)
    for k in range(3):
        np.add.at(n, faces[:, k], fn)
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.maximum(norm, 1e-12)


def _project_group(p: np.ndarray, g: ConstraintGroup, wi: np.ndarray, wj: np.ndarray, stiffness: float) -> None:
    d = p[g.j] - p[g.i]
    length = np.sqrt(np.einsum("ij,ij->i", d, d))
    corr = (stiffness * (length - g.rest) / np.maximum(length, 1e-12))[:, None] * d
    p[g.i] += wi[:, None] * corr
    p[g.j] -= wj[:, None] * corr


@dataclass
class SimResult:
    positions: np.ndarray
    steps: int
    max_speed: float  # m/s at the last dynamic step
    settled: bool


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rotation taking unit vector a to unit vector b (Rodrigues)."""
    v = np.cross(a, b)
    c = float(np.dot(a, b))
    if c < -1.0 + 1e-9:  # opposite: rotate by pi about any axis orthogonal to a
        axis = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(axis) < 1e-6:
            axis = np.cross(a, [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def initial_state(mesh: ClothMesh, held: int, tcp: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A randomly rotated, folded and crumpled sheet with vertex `held` at `tcp`.

    The sheet hangs roughly downwards from the held vertex (the direction from it to
    the sheet's centre is tilted up to 45 degrees from the vertical), is turned by a
    random angle about that direction, may be folded along a random line, and gets a
    smooth random out-of-plane displacement (a few centimetres).
    """
    rest = mesh.rest_positions.copy()
    w, h = mesh.width, mesh.height
    # Smooth crumple: a few random plane waves out of the sheet's plane.
    z = np.zeros(len(rest))
    for _ in range(rng.integers(2, 5)):
        k = rng.normal(size=2)
        k *= rng.uniform(4.0, 14.0) / np.linalg.norm(k)  # rad/m: wavelengths 0.45-1.6 m
        z += rng.uniform(0.005, 0.03) * np.sin(rest[:, :2] @ k + rng.uniform(0, 2 * np.pi))
    rest[:, 2] = z
    # Optional fold along a random line through the sheet.
    if rng.random() < 0.5:
        centre = np.array([rng.uniform(0.25, 0.75) * w, rng.uniform(0.25, 0.75) * h, 0.0])
        theta = rng.uniform(0, np.pi)
        line = np.array([np.cos(theta), np.sin(theta), 0.0])
        normal_in_plane = np.array([-line[1], line[0], 0.0])
        side = (rest - centre) @ normal_in_plane
        held_side = np.sign(side[held]) or 1.0
        moving = side * held_side < 0  # fold the half that does not hold the gripper
        rot = _axis_angle(line, rng.uniform(-2.0, 2.0))
        rest[moving] = (rest[moving] - centre) @ rot.T + centre
    # Orient: held vertex at the origin, centre pointing (tilted) down.
    rel = rest - rest[held]
    to_centre = np.array([w / 2, h / 2, 0.0]) - mesh.rest_positions[held]
    to_centre /= np.linalg.norm(to_centre)
    tilt = rng.uniform(0, np.radians(45))
    az = rng.uniform(0, 2 * np.pi)
    down = np.array([np.sin(tilt) * np.cos(az), np.sin(tilt) * np.sin(az), -np.cos(tilt)])
    r1 = _rotation_between(to_centre, down)
    r2 = _axis_angle(down, rng.uniform(0, 2 * np.pi))
    return rel @ (r2 @ r1).T + tcp


def simulate_hanging(
    mesh: ClothMesh,
    held: int,
    start: np.ndarray,
    *,
    substeps_per_second: float = 120.0,
    max_time: float = 8.0,
    min_time: float = 1.5,
    damping: float = 2.0,
    rest_speed: float = 0.02,
    floor_z: float | None = 0.0,
    relax_sweeps: int = 300,
) -> SimResult:
    """Lets the cloth, pinned at vertex `held` (kept at start[held]), hang until at rest.

    damping: velocity decay rate (1/s); rest_speed: the cloth counts as at rest when no
    vertex moves faster (m/s); floor_z: a floor plane the cloth cannot pass (None: none).
    """
    h = 1.0 / substeps_per_second
    x = start.astype(float).copy()
    pin = x[held].copy()
    inv_mass = np.ones(len(x))
    inv_mass[held] = 0.0
    groups = mesh.structural + mesh.shear + mesh.bending
    weights = []
    for g in groups:
        wsum = inv_mass[g.i] + inv_mass[g.j]
        wsum = np.where(wsum > 0, wsum, 1.0)
        weights.append((inv_mass[g.i] / wsum, inv_mass[g.j] / wsum))
    # Long-range attachments (Kim et al. 2012): no vertex farther from the pin than its
    # rest (geodesic = straight, the sheet is convex) distance; stops the load-path stretch.
    lra_rest = np.linalg.norm(mesh.rest_positions - mesh.rest_positions[held], axis=1)

    def attach(p: np.ndarray) -> None:
        d = p - pin
        dist = np.sqrt(np.einsum("ij,ij->i", d, d))
        over = dist > lra_rest
        if over.any():
            p[over] = pin + d[over] * (lra_rest[over] / dist[over])[:, None]

    v = np.zeros_like(x)
    decay = np.exp(-damping * h)
    dv = GRAVITY * h
    max_steps = int(round(max_time / h))
    min_steps = int(round(min_time / h))
    check_every = 20
    speed = np.inf
    settled = False
    step = 0
    for step in range(1, max_steps + 1):
        v += dv
        v *= decay
        p = x + v * h
        attach(p)
        for g, (wi, wj) in zip(groups, weights):
            _project_group(p, g, wi, wj, g.stiffness)
        if floor_z is not None:
            below = p[:, 2] < floor_z
            if below.any():
                p[below, 2] = floor_z
                p[below, :2] = x[below, :2]  # sticking friction
        p[held] = pin
        if step % check_every == 0:
            speed = float(np.sqrt(np.max(np.einsum("ij,ij->i", p - x, p - x)))) / h
        v = (p - x) / h
        x = p
        if step % check_every == 0 and step >= min_steps and speed < rest_speed:
            settled = True
            break
    # Gravity-free sweeps of the structural constraints remove the solver's residual stretch.
    s_weights = weights[: len(mesh.structural)]
    for _ in range(relax_sweeps):
        attach(x)
        for g, (wi, wj) in zip(mesh.structural, s_weights):
            _project_group(x, g, wi, wj, 1.0)
        if floor_z is not None:
            np.maximum(x[:, 2], floor_z, out=x[:, 2])
        x[held] = pin
    return SimResult(x, step, speed, settled)


@dataclass
class HangingCloth:
    mesh: ClothMesh
    held: int  # the pinned vertex
    held_kind: str  # "corner" or "edge"
    positions: np.ndarray  # (N, 3) world frame, at rest
    sim: SimResult


def random_hanging_cloth(rng: np.random.Generator, tcp: np.ndarray, *, corner_probability: float = 0.5, max_hang: float | None = None) -> HangingCloth:
    """A random cloth (towel- or shirt-like proportions), held at a corner or a random
    boundary vertex at `tcp`, simulated to rest.

    max_hang: the largest straight distance from the held vertex to any cloth vertex
    (default: TCP height - 3 cm, so the cloth hangs free above the table at z = 0);
    larger cloths are scaled down.
    """
    tcp = np.asarray(tcp, dtype=float)
    if max_hang is None:
        max_hang = max(0.2, float(tcp[2]) - 0.03)
    kind = rng.choice(["towel", "square", "long"], p=[0.5, 0.25, 0.25])
    if kind == "square":
        width = rng.uniform(0.3, 0.6)
        height = width * rng.uniform(0.9, 1.1)
    elif kind == "long":
        width = rng.uniform(0.3, 0.5)
        height = rng.uniform(max(0.55, 1.4 * width), 0.9)
    else:
        width = rng.uniform(0.35, 0.7)
        height = rng.uniform(0.3, 0.9)
    if rng.random() < 0.5:
        width, height = height, width
    width, height = min(width, 0.9), min(height, 0.9)
    # The held vertex, chosen in normalised sheet coordinates (corner or boundary point).
    if rng.random() < corner_probability:
        held_kind = "corner"
        fu, fv = float(rng.integers(0, 2)), float(rng.integers(0, 2))
    else:
        held_kind = "edge"
        t = rng.uniform(0.08, 0.92)
        side = rng.integers(0, 4)
        fu, fv = [(t, 0.0), (1.0, t), (t, 1.0), (0.0, t)][side]
    # Keep the hanging cloth off the table: the farthest vertex from the held point
    # (the hanging length when straight) at most `max_hang` below the TCP.
    reach = np.hypot(max(fu, 1 - fu) * width, max(fv, 1 - fv) * height)
    if reach > max_hang:
        width, height = width * max_hang / reach, height * max_hang / reach
    spacing = max(width, height) / rng.integers(26, 38)
    nu = int(np.clip(round(width / spacing) + 1, 12, 40))
    nv = int(np.clip(round(height / spacing) + 1, 12, 40))
    mesh = make_cloth(width, height, nu, nv, shear_stiffness=rng.uniform(0.5, 1.0), bend_stiffness=rng.uniform(0.1, 1.0))
    held = mesh.index(int(round(fv * (nv - 1))), int(round(fu * (nu - 1))))
    start = initial_state(mesh, held, tcp, rng)
    sim = simulate_hanging(mesh, held, start, damping=rng.uniform(1.5, 3.0))
    return HangingCloth(mesh, held, held_kind, sim.positions, sim)
