//! Report tables laid out like the paper's Table I: one row per method, S.R. (%) with HO.D.
//! (cm) in parentheses for Easy / Hard / Average, plus a per-object CSV.

use crate::report::{GroupResult, Report};

fn pct(x: f64) -> String {
    format!("{:.2}", 100.0 * x)
}

fn cell(g: &GroupResult) -> String {
    let hod = g
        .hod_cm
        .map(|h| format!("{h:.2}"))
        .unwrap_or_else(|| "-".into());
    format!("{} ({hod})", pct(g.sr))
}

fn ci_cell(g: &GroupResult) -> String {
    let sr = format!("[{}, {}]", pct(g.sr_ci[0]), pct(g.sr_ci[1]));
    let hod = g
        .hod_ci
        .map(|c| format!("[{:.2}, {:.2}]", c[0], c[1]))
        .unwrap_or_else(|| "-".into());
    format!("{sr} ({hod})")
}

/// Markdown table of one or more reports (one row each), Table I layout: the column group
/// is the report's point cloud; a row of 95 % intervals follows each row.
pub fn table1_markdown(reports: &[&Report]) -> String {
    let mut s = String::new();
    s += "S.R. (%) and, in parentheses, HO.D. (cm) of held-out objects (this project's MuJoCo simulation, not the paper's Isaac Sim).\n\n";
    s += "| Method | Point cloud | Easy | Hard | Average | trials/object |\n|---|---|---|---|---|---|\n";
    for r in reports {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            r.controller,
            r.point_cloud,
            cell(&r.easy),
            cell(&r.hard),
            cell(&r.average),
            r.trials_per_object
        );
        s += &format!(
            "| 95 % interval | | {} | {} | {} | |\n",
            ci_cell(&r.easy),
            ci_cell(&r.hard),
            ci_cell(&r.average)
        );
    }
    let objs = |f: fn(&Report) -> usize| reports.first().map(|r| f(r)).unwrap_or(0);
    s += &format!(
        "\nEasy: {} objects, Hard: {} objects; S.R. intervals are Wilson over pooled trials, HO.D. intervals bootstrap over objects; HO.D. over successful trials, '-' where none succeeded.\n",
        objs(|r| r.easy.objects),
        objs(|r| r.hard.objects)
    );
    s += &height_markdown(reports);
    s
}

/// The S.R. of each report per object-height bin (`Report::by_height`), as a Markdown table
/// after a blank line; empty when no report has height bins.
pub fn height_markdown(reports: &[&Report]) -> String {
    let Some(first) = reports.iter().find(|r| !r.by_height.is_empty()) else {
        return String::new();
    };
    let label = |b: &crate::report::HeightBin| match b.hi_cm {
        Some(hi) => format!("{}–{} cm", b.lo_cm, hi),
        None => format!("≥ {} cm", b.lo_cm),
    };
    let mut s = String::from(
        "\nS.R. (%) by resting object height (objects per bin in the header):\n\n| Method | Point cloud |",
    );
    for b in &first.by_height {
        s += &format!(" {} ({}) |", label(b), b.objects);
    }
    s += "\n|---|---|";
    s += &"---|".repeat(first.by_height.len());
    s += "\n";
    for r in reports.iter().filter(|r| !r.by_height.is_empty()) {
        s += &format!("| {} | {} |", r.controller, r.point_cloud);
        for b in &r.by_height {
            s += &format!(" {:.2} ({}/{}) |", 100.0 * b.sr, b.successes, b.trials);
        }
        s += "\n";
    }
    s
}

/// CSV of the Table I row(s): method, pc, then per group S.R. (0–1), its Wilson bounds,
/// HO.D. (cm) and its bootstrap bounds (empty when undefined).
pub fn table1_csv(reports: &[&Report]) -> String {
    let o = |v: Option<f64>| v.map(|x| format!("{x}")).unwrap_or_default();
    let mut s = String::from("method,pc,trials_per_object");
    for g in ["easy", "hard", "avg"] {
        s += &format!(",{g}_sr,{g}_sr_lo,{g}_sr_hi,{g}_hod_cm,{g}_hod_lo,{g}_hod_hi");
    }
    s += "\n";
    for r in reports {
        s += &format!("{},{},{}", r.controller, r.point_cloud, r.trials_per_object);
        for g in [&r.easy, &r.hard, &r.average] {
            s += &format!(
                ",{},{},{},{},{},{}",
                g.sr,
                g.sr_ci[0],
                g.sr_ci[1],
                o(g.hod_cm),
                o(g.hod_ci.map(|c| c[0])),
                o(g.hod_ci.map(|c| c[1]))
            );
        }
        s += "\n";
    }
    s
}

/// Per-object CSV: id, difficulty, resting height (cm), trials, successes, S.R., Wilson
/// bounds, HO.D., reasons.
pub fn per_object_csv(r: &Report) -> String {
    let o = |v: Option<f64>| v.map(|x| format!("{x}")).unwrap_or_default();
    let mut s = String::from(
        "id,difficulty,height_cm,trials,successes,sr,sr_lo,sr_hi,hod_cm,hod_contact_cm,reasons\n",
    );
    for p in &r.per_object {
        let reasons: Vec<String> = p.reasons.iter().map(|(k, v)| format!("{k}:{v}")).collect();
        s += &format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            p.id,
            match p.difficulty {
                fastgrasp_core::Difficulty::Easy => "easy",
                fastgrasp_core::Difficulty::Hard => "hard",
            },
            o(p.height_m.map(|h| h * 100.0)),
            p.trials,
            p.successes,
            p.sr,
            p.sr_ci[0],
            p.sr_ci[1],
            o(p.hod_cm),
            o(p.hod_contact_cm),
            reasons.join(";")
        );
    }
    s
}
