//! The plots of `cell eval summary` (crate `plotters`, PNG): per-item box plots of
//! coverage, one box per policy with the individual trials drawn over it as points
//! (the paper's results figure; Tukey whiskers), and a bar chart of each policy's mean coverage with
//! its 95 % interval (the ablation figure). The font is embedded (DejaVu Sans, see
//! assets/DejaVuSans.LICENSE), so the plots need no system fonts.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::Context;
use plotters::coord::ranged1d::SegmentValue;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::eval_summary::Summaries;

const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const SIZE: (u32, u32) = (1200, 700);
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn register_font() -> anyhow::Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    anyhow::ensure!(ok, "the embedded plot font could not be read");
    Ok(())
}

/// A deterministic spread in [-1, 1) of the points over their box (golden-ratio
/// sequence), so equal coverages stay visible.
fn jitter(k: usize) -> f64 {
    (k as f64 * 0.618_033_988_749_895).fract() * 2.0 - 1.0
}

/// Writes `coverage_by_item.png` and `coverage_by_policy.png` into `dir`.
pub fn write(dir: &Path, summaries: &Summaries, measure: &str) -> anyhow::Result<Vec<PathBuf>> {
    register_font()?;
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating the plot directory {}", dir.display()))?;
    let by_item = dir.join("coverage_by_item.png");
    box_plots(&by_item, summaries, measure)
        .map_err(|e| anyhow::anyhow!("{}: {e}", by_item.display()))?;
    let by_policy = dir.join("coverage_by_policy.png");
    bar_chart(&by_policy, summaries, measure)
        .map_err(|e| anyhow::anyhow!("{}: {e}", by_policy.display()))?;
    Ok(vec![by_item, by_policy])
}

/// Top of the coverage axis, percent: 110 %, or more when a coverage exceeds 100 %.
fn y_max(summaries: &Summaries) -> f64 {
    let top = summaries
        .values()
        .flat_map(|(all, _)| all.coverages.iter())
        .fold(1.0f64, |m, &v| m.max(v));
    100.0 * top * 1.1
}

/// Box-plot figures of one set of values: quartiles (linear interpolation) and the
/// whiskers to the furthest values within 1.5 IQR of the box (Tukey's, as
/// matplotlib draws them; plotters' own box plot draws the fences themselves).
struct BoxFigures {
    q1: f64,
    median: f64,
    q3: f64,
    low: f64,
    high: f64,
}

fn box_figures(values: &[f64]) -> Option<BoxFigures> {
    let mut v: Vec<f64> = values.to_vec();
    v.sort_by(f64::total_cmp);
    let quantile = |q: f64| {
        let at = q * (v.len() - 1) as f64;
        let (i, f) = (at.floor() as usize, at.fract());
        v[i] + (v[(i + 1).min(v.len() - 1)] - v[i]) * f
    };
    if v.is_empty() {
        return None;
    }
    let (q1, median, q3) = (quantile(0.25), quantile(0.5), quantile(0.75));
    let reach = 1.5 * (q3 - q1);
    let low = v.iter().copied().find(|&x| x >= q1 - reach).unwrap_or(q1);
    let high = v
        .iter()
        .rev()
        .copied()
        .find(|&x| x <= q3 + reach)
        .unwrap_or(q3);
    Some(BoxFigures {
        q1,
        median,
        q3,
        low,
        high,
    })
}

/// The item under an x position (items at 0, 1, ...), for the axis labels.
fn item_at(items: &[&str], x: f64) -> String {
    let i = x.round();
    if (x - i).abs() > 1e-6 || i < 0.0 {
        return String::new();
    }
    items
        .get(i as usize)
        .map_or(String::new(), |s| (*s).to_owned())
}

fn box_plots(
    path: &Path,
    summaries: &Summaries,
    measure: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut items: Vec<&str> = summaries
        .values()
        .flat_map(|(_, items)| items.keys().map(String::as_str))
        .collect();
    items.sort_unstable();
    items.dedup();
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Coverage per item ({measure} area)"),
            ("sans-serif", 28),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.5f64..items.len() as f64 - 0.5, 0f64..y_max(summaries))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(2 * items.len() + 1)
        .x_label_formatter(&|x| item_at(&items, *x))
        .y_desc("coverage (%)")
        .label_style(("sans-serif", 18))
        .draw()?;
    // Each item's unit of x is shared by the policies' boxes side by side.
    let policies = summaries.len().max(1) as f64;
    let slot = 0.8 / policies;
    for (p, (policy, (_, per_item))) in summaries.iter().enumerate() {
        let color = PALETTE[p % PALETTE.len()];
        let mut legend_drawn = false;
        for (item, g) in per_item {
            let Some(b) = box_figures(&g.coverages) else {
                continue;
            };
            let i = items.iter().position(|s| s == item).unwrap_or(0) as f64;
            let centre = i - 0.4 + slot * (p as f64 + 0.5);
            let (left, right) = (centre - 0.35 * slot, centre + 0.35 * slot);
            let y = |v: f64| 100.0 * v;
            let stroke = color.stroke_width(2);
            let mut shapes: Vec<PathElement<(f64, f64)>> = vec![
                PathElement::new(
                    vec![
                        (left, y(b.q1)),
                        (right, y(b.q1)),
                        (right, y(b.q3)),
                        (left, y(b.q3)),
                        (left, y(b.q1)),
                    ],
                    stroke,
                ),
                PathElement::new(
                    vec![(left, y(b.median)), (right, y(b.median))],
                    color.stroke_width(4),
                ),
                PathElement::new(vec![(centre, y(b.q3)), (centre, y(b.high))], stroke),
                PathElement::new(vec![(centre, y(b.q1)), (centre, y(b.low))], stroke),
            ];
            for w in [b.low, b.high] {
                shapes.push(PathElement::new(
                    vec![(centre - 0.15 * slot, y(w)), (centre + 0.15 * slot, y(w))],
                    stroke,
                ));
            }
            let series = chart.draw_series(shapes)?;
            if !legend_drawn {
                series.label(policy.as_str()).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 14, y + 6)], color.filled())
                });
                legend_drawn = true;
            }
            chart.draw_series(g.coverages.iter().enumerate().map(|(k, &v)| {
                Circle::new(
                    (centre + jitter(k) * 0.25 * slot, y(v)),
                    4,
                    color.mix(0.6).filled(),
                )
            }))?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 18))
        .draw()?;
    root.present()?;
    Ok(())
}

fn bar_chart(
    path: &Path,
    summaries: &Summaries,
    measure: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let policies: Vec<&String> = summaries.keys().collect();
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Mean coverage per policy ({measure} area), 95 % interval"),
            ("sans-serif", 28),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        // A discrete range includes its end: one segment per policy.
        .build_cartesian_2d(
            (0..policies.len().saturating_sub(1)).into_segmented(),
            0f64..y_max(summaries),
        )?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .y_desc("coverage (%)")
        .x_label_formatter(&|v| match v {
            SegmentValue::CenterOf(i) => policies.get(*i).map_or(String::new(), |s| (*s).clone()),
            _ => String::new(),
        })
        .label_style(("sans-serif", 18))
        .draw()?;
    for (i, (_, (overall, _))) in summaries.iter().enumerate() {
        let Some(m) = &overall.coverage else { continue };
        let color = PALETTE[i % PALETTE.len()];
        let mut bar = Rectangle::new(
            [
                (SegmentValue::Exact(i), 0.0),
                (SegmentValue::Exact(i + 1), 100.0 * m.mean),
            ],
            color.mix(0.8).filled(),
        );
        bar.set_margin(0, 0, 30, 30);
        chart.draw_series(std::iter::once(bar))?;
        if let Some([lo, hi]) = m.ci95 {
            chart.draw_series(std::iter::once(ErrorBar::new_vertical(
                SegmentValue::CenterOf(i),
                100.0 * lo.max(0.0),
                100.0 * m.mean,
                100.0 * hi,
                BLACK.stroke_width(2),
                20,
            )))?;
        }
    }
    root.present()?;
    Ok(())
}
