/// The cloth's rest grid: where each particle sits on the flat, unstretched cloth.
/// Every model starts from these coordinates, and the renderer takes its texture and
/// neighbours (for surface normals) from them. Particle `i` is column `i % cols`
/// (along `cloth_size_m[0]`, u) and row `i / cols` (along `cloth_size_m[1]`, v).
#[derive(Clone, Debug)]
pub(crate) struct RestGrid {
    pub cols: usize,
    pub rows: usize,
    /// Rest distance between neighbours along u and v, metres.
    pub step: [f64; 2],
    pub size: [f64; 2],
}

impl RestGrid {
    pub fn new(size: [f64; 2], particles: usize) -> Self {
        let long = size[0].max(size[1]);
        let count = |side: f64| ((particles as f64 * side / long).round() as usize).max(2);
        let (cols, rows) = (count(size[0]), count(size[1]));
        Self {
            cols,
            rows,
            step: [size[0] / (cols - 1) as f64, size[1] / (rows - 1) as f64],
            size,
        }
    }

    pub fn len(&self) -> usize {
        self.cols * self.rows
    }

    /// Rest coordinates (u, v) of particle `i`, metres from the cloth's corner.
    pub fn uv(&self, i: usize) -> [f64; 2] {
        [(i % self.cols) as f64 * self.step[0], (i / self.cols) as f64 * self.step[1]]
    }

    /// The larger neighbour distance: what a particle has to cover when rendered.
    pub fn spacing(&self) -> f64 {
        self.step[0].max(self.step[1])
    }

    /// Neighbours of `i` along u (before, after) and v (before, after), clamped at
    /// the border so that central differences become one-sided there.
    pub fn neighbours(&self, i: usize) -> [usize; 4] {
        let (c, r) = (i % self.cols, i / self.cols);
        let at = |c: usize, r: usize| r * self.cols + c;
        [
            at(c.saturating_sub(1), r),
            at((c + 1).min(self.cols - 1), r),
            at(c, r.saturating_sub(1)),
            at(c, (r + 1).min(self.rows - 1)),
        ]
    }
}
