//! `hexfleet paper --figures DIR`: the paper's Figs 5-8 and Table I as SVG
//! charts (plotters), ours beside the paper's own values where its text
//! states them.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow};
use hexfleet_core::Method;
use hexfleet_core::io::write_atomic;
use plotters::prelude::*;

use crate::published::{PAPER_JAIN_CELLS, Row, TABLE_ONE};

/// Chart size in pixels.
const SIZE: (u32, u32) = (900, 540);
/// The x range: the paper's sides, 200-400 m, with a margin.
const SIDES: std::ops::Range<f64> = 180.0..420.0;

/// One line (or set of points) of a chart.
struct Series {
    name: String,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
    /// The paper's values: hollow markers, no line.
    paper: bool,
}

/// The colour of a method's series.
fn colour(method: Method) -> RGBColor {
    match method {
        Method::Cluster => RGBColor(31, 119, 180),
        Method::Coalition => RGBColor(214, 39, 40),
        Method::CoalitionAll => RGBColor(255, 127, 14),
        Method::Balanced => RGBColor(44, 160, 44),
    }
}

/// Our value of `value` per side for `method`, from the rows.
fn ours(rows: &[Row], method: Method, value: impl Fn(&Row) -> f64) -> Vec<(f64, f64)> {
    rows.iter().filter(|r| r.method == method).map(|r| (f64::from(r.side), value(r))).collect()
}

/// A series of ours for every method.
fn per_method(rows: &[Row], value: impl Fn(&Row) -> f64 + Copy) -> Vec<Series> {
    Method::ALL
        .iter()
        .map(|&m| Series { name: m.name().into(), colour: colour(m), points: ours(rows, m, value), paper: false })
        .collect()
}

/// Draws `series` as a line chart into an SVG text.
fn chart(title: &str, y_desc: &str, y: std::ops::Range<f64>, log_y: bool, series: &[Series]) -> Result<String> {
    // Fairness sits near 1: the legend goes below it; other charts rise to the right.
    let legend = if y.end <= 1.1 { SeriesLabelPosition::LowerLeft } else { SeriesLabelPosition::UpperLeft };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let mut builder = ChartBuilder::on(&root);
        builder.caption(title, ("sans-serif", 22)).margin(16).x_label_area_size(44).y_label_area_size(72);
        if log_y {
            let mut c = builder.build_cartesian_2d(SIDES, y.log_scale()).map_err(|e| anyhow!("{e}"))?;
            c.configure_mesh()
                .x_desc("side of the square area (m)")
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_desc(y_desc)
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .draw()
                .map_err(|e| anyhow!("{e}"))?;
            draw_series(&mut c, series, legend)?;
        } else {
            let mut c = builder.build_cartesian_2d(SIDES, y).map_err(|e| anyhow!("{e}"))?;
            c.configure_mesh()
                .x_desc("side of the square area (m)")
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_desc(y_desc)
                .draw()
                .map_err(|e| anyhow!("{e}"))?;
            draw_series(&mut c, series, legend)?;
        }
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    Ok(svg)
}

/// Draws the series and their legend on a chart of either y scale.
fn draw_series<'a, Y>(
    c: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
    series: &[Series],
    legend: SeriesLabelPosition,
) -> Result<()>
where
    Y: Ranged<ValueType = f64>,
{
    for s in series {
        let colour = s.colour;
        let style = if s.paper { colour.stroke_width(2) } else { colour.filled() };
        let points = s.points.clone();
        let drawn = if s.paper {
            c.draw_series(points.iter().map(|&p| TriangleMarker::new(p, 8, style)))
        } else {
            c.draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?;
            c.draw_series(points.iter().map(|&p| Circle::new(p, 4, style)))
        }
        .map_err(|e| anyhow!("{e}"))?;
        let paper = s.paper;
        drawn.label(s.name.clone()).legend(move |(x, y)| -> DynElement<'static, SVGBackend<'a>, (i32, i32)> {
            if paper {
                TriangleMarker::new((x + 10, y), 6, colour.filled()).into_dyn()
            } else {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3)).into_dyn()
            }
        });
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(legend)
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// Writes every chart into `dir` (created if missing); returns their paths.
pub fn write_all(dir: &Path, rows: &[Row]) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create --figures {}", dir.display()))?;
    let mut charts = Vec::new();

    // Fig. 5: each UAV's cells, one point per UAV, the methods side by side.
    let mut fig5 = Vec::new();
    for (k, &m) in Method::ALL.iter().enumerate() {
        let shift = (k as f64 - 1.5) * 6.0;
        let points = rows
            .iter()
            .filter(|r| r.method == m)
            .flat_map(|r| r.plan.metrics.per_uav.iter().map(move |u| (f64::from(r.side) + shift, u.cells as f64)))
            .collect();
        fig5.push(Series { name: m.name().into(), colour: colour(m), points, paper: false });
    }
    let most = rows.iter().flat_map(|r| r.plan.metrics.per_uav.iter().map(|u| u.cells)).max().unwrap_or(1);
    charts.push(("fig5-cells-per-uav.svg", points_chart("Fig. 5: cells per UAV", most as f64 * 1.1, &fig5)?));

    // Fig. 6: Jain on cells, with the paper's stated values.
    let mut fig6 = per_method(rows, |r| r.plan.metrics.jain_cells);
    for m in [Method::Cluster, Method::Coalition] {
        let points = PAPER_JAIN_CELLS.iter().filter(|p| p.0 == m).map(|p| (f64::from(p.1), p.2)).collect();
        let name = format!("{} (paper; at 200-250 m: at least)", m.name());
        fig6.push(Series { name, colour: colour(m), points, paper: true });
    }
    charts.push((
        "fig6-jain-cells.svg",
        chart("Fig. 6: Jain's index on cells", "Jain (cells)", 0.4..1.02, false, &fig6)?,
    ));

    // Fig. 7: Jain on distances (the paper: "similar results", no values).
    let fig7 = per_method(rows, |r| r.plan.metrics.jain_distance);
    charts.push((
        "fig7-jain-distance.svg",
        chart("Fig. 7: Jain's index on distances", "Jain (distance)", 0.4..1.02, false, &fig7)?,
    ));

    // Fig. 8: average distance (no values in the paper's text).
    let fig8 = per_method(rows, |r| r.plan.metrics.average_distance_m);
    let longest = fig8.iter().flat_map(|s| s.points.iter().map(|p| p.1)).fold(1.0, f64::max);
    charts.push((
        "fig8-average-distance.svg",
        chart("Fig. 8: average distance per UAV", "metres", 0.0..longest * 1.1, false, &fig8)?,
    ));

    // Table I: processing time, ours and the paper's.
    let mut time = per_method(rows, |r| (r.timings.assign + r.timings.tours).as_secs_f64().max(1e-6));
    time.push(Series {
        name: "cluster (paper)".into(),
        colour: colour(Method::Cluster),
        points: TABLE_ONE.iter().map(|r| (f64::from(r.0), r.2)).collect(),
        paper: true,
    });
    time.push(Series {
        name: "coalition (paper)".into(),
        colour: colour(Method::Coalition),
        points: TABLE_ONE.iter().map(|r| (f64::from(r.0), r.3)).collect(),
        paper: true,
    });
    charts.push((
        "table1-time.svg",
        chart("Table I: processing time (assignment + tours)", "seconds", 1e-6..1e5, true, &time)?,
    ));

    let switches = |r: &Row| r.plan.metrics.switches as f64;
    charts.push(("table1-switches.svg", coalition_chart(rows, "switches", switches, |r| r.4 as f64)?));
    let iterations = |r: &Row| r.plan.metrics.rounds as f64;
    charts.push(("table1-iterations.svg", coalition_chart(rows, "iterations", iterations, |r| r.5 as f64)?));

    let mut written = Vec::new();
    for (name, svg) in charts {
        let path = dir.join(name);
        write_atomic(&path, svg.as_bytes()).with_context(|| format!("cannot write {}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// Table I's `what` (switches or iterations) of the coalition game's two
/// readings (`ours`) beside the paper's (`paper`, from a Table I row).
fn coalition_chart(
    rows: &[Row],
    what: &str,
    ours_of: impl Fn(&Row) -> f64 + Copy,
    paper: impl Fn(&(u32, usize, f64, f64, usize, usize)) -> f64,
) -> Result<String> {
    let mut series: Vec<Series> = [Method::Coalition, Method::CoalitionAll]
        .iter()
        .map(|&m| Series {
            name: format!("{} {what}", m.name()),
            colour: colour(m),
            points: ours(rows, m, ours_of),
            paper: false,
        })
        .collect();
    series.push(Series {
        name: format!("{what} (paper)"),
        colour: RGBColor(0, 0, 0),
        points: TABLE_ONE.iter().map(|r| (f64::from(r.0), paper(r))).collect(),
        paper: true,
    });
    let most = series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).fold(1.0, f64::max);
    chart(&format!("Table I: {what} of the coalition game"), what, 0.0..most * 1.2, false, &series)
}

/// Points only (no lines): Fig. 5's cells per UAV.
fn points_chart(title: &str, top: f64, series: &[Series]) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let mut c = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d(SIDES, 0.0..top)
            .map_err(|e| anyhow!("{e}"))?;
        c.configure_mesh()
            .x_desc("side of the square area (m)")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_desc("cells of a UAV")
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        for s in series {
            let colour = s.colour;
            c.draw_series(s.points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                .map_err(|e| anyhow!("{e}"))?
                .label(s.name.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        }
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    Ok(svg)
}
