//! Sweep plots: per-pass median GPU time against the swept parameter, as a self-contained SVG
//! (no font or graphics libraries needed; any browser shows it).

use std::fmt::Write as _;

use crate::bench::report::BenchJson;
use crate::pass_id::PassId;

const WIDTH: f64 = 720.0;
const HEIGHT: f64 = 440.0;
const MARGIN_LEFT: f64 = 70.0;
const MARGIN_RIGHT: f64 = 150.0;
const MARGIN_TOP: f64 = 40.0;
const MARGIN_BOTTOM: f64 = 60.0;
const COLOURS: [&str; 8] =
    ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"];

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The plot of sweep `key` (runs labelled `key=value`), or `None` when no run belongs to it.
pub fn sweep_svg(report: &BenchJson, key: &str) -> Option<String> {
    let prefix = format!("{key}=");
    let runs: Vec<_> = report
        .runs
        .iter()
        .filter_map(|r| r.config.sweep.as_deref().and_then(|s| s.strip_prefix(&prefix)).map(|v| (v, r)))
        .collect();
    if runs.is_empty() {
        return None;
    }
    let mut passes: Vec<PassId> = Vec::new();
    for (_, run) in &runs {
        for p in &run.passes {
            if !passes.contains(&p.name) {
                passes.push(p.name);
            }
        }
    }
    let y_max =
        runs.iter().flat_map(|(_, r)| r.passes.iter().map(|p| p.median_ms)).fold(0.0, f64::max).max(1e-3)
            * 1.1;
    let plot_w = WIDTH - MARGIN_LEFT - MARGIN_RIGHT;
    let plot_h = HEIGHT - MARGIN_TOP - MARGIN_BOTTOM;
    let x_at = |i: usize| {
        MARGIN_LEFT + if runs.len() > 1 { plot_w * i as f64 / (runs.len() - 1) as f64 } else { plot_w / 2.0 }
    };
    let y_at = |ms: f64| MARGIN_TOP + plot_h * (1.0 - ms / y_max);

    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="22" font-size="14">{} — median GPU ms per pass vs {}</text>"#,
        MARGIN_LEFT,
        escape(&report.device.name),
        escape(key)
    );
    // Axes, y grid with labels, x labels.
    let _ = writeln!(
        svg,
        r#"<path d="M{MARGIN_LEFT},{MARGIN_TOP} V{} H{}" stroke="black" fill="none"/>"#,
        MARGIN_TOP + plot_h,
        MARGIN_LEFT + plot_w
    );
    for tick in 0..=5 {
        let ms = y_max * tick as f64 / 5.0;
        let y = y_at(ms);
        let _ = writeln!(svg, r##"<path d="M{MARGIN_LEFT},{y:.1} h{plot_w}" stroke="#ddd"/>"##);
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{:.1}" text-anchor="end">{ms:.1}</text>"#,
            MARGIN_LEFT - 6.0,
            y + 4.0
        );
    }
    for (i, (value, _)) in runs.iter().enumerate() {
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{}" text-anchor="middle">{}</text>"#,
            x_at(i),
            MARGIN_TOP + plot_h + 18.0,
            escape(value)
        );
    }
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        MARGIN_LEFT + plot_w / 2.0,
        HEIGHT - 16.0,
        escape(key)
    );
    // One polyline and legend entry per pass.
    for (k, pass) in passes.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let points: Vec<String> = runs
            .iter()
            .enumerate()
            .filter_map(|(i, (_, r))| {
                r.passes
                    .iter()
                    .find(|p| p.name == *pass)
                    .map(|p| format!("{:.1},{:.1}", x_at(i), y_at(p.median_ms)))
            })
            .collect();
        let _ = writeln!(
            svg,
            r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2"/>"#,
            points.join(" ")
        );
        let legend_y = MARGIN_TOP + 16.0 * k as f64;
        let legend_x = WIDTH - MARGIN_RIGHT + 14.0;
        let _ = writeln!(
            svg,
            r#"<rect x="{legend_x}" y="{}" width="12" height="3" fill="{colour}"/>"#,
            legend_y - 4.0
        );
        let _ =
            writeln!(svg, r#"<text x="{}" y="{legend_y}">{}</text>"#, legend_x + 18.0, escape(pass.name()));
    }
    svg.push_str("</svg>\n");
    Some(svg)
}
