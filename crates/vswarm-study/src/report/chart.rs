//! The report's plot: each study's mean P against the gain with its 95 % bootstrap band, on the
//! asinh scale the fitted curves use.

use std::path::Path;

use plotters::prelude::*;

use crate::curve::GainScale;
use crate::report::sweep::Sweep1d;
use crate::stats::bootstrap::mean_intervals;

pub fn draw_png(path: &Path, parameter: &str, sweeps: &[&Sweep1d]) -> Result<(), String> {
    draw(
        BitMapBackend::new(path, (1000, 600)).into_drawing_area(),
        parameter,
        sweeps,
    )
    .map_err(|e| format!("{}: {e}", path.display()))
}

pub fn draw_svg(path: &Path, parameter: &str, sweeps: &[&Sweep1d]) -> Result<(), String> {
    draw(
        SVGBackend::new(path, (1000, 600)).into_drawing_area(),
        parameter,
        sweeps,
    )
    .map_err(|e| format!("{}: {e}", path.display()))
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    parameter: &str,
    sweeps: &[&Sweep1d],
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let all: Vec<f64> = sweeps.iter().flat_map(|s| s.values.clone()).collect();
    let scale = GainScale::of(&all).unwrap_or(GainScale { step: 1.0 });
    let u_hi = all.iter().map(|&x| scale.to_u(x)).fold(0.0f64, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "polarization against {parameter} (asinh scale; band: 95 % bootstrap interval of the mean)"
            ),
            ("sans-serif", 18),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..u_hi * 1.03 + 1e-9, 0.0..1.0)?;
    let ticks: Vec<f64> = [0.0, 0.01, 0.03, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0]
        .into_iter()
        .filter(|&x| x == 0.0 || x >= scale.step * 0.99)
        .collect();
    // Candidate label positions every `half_step * 2` in u; each tick labels the nearest one.
    const CANDIDATES: usize = 400;
    let half_step = u_hi * 1.03 / CANDIDATES as f64 / 2.0;
    let label = |u: &f64| {
        ticks
            .iter()
            .find(|&&t| (scale.to_u(t) - u).abs() <= half_step)
            .map_or(String::new(), |t| format!("{t}"))
    };
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_desc(format!("{parameter} (asinh scale)"))
        .y_desc("polarization P")
        .x_labels(CANDIDATES)
        .x_label_formatter(&label)
        .label_style(("sans-serif", 14))
        .draw()?;
    for (k, sweep) in sweeps.iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let (means, _) = sweep.mean_sd("polarization");
        let bands = mean_intervals(sweep.polarization(), k as u64);
        let u: Vec<f64> = sweep.values.iter().map(|&x| scale.to_u(x)).collect();
        let point = |i: usize, upper: bool| {
            let (lo, hi) = bands[i].unwrap_or((means[i], means[i]));
            (u[i], if upper { hi } else { lo })
        };
        let n = sweep.values.len();
        let outline: Vec<(f64, f64)> = (0..n)
            .map(|i| point(i, true))
            .chain((0..n).rev().map(|i| point(i, false)))
            .filter(|p| p.1.is_finite())
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(outline, colour.mix(0.12))))?;
        let line: Vec<(f64, f64)> = (0..n)
            .map(|i| (u[i], means[i]))
            .filter(|p| p.1.is_finite())
            .collect();
        chart
            .draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))?
            .label(sweep.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
            });
        chart.draw_series(line.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    root.present()?;
    Ok(())
}
