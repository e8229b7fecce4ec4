//! The outcome measures of the unfolding task (SPEC §1): the cloth's area in the
//! result image and its coverage, area over the same item's manually stretched
//! reference area, both the competition's way and the paper's; and the Bradley–Terry
//! model of pairwise judgements of the paper's proxy study.

pub mod bradley_terry;
mod cloth_area;

pub use cloth_area::{competition_area, coverage, paper_area, CompetitionArea, DEPTH_BAND_M};
