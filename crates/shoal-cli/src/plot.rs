//! SVG plots of calibration figures (plotters).

use std::path::Path;

use anyhow::anyhow;
use plotters::prelude::*;
use shoal::motor::calibrate::CalibrationReport;

/// Forward speed and tail-beat frequency against the swim-MC parameter.
pub fn speed_plot(r: &CalibrationReport, path: &Path) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (640, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let vmax = r.swim.iter().map(|s| s.speed_bl_per_s).fold(0.1, f64::max) * 1.15;
    let mut chart = ChartBuilder::on(&root)
        .caption("swim-MC: forward speed vs parameter", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(0.0..1.05, 0.0..vmax)
        .map_err(|e| anyhow!("{e}"))?;
    chart
        .configure_mesh()
        .x_desc("swim-MC speed parameter")
        .y_desc("speed (body lengths / s)")
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    let pts: Vec<(f64, f64)> = r.swim.iter().map(|s| (s.param, s.speed_bl_per_s)).collect();
    chart.draw_series(LineSeries::new(pts.clone(), &BLUE)).map_err(|e| anyhow!("{e}"))?;
    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, BLUE.filled()))).map_err(|e| anyhow!("{e}"))?;
    root.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// Top view of the centre of mass during each turn, all starting at the origin heading +x.
pub fn turn_plot(r: &CalibrationReport, path: &Path) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (640, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let paths: Vec<(String, Vec<(f64, f64)>)> = r
        .turns
        .iter()
        .map(|t| {
            let (x0, y0) = t.path.first().copied().unwrap_or((0.0, 0.0));
            (
                format!("{} {}°", t.side, t.requested_deg),
                t.path.iter().map(|(x, y)| (x - x0, y - y0)).collect(),
            )
        })
        .collect();
    let ext = paths.iter().flat_map(|(_, p)| p.iter().map(|(x, y)| x.abs().max(y.abs()))).fold(1.0, f64::max)
        * 1.05;
    let mut chart = ChartBuilder::on(&root)
        .caption("turn-MC: top view of the turns (from cruise)", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(-ext..ext, -ext..ext)
        .map_err(|e| anyhow!("{e}"))?;
    chart
        .configure_mesh()
        .x_desc("x (body lengths)")
        .y_desc("y (body lengths)")
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    for (i, (label, p)) in paths.into_iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(p, color))
            .map_err(|e| anyhow!("{e}"))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    root.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}
