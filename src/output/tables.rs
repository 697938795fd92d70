//! The text outputs people read or script against: the timing table of `vkao render`, the
//! table and CSV of `vkao bench`.

use crate::bench::report::BenchJson;
use crate::gpu::PassTiming;
use crate::pass_id::PassId;

/// The per-pass timing table printed by `vkao render`.
pub fn timing_table(device_name: &str, passes: &[PassTiming]) -> String {
    let mut table = format!(
        "device: {device_name}\n{:<12} {:>10} {:>14} {:>14}\n",
        "pass", "gpu ms", "fragments", "samples"
    );
    let count = |n: Option<u64>| n.map(|n| n.to_string()).unwrap_or_else(|| "n/a".into());
    for pass in passes {
        table += &format!(
            "{:<12} {:>10.3} {:>14} {:>14}\n",
            pass.name.name(),
            pass.gpu_ms,
            count(pass.fragment_invocations),
            count(pass.samples_passed)
        );
    }
    let total: f64 = passes.iter().map(|p| p.gpu_ms).sum();
    table += &format!("{:<12} {:>10.3}\n", "total", total);
    table
}

/// One CSV row per pass per run (`vkao bench --csv`): RFC 4180 (comma-separated, CRLF line
/// ends, fields quoted when they hold a comma, quote or line break, quotes doubled), with the
/// same lowercase names as the JSON.
pub fn bench_csv(report: &BenchJson) -> String {
    const HEADER: [&str; 19] = [
        "device",
        "scene",
        "sweep",
        "width",
        "height",
        "max_samples",
        "spheres",
        "distant",
        "coverage",
        "pass",
        "median_ms",
        "p5_ms",
        "p95_ms",
        "min_ms",
        "fragment_invocations",
        "bytes_read",
        "bytes_written",
        "gb_per_s",
        "samples_passed",
    ];
    let mut out = csv_row(HEADER.iter().map(|h| h.to_string()));
    for run in &report.runs {
        let c = &run.config;
        for p in &run.passes {
            out += &csv_row([
                report.device.name.clone(),
                c.scene.clone(),
                c.sweep.clone().unwrap_or_default(),
                c.width.to_string(),
                c.height.to_string(),
                c.max_samples.to_string(),
                c.spheres.to_string(),
                serde_name(&c.distant),
                format!("{:.4}", c.coverage),
                p.name.name().to_string(),
                format!("{:.4}", p.median_ms),
                format!("{:.4}", p.p5_ms),
                format!("{:.4}", p.p95_ms),
                format!("{:.4}", p.min_ms),
                p.fragment_invocations.map(|n| n.to_string()).unwrap_or_default(),
                p.bytes_read.to_string(),
                p.bytes_written.to_string(),
                format!("{:.3}", p.gb_per_s),
                p.samples_passed.map(|n| n.to_string()).unwrap_or_default(),
            ]);
        }
    }
    out
}

/// One RFC 4180 record, CRLF-terminated.
fn csv_row(fields: impl IntoIterator<Item = String>) -> String {
    let quoted: Vec<String> =
        fields
            .into_iter()
            .map(|f| {
                if f.contains([',', '"', '\r', '\n']) {
                    format!("\"{}\"", f.replace('"', "\"\""))
                } else {
                    f
                }
            })
            .collect();
    quoted.join(",") + "\r\n"
}

/// The lowercase name a mode has in the JSON outputs.
fn serde_name(value: &impl serde::Serialize) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(name)) => name,
        other => unreachable!("modes serialise to strings, got {other:?}"),
    }
}

/// The table `vkao bench` prints.
pub fn bench_table(report: &BenchJson) -> String {
    let mut out = format!(
        "device: {} ({}); buffer copy {:.1} GB/s\n",
        report.device.name, report.device.driver, report.probes.copy_gb_per_s
    );
    for run in &report.runs {
        let c = &run.config;
        out += &format!(
            "{} {}x{}, {} triangles, coverage {:.1}%, max_samples {}, {} spheres ({}), {} frames after {} warm-up\n",
            c.scene,
            c.width,
            c.height,
            c.triangles,
            c.coverage * 100.0,
            c.max_samples,
            c.spheres,
            serde_name(&c.distant),
            c.frames,
            c.warmup
        );
        if let Some(sweep) = &c.sweep {
            let interleaved = if c.interleaved { " (frames interleaved with the other runs')" } else { "" };
            out += &format!("sweep {sweep}{interleaved}\n");
        }
        out += &format!(
            "{:<13} {:>10} {:>10} {:>10} {:>10} {:>14} {:>14} {:>12} {:>10} {:>9}\n",
            "pass",
            "median ms",
            "p5 ms",
            "p95 ms",
            "min ms",
            "fragments",
            "samples",
            "ND taps",
            "MB moved",
            "GB/s"
        );
        for p in &run.passes {
            let fragments = p.fragment_invocations.map(|n| n.to_string()).unwrap_or_else(|| "n/a".into());
            let taps = p.taps.map(|n| n.to_string()).unwrap_or_default();
            let samples = p.samples_passed.map(|n| n.to_string()).unwrap_or_else(|| "n/a".into());
            out += &format!(
                "{:<13} {:>10.3} {:>10.3} {:>10.3} {:>10.3} {:>14} {:>14} {:>12} {:>10.1} {:>9.2}\n",
                p.name.name(),
                p.median_ms,
                p.p5_ms,
                p.p95_ms,
                p.min_ms,
                fragments,
                samples,
                taps,
                (p.bytes_read + p.bytes_written) as f64 / 1e6,
                p.gb_per_s
            );
        }
        let image_space = run.passes.iter().find(|p| p.name == PassId::ImageSpace);
        if let (Some(probe), Some(pass)) = (run.fetch_probe_ms, image_space) {
            out += &format!("image_space / fetch_probe = {:.2}\n", pass.median_ms / probe);
        }
        out += &format!(
            "{:<12} {:>10.3}   (cpu frame median {:.3} ms; targets {} bytes = {:.1} B/px)\n",
            "total",
            run.gpu_total_median_ms,
            run.cpu_frame_ms.median,
            run.memory_bytes,
            run.memory_bytes as f64 / (c.width as f64 * c.height as f64)
        );
    }
    out
}
