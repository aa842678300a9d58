//! Plots of a study's aggregate table, as PNG and SVG: with one swept parameter, each metric
//! against it with a band of one standard deviation over repetitions (the paper's robot figure);
//! with two, heat maps of each metric over the grid (its simulation figures), one row of them per
//! value of a third swept parameter if there is one.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use vswarm_metrics::Metric;

use crate::study::Study;
use crate::tables::{Table, read_csv};

/// The metrics drawn, in panel order.
pub const PLOTTED: [Metric; 5] = [
    Metric::Polarization,
    Metric::MeanDistance,
    Metric::LargestCluster,
    Metric::Overlap,
    Metric::StandOff,
];

const PANEL_W: u32 = 360;
const PANEL_H: u32 = 300;

/// Draws the plots of `study` from `dir/aggregate.csv` into `dir/plots/`; returns the files.
pub fn plot_study(study: &Study, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let table = read_csv(&dir.join("aggregate.csv"))?;
    let out = dir.join("plots");
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    if study.screen.is_some() {
        // A screen's cells are the grid again per factor end: its table is screen.md.
        return Ok(Vec::new());
    }
    let swept: Vec<&str> = study.swept.iter().map(|(n, _)| n.as_str()).collect();
    let title = format!("{} ({} model)", study.name, model_name(study));
    match swept.as_slice() {
        [] => Ok(Vec::new()),
        [x] => {
            let xs = numbers(&table, x)?;
            let series = |stem: &str| -> Result<(Vec<f64>, Vec<f64>), String> {
                Ok((
                    numbers(&table, &format!("{stem}_mean"))?,
                    numbers(&table, &format!("{stem}_std"))?,
                ))
            };
            let panels = PLOTTED
                .iter()
                .map(|metric| Ok((metric.label(), series(metric.name())?)))
                .collect::<Result<Vec<_>, String>>()?;
            let size = (PANEL_W * PLOTTED.len() as u32, PANEL_H + 40);
            let png = out.join("lines.png");
            let svg = out.join("lines.svg");
            lines(
                BitMapBackend::new(&png, size).into_drawing_area(),
                &title,
                x,
                &xs,
                &panels,
            )
            .map_err(|e| format!("{}: {e}", png.display()))?;
            lines(
                SVGBackend::new(&svg, size).into_drawing_area(),
                &title,
                x,
                &xs,
                &panels,
            )
            .map_err(|e| format!("{}: {e}", svg.display()))?;
            Ok(vec![png, svg])
        }
        [x, y, rest @ ..] if rest.len() <= 1 => {
            let grid = HeatGrid::new(&table, x, y, rest.first().copied())?;
            let size = (
                PANEL_W * PLOTTED.len() as u32,
                PANEL_H * grid.rows.len() as u32 + 40,
            );
            let png = out.join("heatmaps.png");
            let svg = out.join("heatmaps.svg");
            heatmaps(
                BitMapBackend::new(&png, size).into_drawing_area(),
                &title,
                &grid,
            )
            .map_err(|e| format!("{}: {e}", png.display()))?;
            heatmaps(
                SVGBackend::new(&svg, size).into_drawing_area(),
                &title,
                &grid,
            )
            .map_err(|e| format!("{}: {e}", svg.display()))?;
            Ok(vec![png, svg])
        }
        _ => Err(format!(
            "{}: plots take one to three swept parameters, the study sweeps {}",
            study.path.display(),
            swept.len()
        )),
    }
}

fn model_name(study: &Study) -> &'static str {
    match study.model {
        crate::ModelKind::Abm => "idealised",
        crate::ModelKind::Twin(_) => "twin",
    }
}

fn numbers(table: &Table, name: &str) -> Result<Vec<f64>, String> {
    table
        .column(name)
        .ok_or_else(|| format!("aggregate table has no column `{name}`"))?
        .numbers()
        .ok_or_else(|| format!("column `{name}` is not numeric, cannot be an axis"))
}

type Panel<'a> = (&'a str, (Vec<f64>, Vec<f64>));

fn lines<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x_name: &str,
    xs: &[f64],
    panels: &[Panel],
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let areas = root.split_evenly((1, panels.len()));
    let mut order: Vec<usize> = (0..xs.len()).collect();
    order.sort_by(|&a, &b| xs[a].total_cmp(&xs[b]));
    let (x_lo, x_hi) = padded_range(xs.iter().copied());
    for (area, (label, (means, stds))) in areas.iter().zip(panels) {
        let band = |sign: f64| {
            order
                .iter()
                .map(|&i| {
                    (
                        xs[i],
                        means[i] + sign * if stds[i].is_nan() { 0.0 } else { stds[i] },
                    )
                })
                .collect::<Vec<_>>()
        };
        let (upper, lower) = (band(1.0), band(-1.0));
        let (y_lo, y_hi) = padded_range(
            upper
                .iter()
                .chain(&lower)
                .map(|p| p.1)
                .filter(|v| v.is_finite()),
        );
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
        chart
            .configure_mesh()
            .x_desc(x_name)
            .y_desc(*label)
            .label_style(("sans-serif", 14))
            .draw()?;
        let outline: Vec<(f64, f64)> = upper
            .iter()
            .copied()
            .chain(lower.iter().rev().copied())
            .filter(|p| p.1.is_finite())
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(outline, BLUE.mix(0.2))))?;
        let line: Vec<(f64, f64)> = order
            .iter()
            .map(|&i| (xs[i], means[i]))
            .filter(|p| p.1.is_finite())
            .collect();
        chart.draw_series(LineSeries::new(line.clone(), BLUE.stroke_width(2)))?;
        chart.draw_series(line.iter().map(|&p| Circle::new(p, 3, BLUE.filled())))?;
    }
    root.present()?;
    Ok(())
}

fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 };
    (lo - pad, hi + pad)
}

/// A metric's means over the x, y grid, per value of an optional row parameter.
struct HeatGrid {
    x_name: String,
    y_name: String,
    x_values: Vec<f64>,
    y_values: Vec<f64>,
    /// Row label and, per plotted metric, `values[y][x]` (NaN where a cell is absent).
    rows: Vec<(String, Vec<Vec<Vec<f64>>>)>,
}

impl HeatGrid {
    fn new(table: &Table, x: &str, y: &str, row: Option<&str>) -> Result<Self, String> {
        let xs = numbers(table, x)?;
        let ys = numbers(table, y)?;
        let sorted_unique = |v: &[f64]| {
            let mut u = v.to_vec();
            u.sort_by(f64::total_cmp);
            u.dedup();
            u
        };
        let (x_values, y_values) = (sorted_unique(&xs), sorted_unique(&ys));
        let row_labels: Vec<String> = match row {
            Some(name) => {
                let column = table
                    .column(name)
                    .ok_or_else(|| format!("aggregate table has no column `{name}`"))?;
                (0..table.rows())
                    .map(|i| format!("{name} = {}", column.cell(i)))
                    .collect()
            }
            None => vec![String::new(); table.rows()],
        };
        let mut unique: Vec<String> = Vec::new();
        for label in &row_labels {
            if !unique.contains(label) {
                unique.push(label.clone());
            }
        }
        let metrics = PLOTTED
            .iter()
            .map(|metric| numbers(table, &format!("{}_mean", metric.name())))
            .collect::<Result<Vec<_>, _>>()?;
        let rows = unique
            .into_iter()
            .map(|label| {
                let grids = metrics
                    .iter()
                    .map(|values| {
                        let mut grid = vec![vec![f64::NAN; x_values.len()]; y_values.len()];
                        for i in (0..table.rows()).filter(|&i| row_labels[i] == label) {
                            let xi = x_values.iter().position(|&v| v == xs[i]).expect("listed");
                            let yi = y_values.iter().position(|&v| v == ys[i]).expect("listed");
                            grid[yi][xi] = values[i];
                        }
                        grid
                    })
                    .collect();
                (label, grids)
            })
            .collect();
        Ok(Self {
            x_name: x.to_string(),
            y_name: y.to_string(),
            x_values,
            y_values,
            rows,
        })
    }
}

/// Viridis, sampled at five stops and interpolated.
fn colour(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    if !t.is_finite() {
        return RGBColor(220, 220, 220);
    }
    let s = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let k = (s as usize).min(STOPS.len() - 2);
    let f = s - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |u: f64, v: f64| (u + (v - u) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A cell's value in at most about four characters.
fn cell_text(v: f64) -> String {
    match v.abs() {
        a if !a.is_finite() => String::new(),
        a if a >= 100.0 => format!("{v:.0}"),
        a if a >= 10.0 => format!("{v:.1}"),
        _ => format!("{v:.2}"),
    }
}

fn short(v: f64) -> String {
    let text = format!("{v}");
    if text.len() > 5 {
        format!("{v:.2}")
    } else {
        text
    }
}

fn heatmaps<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    grid: &HeatGrid,
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let areas = root.split_evenly((grid.rows.len(), PLOTTED.len()));
    let (nx, ny) = (grid.x_values.len() as i32, grid.y_values.len() as i32);
    for (r, (row_label, metrics)) in grid.rows.iter().enumerate() {
        for (m, metric) in PLOTTED.iter().enumerate() {
            let label = metric.label();
            let area = &areas[r * PLOTTED.len() + m];
            let values = &metrics[m];
            let (lo, hi) = values
                .iter()
                .flatten()
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            let caption = if lo.is_finite() {
                format!(
                    "{label}{}{row_label}: {lo:.2} (dark) to {hi:.2} (light)",
                    if row_label.is_empty() { "" } else { ", " }
                )
            } else {
                format!("{label}: no data")
            };
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 13))
                .margin(8)
                .x_label_area_size(38)
                .y_label_area_size(48)
                // A segmented range a..b has b - a + 1 segments.
                .build_cartesian_2d((0..nx - 1).into_segmented(), (0..ny - 1).into_segmented())?;
            let label_of = |values: &[f64], s: &SegmentValue<i32>| match s {
                SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
                    values.get(*i as usize).map_or(String::new(), |v| short(*v))
                }
                SegmentValue::Last => String::new(),
            };
            let x_labels = |s: &SegmentValue<i32>| label_of(&grid.x_values, s);
            let y_labels = |s: &SegmentValue<i32>| label_of(&grid.y_values, s);
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(grid.x_name.as_str())
                .y_desc(grid.y_name.as_str())
                .x_labels(nx as usize)
                .y_labels(ny as usize)
                .x_label_formatter(&x_labels)
                .y_label_formatter(&y_labels)
                .label_style(("sans-serif", 10))
                .draw()?;
            let span = if hi > lo { hi - lo } else { 1.0 };
            chart.draw_series((0..ny).flat_map(|yi| {
                (0..nx).map(move |xi| {
                    let v = values[yi as usize][xi as usize];
                    Rectangle::new(
                        [
                            (SegmentValue::Exact(xi), SegmentValue::Exact(yi)),
                            (SegmentValue::Exact(xi + 1), SegmentValue::Exact(yi + 1)),
                        ],
                        colour((v - lo) / span).filled(),
                    )
                })
            }))?;
            // Each cell's value, where the cells are wide enough to hold it.
            if nx <= 16 && ny <= 16 {
                chart.draw_series((0..ny).flat_map(|yi| {
                    (0..nx).map(move |xi| {
                        let v = values[yi as usize][xi as usize];
                        let ink = if (v - lo) / span > 0.6 { BLACK } else { WHITE };
                        Text::new(
                            cell_text(v),
                            (SegmentValue::CenterOf(xi), SegmentValue::CenterOf(yi)),
                            ("sans-serif", 9)
                                .into_font()
                                .color(&ink)
                                .pos(Pos::new(HPos::Center, VPos::Center)),
                        )
                    })
                }))?;
            }
        }
    }
    root.present()?;
    Ok(())
}
