use crate::error::{SceneError, SettingViolation};

/// What the simulated cloth and table are like. [`Default`] is the ICRA 2024 cell:
/// a 50 x 40 cm towel crumpled into a 30 x 30 cm pile in front of the right arm.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSettings {
    /// Cloth side lengths, metres (e.g. [0.5, 0.4]); each 0.1..=1.5.
    pub cloth_size_m: [f64; 2],
    /// Particles along the longer side (e.g. 40), 8..=200; the other side proportionally.
    pub particles: usize,
    /// Where the crumpled cloth lies on the table: x, y bounds of the pile's
    /// footprint, metres. Inside the table, and no larger than the cloth in each axis
    /// (a footprint larger than the cloth would stretch it).
    pub pile_min_m: [f64; 2],
    pub pile_max_m: [f64; 2],
    /// Height of the pile's highest point above the table, metres, drawn uniformly
    /// per pile (e.g. [0.08, 0.14]); each 0.02..=0.5, low <= high.
    pub pile_height_m: [f64; 2],
    /// A gripper that closes within this distance of a cloth particle takes hold of
    /// it (e.g. 0.04); 0.001..=0.2.
    pub grasp_radius_m: f64,
    /// Height of the table top, metres (0.0 in the cell); -1.0..=2.0.
    pub table_top_z_m: f64,
    /// Table extent in x and y (for rendering), metres.
    pub table_min_m: [f64; 2],
    pub table_max_m: [f64; 2],
}

impl Default for SceneSettings {
    fn default() -> Self {
        Self {
            cloth_size_m: [0.5, 0.4],
            particles: 40,
            pile_min_m: [-0.25, -0.25],
            pile_max_m: [0.05, 0.05],
            pile_height_m: [0.08, 0.14],
            grasp_radius_m: 0.04,
            table_top_z_m: 0.0,
            table_min_m: [-0.6, -1.0],
            table_max_m: [0.6, 1.0],
        }
    }
}

/// Smallest pile footprint side, metres: below it the pile is a needle.
const MIN_FOOTPRINT_M: f64 = 0.02;

impl SceneSettings {
    /// Checks every field; the error lists each bad value with its field and the
    /// allowed range.
    pub fn validate(&self) -> Result<(), SceneError> {
        let mut bad = Vec::new();
        let mut range = |field: String, value: f64, lo: f64, hi: f64| {
            if !(value.is_finite() && lo <= value && value <= hi) {
                bad.push(SettingViolation {
                    field,
                    value: value.to_string(),
                    expected: format!("{lo}..={hi}"),
                });
            }
        };
        for k in 0..2 {
            range(format!("cloth_size_m[{k}]"), self.cloth_size_m[k], 0.1, 1.5);
        }
        range("grasp_radius_m".into(), self.grasp_radius_m, 0.001, 0.2);
        range("table_top_z_m".into(), self.table_top_z_m, -1.0, 2.0);
        for k in 0..2 {
            range(format!("table_min_m[{k}]"), self.table_min_m[k], -10.0, 10.0);
            range(format!("table_max_m[{k}]"), self.table_max_m[k], self.table_min_m[k] + 0.1, 10.0);
        }
        for k in 0..2 {
            range(
                format!("pile_min_m[{k}]"),
                self.pile_min_m[k],
                self.table_min_m[k],
                self.table_max_m[k] - MIN_FOOTPRINT_M,
            );
            let widest = (self.pile_min_m[k] + self.cloth_size_m[k]).min(self.table_max_m[k]);
            range(format!("pile_max_m[{k}]"), self.pile_max_m[k], self.pile_min_m[k] + MIN_FOOTPRINT_M, widest);
        }
        range("pile_height_m[0]".into(), self.pile_height_m[0], 0.02, 0.5);
        range("pile_height_m[1]".into(), self.pile_height_m[1], self.pile_height_m[0].max(0.02), 0.5);
        if !(8..=200).contains(&self.particles) {
            bad.push(SettingViolation {
                field: "particles".into(),
                value: self.particles.to_string(),
                expected: "8..=200".into(),
            });
        }
        if bad.is_empty() {
            Ok(())
        } else {
            Err(SceneError::Settings(bad))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(s: &SceneSettings) -> String {
        s.validate().expect_err("must be rejected").to_string()
    }

    #[test]
    fn default_is_valid() {
        SceneSettings::default().validate().unwrap();
    }

    #[test]
    fn each_bad_value_is_named_with_field_value_and_range() {
        let s = SceneSettings {
            particles: 3,
            cloth_size_m: [2.5, 0.4],
            ..Default::default()
        };
        let m = message(&s);
        assert!(m.contains("particles = 3, expected 8..=200"), "{m}");
        assert!(m.contains("cloth_size_m[0] = 2.5, expected 0.1..=1.5"), "{m}");
        assert!(!m.contains("cloth_size_m[1]"), "{m}");
    }

    #[test]
    fn pile_must_fit_the_table_and_the_cloth() {
        // 0.45 m wide footprint for a 0.4 m wide cloth.
        let m = message(&SceneSettings {
            pile_max_m: [0.05, 0.2],
            ..Default::default()
        });
        assert!(m.contains("pile_max_m[1] = 0.2"), "{m}");
        let m = message(&SceneSettings {
            pile_min_m: [-0.7, -0.25],
            ..Default::default()
        });
        assert!(m.contains("pile_min_m[0] = -0.7"), "{m}");
    }

    #[test]
    fn height_range_must_be_ordered_and_nan_is_rejected() {
        let m = message(&SceneSettings {
            pile_height_m: [0.14, 0.08],
            grasp_radius_m: f64::NAN,
            ..Default::default()
        });
        assert!(m.contains("pile_height_m[1] = 0.08, expected 0.14..=0.5"), "{m}");
        assert!(m.contains("grasp_radius_m = NaN"), "{m}");
    }
}
