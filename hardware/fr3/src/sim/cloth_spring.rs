/// A cloth held by both grippers, as the stretch primitive meets it: no force while
/// slack, then a linear spring between the two TCPs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClothSpring {
    /// The other gripper's TCP, in this arm's base frame.
    pub partner_tcp_base: [f64; 3],
    pub slack_length_m: f64,
    pub stiffness_n_m: f64,
}

impl ClothSpring {
    /// Force the cloth exerts on this arm's TCP at `tcp_base` (base frame).
    pub fn force_on(&self, tcp_base: &[f64; 3]) -> [f64; 3] {
        let d = [0, 1, 2].map(|i| self.partner_tcp_base[i] - tcp_base[i]);
        let length = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if length <= self.slack_length_m || length == 0.0 {
            return [0.0; 3];
        }
        let magnitude = self.stiffness_n_m * (length - self.slack_length_m);
        d.map(|c| magnitude * c / length)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slack_cloth_pulls_nothing_taut_cloth_pulls_toward_partner() {
        let s = ClothSpring { partner_tcp_base: [0.0, 1.0, 0.0], slack_length_m: 0.8, stiffness_n_m: 100.0 };
        assert_eq!(s.force_on(&[0.0, 0.3, 0.0]), [0.0; 3]);
        let f = s.force_on(&[0.0, 0.1, 0.0]);
        assert!((f[1] - 10.0).abs() < 1e-9 && f[0] == 0.0 && f[2] == 0.0, "{f:?}");
    }
}
