//! Line plots as PNG files (plotters' bitmap backend) for the Chapter 4 figures (Figs.
//! 4.5–4.7) and the bench report: one chart per file, several time series, optional
//! horizontal reference lines (thresholds such as `q₃ = π/2` or `d₁₃ = 0.3 m`).
//!
//! Text is drawn with DejaVu Sans compiled into the crate (`fonts/`, Bitstream Vera
//! licence), registered once with plotters as the `sans-serif` family, so no system font is
//! needed.

use std::path::Path;
use std::sync::OnceLock;

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use grasp_pipeline::PipelineError;

/// DejaVu Sans (see `crates/grasp-reports/fonts/README.md`).
const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The compiled-in DejaVu Sans for the pictures' text (`imageproc`); `None` only if the
/// embedded file were corrupt, in which case a picture goes without its text.
pub(crate) fn picture_font() -> Option<ab_glyph::FontRef<'static>> {
    ab_glyph::FontRef::try_from_slice(FONT).ok()
}

/// Most points drawn per series (longer series are decimated evenly; the last point is kept).
const MAX_POINTS: usize = 2000;

/// How a series' line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineDash {
    /// A continuous line.
    #[default]
    Solid,
    /// 10-pixel dashes with 6-pixel gaps: a series drawn over another it may equal stays
    /// visible (say so in its label).
    Dashed,
}

/// One series of a [`LinePlot`]: `(x, y)` points in the plot's units, a legend label, a
/// colour as 8-bit RGB and the line's dash.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSeries {
    /// Legend label.
    pub label: String,
    /// The points, in increasing `x`.
    pub points: Vec<(f64, f64)>,
    /// Colour (8-bit RGB).
    pub rgb: (u8, u8, u8),
    /// Solid or dashed.
    pub dash: LineDash,
}

/// A line chart: title, axis labels, series and horizontal reference lines `(y, label)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinePlot {
    /// Caption above the chart.
    pub title: String,
    /// Label of the horizontal axis (with units).
    pub x_label: String,
    /// Label of the vertical axis (with units).
    pub y_label: String,
    /// The series.
    pub series: Vec<PlotSeries>,
    /// Horizontal reference lines `(y, legend label)`, drawn in purple.
    pub reference_lines: Vec<(f64, String)>,
}

/// Colours of the plots: the run with the secondary tasks, the run without, a third series.
pub(crate) const BLUE_RGB: (u8, u8, u8) = (31, 119, 180);
/// See [`BLUE_RGB`].
pub(crate) const ORANGE_RGB: (u8, u8, u8) = (255, 127, 14);
/// See [`BLUE_RGB`].
pub(crate) const GREEN_RGB: (u8, u8, u8) = (44, 160, 44);
/// See [`BLUE_RGB`].
pub(crate) const RED_RGB: (u8, u8, u8) = (214, 39, 40);

fn register() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            register_font("sans-serif", FontStyle::Normal, FONT)
                .map_err(|_| "the bundled DejaVu Sans font is invalid".to_string())
        })
        .clone()
}

fn decimate(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    if points.len() <= MAX_POINTS {
        return points.to_vec();
    }
    let step = points.len().div_ceil(MAX_POINTS);
    let mut out: Vec<(f64, f64)> = points.iter().step_by(step).copied().collect();
    if let Some(&last) = points.last()
        && out.last() != Some(&last)
    {
        out.push(last);
    }
    out
}

fn io_error(path: &Path, message: String) -> PipelineError {
    PipelineError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(message),
    }
}

/// The fraction of the data's `y` span added above it so that a legend of `entries` lines
/// (about 20 px each at font size 15, plus its border) fits above every curve in a chart
/// `height` pixels tall.
fn legend_headroom(entries: usize, height: u32) -> f64 {
    if entries == 0 {
        return 0.0;
    }
    // The plotting area: the image minus caption, margins and the x labels.
    let area = (f64::from(height) - 100.0).max(100.0);
    let band = ((entries as f64 * 20.0 + 16.0) / area).min(0.6);
    band / (1.0 - band)
}

/// A `y` tick label readable at the chart's `span`: scientific notation for spans below
/// 1e-2 or above 1e5, else as many decimals as the span needs (so ticks 1e-7 apart never all
/// read "0.0").
fn tick_label(v: f64, span: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !(1e-2..=1e5).contains(&span) {
        return format!("{v:.1e}");
    }
    let decimals = (2.0 - span.log10().floor()).clamp(0.0, 4.0) as usize;
    format!("{v:.decimals$}")
}

impl LinePlot {
    /// The data range `(x_min, x_max, y_min, y_max)` over every finite point and reference
    /// line, padded by 5 % in `y` (and widened when flat); `None` when there is no finite point.
    pub fn range(&self) -> Option<(f64, f64, f64, f64)> {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in self.series.iter().flat_map(|s| s.points.iter()) {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        if !x0.is_finite() {
            return None;
        }
        for &(y, _) in &self.reference_lines {
            if y.is_finite() {
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        let pad = if y1 > y0 {
            0.05 * (y1 - y0)
        } else {
            0.5 * y0.abs().max(1e-12)
        };
        Some((x0, x1, y0 - pad, y1 + pad))
    }

    /// Draws the chart into a `width × height` PNG at `path`.
    ///
    /// # Errors
    /// [`PipelineError::Usage`] when no series has a finite point; [`PipelineError::Io`] when
    /// drawing or writing the file fails.
    pub fn write_png(&self, path: &Path, width: u32, height: u32) -> Result<(), PipelineError> {
        let (x0, x1, y0, y1) = self.range().ok_or_else(|| PipelineError::Usage {
            message: format!("plot '{}': no finite data to draw", self.title),
        })?;
        register().map_err(|m| io_error(path, m))?;
        let err = |e: &dyn std::fmt::Display| io_error(path, format!("plotting: {e}"));
        // A band above the data for the legend (upper right), so it covers no curve.
        let entries = self.series.len() + self.reference_lines.len();
        let y1 = y1 + legend_headroom(entries, height) * (y1 - y0);
        let span = y1 - y0;
        let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .y_label_formatter(&|v| tick_label(*v, span))
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| err(&e))?;
        for (y, label) in &self.reference_lines {
            let purple = RGBColor(148, 103, 189);
            chart
                .draw_series(LineSeries::new(
                    [(x0, *y), (x1, *y)],
                    purple.stroke_width(2),
                ))
                .map_err(|e| err(&e))?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], purple.stroke_width(2))
                });
        }
        for s in &self.series {
            let colour = RGBColor(s.rgb.0, s.rgb.1, s.rgb.2);
            let points: Vec<(f64, f64)> = decimate(&s.points)
                .into_iter()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            let style = colour.stroke_width(2);
            let drawn = match s.dash {
                LineDash::Solid => chart.draw_series(LineSeries::new(points, style)),
                LineDash::Dashed => chart.draw_series(DashedLineSeries::new(points, 10, 6, style)),
            };
            let legend = drawn.map_err(|e| err(&e))?.label(s.label.as_str());
            match s.dash {
                LineDash::Solid => {
                    legend.legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
                }
                LineDash::Dashed => {
                    legend.legend(move |(x, y)| {
                        DashedPathElement::new([(x, y), (x + 20, y)], 6, 3, style)
                    });
                }
            }
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_covers_points_and_reference_lines() {
        let plot = LinePlot {
            series: vec![PlotSeries {
                label: "a".into(),
                points: vec![(0.0, 1.0), (2.0, 3.0), (1.0, f64::NAN)],
                rgb: BLUE_RGB,
                dash: LineDash::Solid,
            }],
            reference_lines: vec![(5.0, "bound".into())],
            ..LinePlot::default()
        };
        let (x0, x1, y0, y1) = plot.range().unwrap();
        assert_eq!((x0, x1), (0.0, 2.0));
        assert!((y0 - (1.0 - 0.2)).abs() < 1e-12 && (y1 - (5.0 + 0.2)).abs() < 1e-12);
        assert!(LinePlot::default().range().is_none());
    }

    #[test]
    fn decimation_keeps_the_ends_and_bounds_the_count() {
        let pts: Vec<(f64, f64)> = (0..10_001).map(|i| (i as f64, 0.0)).collect();
        let d = decimate(&pts);
        assert!(d.len() <= MAX_POINTS + 1);
        assert_eq!(d.first(), Some(&(0.0, 0.0)));
        assert_eq!(d.last(), Some(&(10_000.0, 0.0)));
    }

    #[test]
    fn writes_a_png_with_text() {
        let dir = std::env::temp_dir().join(format!("plots-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.png");
        let plot = LinePlot {
            title: "sine".into(),
            x_label: "t (s)".into(),
            y_label: "y".into(),
            series: vec![PlotSeries {
                label: "sin".into(),
                points: (0..100)
                    .map(|i| (i as f64 * 0.1, (i as f64 * 0.1).sin()))
                    .collect(),
                rgb: RED_RGB,
                dash: LineDash::Dashed,
            }],
            reference_lines: vec![(0.5, "half".into())],
        };
        plot.write_png(&path, 400, 300).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (400, 300));
        // Some pixels carry the series' colour, most are the white background.
        let red = img.pixels().filter(|p| p.0 == [214, 39, 40]).count();
        let white = img.pixels().filter(|p| p.0 == [255, 255, 255]).count();
        assert!(red > 50, "{red} red pixels");
        assert!(white > 400 * 300 / 2);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
