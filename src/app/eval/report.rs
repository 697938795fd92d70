//! What `vkao eval` reports: per case and term the metrics against the reference, and per set
//! (tuning, held out) the mean and the worst case, as a table and as JSON.

use serde::Serialize;

use crate::gpu::DeviceInfo;
use crate::params::AoOverrides;
use crate::reference::Metrics;

#[derive(Debug, Clone, Serialize)]
pub struct EvalSettingsJson {
    pub width: u32,
    pub height: u32,
    pub rays: u32,
    pub erode: u32,
    /// The AO options given for every case (unset ones take each scene's defaults).
    pub overrides: AoOverrides,
}

#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    pub name: String,
    /// The `--scene` it was loaded as.
    pub source: String,
    pub held_out: bool,
    pub triangles: usize,
    pub spheres: usize,
    pub r_far: f32,
    /// Search-disc radius at the nearest covered pixel, in pixels.
    pub max_disc_radius_px: f32,
    /// Local term (`ao_local`) against the reference capped at r_far.
    pub local: Metrics,
    /// Combined AO (`ao`) against the uncapped reference.
    pub combined: Metrics,
    pub seconds: f64,
}

/// Mean and worst case of one term over one set of cases.
#[derive(Debug, Clone, Serialize)]
pub struct SetSummary {
    pub cases: usize,
    pub mean_mae: f64,
    pub worst_mae: f64,
    pub worst_mae_case: String,
    pub mean_ssim: f64,
    pub worst_ssim: f64,
    pub worst_ssim_case: String,
    pub mean_bias: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct TermSummary {
    pub tuning: Option<SetSummary>,
    pub held_out: Option<SetSummary>,
    pub all: Option<SetSummary>,
}

#[derive(Debug, Clone, Serialize)]
pub struct EvalReport {
    pub device: DeviceInfo,
    pub settings: EvalSettingsJson,
    pub cases: Vec<CaseResult>,
    pub local: TermSummary,
    pub combined: TermSummary,
}

fn summarise<'a>(cases: impl Iterator<Item = (&'a str, &'a Metrics)>) -> Option<SetSummary> {
    let cases: Vec<(&str, &Metrics)> = cases.collect();
    if cases.is_empty() {
        return None;
    }
    let n = cases.len() as f64;
    let worst_mae = cases.iter().max_by(|a, b| a.1.mae.total_cmp(&b.1.mae)).expect("non-empty");
    let worst_ssim = cases.iter().min_by(|a, b| a.1.ssim.total_cmp(&b.1.ssim)).expect("non-empty");
    Some(SetSummary {
        cases: cases.len(),
        mean_mae: cases.iter().map(|c| c.1.mae).sum::<f64>() / n,
        worst_mae: worst_mae.1.mae,
        worst_mae_case: worst_mae.0.to_string(),
        mean_ssim: cases.iter().map(|c| c.1.ssim).sum::<f64>() / n,
        worst_ssim: worst_ssim.1.ssim,
        worst_ssim_case: worst_ssim.0.to_string(),
        mean_bias: cases.iter().map(|c| c.1.mean_signed).sum::<f64>() / n,
    })
}

fn term_summary(cases: &[CaseResult], term: impl Fn(&CaseResult) -> &Metrics) -> TermSummary {
    let set = |held_out: Option<bool>| {
        summarise(
            cases
                .iter()
                .filter(|c| held_out.map_or(true, |h| c.held_out == h))
                .map(|c| (c.name.as_str(), term(c))),
        )
    };
    TermSummary { tuning: set(Some(false)), held_out: set(Some(true)), all: set(None) }
}

impl EvalReport {
    pub fn new(device: DeviceInfo, settings: EvalSettingsJson, cases: Vec<CaseResult>) -> Self {
        let local = term_summary(&cases, |c| &c.local);
        let combined = term_summary(&cases, |c| &c.combined);
        EvalReport { device, settings, cases, local, combined }
    }

    /// The table `vkao eval` prints.
    pub fn table(&self) -> String {
        let s = &self.settings;
        let mut out = format!(
            "device: {}; {}x{}, reference {} rays, masks eroded by {} px\n",
            self.device.name, s.width, s.height, s.rays, s.erode
        );
        out += &format!(
            "{:<16} {:<8} {:>8} {:>7} | {:>7} {:>7} {:>7} {:>8} | {:>7} {:>7} {:>7} {:>8}\n",
            "case",
            "set",
            "r_far",
            "disc px",
            "L MAE",
            "L RMSE",
            "L SSIM",
            "L bias",
            "C MAE",
            "C RMSE",
            "C SSIM",
            "C bias"
        );
        for c in &self.cases {
            out += &format!(
                "{:<16} {:<8} {:>8.4} {:>7.0} | {:>7.4} {:>7.4} {:>7.4} {:>+8.4} | {:>7.4} {:>7.4} {:>7.4} {:>+8.4}\n",
                c.name,
                if c.held_out { "held out" } else { "tuning" },
                c.r_far,
                c.max_disc_radius_px,
                c.local.mae,
                c.local.rmse,
                c.local.ssim,
                c.local.mean_signed,
                c.combined.mae,
                c.combined.rmse,
                c.combined.ssim,
                c.combined.mean_signed
            );
        }
        for (term, summary) in [("local", &self.local), ("combined", &self.combined)] {
            for (set, s) in
                [("tuning", &summary.tuning), ("held out", &summary.held_out), ("all", &summary.all)]
            {
                if let Some(s) = s {
                    out += &format!(
                        "{term:<8} {set:<8} ({:>2} cases): mean MAE {:.4}, worst {:.4} ({}); mean SSIM {:.4}, worst {:.4} ({}); mean bias {:+.4}\n",
                        s.cases, s.mean_mae, s.worst_mae, s.worst_mae_case, s.mean_ssim, s.worst_ssim, s.worst_ssim_case, s.mean_bias
                    );
                }
            }
        }
        out
    }
}

/// One table comparing several runs of the suite (one per local method, say) case by case:
/// for each run its local and combined MAE / SSIM, then each run's summary over all cases.
pub fn comparison_table(runs: &[(String, EvalReport)]) -> String {
    let Some((_, first)) = runs.first() else { return String::new() };
    let mut out = format!("device: {}; local (L) and combined (C) MAE / SSIM per run\n", first.device.name);
    out += &format!("{:<16} {:<8}", "case", "set");
    for (label, _) in runs {
        out += &format!(" | {:^31}", label);
    }
    out += "\n";
    for (i, case) in first.cases.iter().enumerate() {
        out += &format!("{:<16} {:<8}", case.name, if case.held_out { "held out" } else { "tuning" });
        for (_, report) in runs {
            let c = &report.cases[i];
            out += &format!(
                " | L {:.4} {:.3}  C {:.4} {:.3}",
                c.local.mae, c.local.ssim, c.combined.mae, c.combined.ssim
            );
        }
        out += "\n";
    }
    for (set, pick) in [
        ("tuning", (|t: &TermSummary| t.tuning.clone()) as fn(&TermSummary) -> Option<SetSummary>),
        ("held out", |t: &TermSummary| t.held_out.clone()),
        ("all", |t: &TermSummary| t.all.clone()),
    ] {
        out += &format!("{:<16} {:<8}", "mean", set);
        for (_, report) in runs {
            match (pick(&report.local), pick(&report.combined)) {
                (Some(l), Some(c)) => {
                    out += &format!(
                        " | L {:.4} {:.3}  C {:.4} {:.3}",
                        l.mean_mae, l.mean_ssim, c.mean_mae, c.mean_ssim
                    )
                }
                _ => out += &format!(" | {:^31}", "-"),
            }
        }
        out += "\n";
    }
    out
}
