//! The outcome measures of the unfolding task (SPEC §1): the cloth's area in the
//! result image and its coverage, area over the same item's manually stretched
//! reference area, both the competition's way and the paper's; the statistics of a set
//! of trials (means and rates with 95 % intervals, Welch's t-test); and the
//! Bradley–Terry model of pairwise judgements of the paper's proxy study.

pub mod bradley_terry;
mod cloth_area;
pub mod trial_statistics;

pub use cloth_area::{competition_area, coverage, paper_area, CompetitionArea, DEPTH_BAND_M};
