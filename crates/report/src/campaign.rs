//! A verdict campaign's files (`quadcog campaign`, docs/scale-out.md):
//! `campaign.csv`, one row a case in fixed columns, and `campaign.md`,
//! the false-alarm and miss rates with their 95 % Clopper-Pearson bounds,
//! INCONCLUSIVE apart, the slimmest margins, and every case that did not
//! come out as expected. Both are functions of the records alone (no
//! times), so a merged campaign's files are the unsharded one's bytes.

use quadcog_harness::ModelKind;
use quadcog_harness::verdict::Outcome;
use quadcog_mutants::campaign::{Case, EventKind, Found, Judged, Record, clopper_pearson};

/// The confidence of the bounds.
pub const CONFIDENCE: f64 = 0.95;

/// The cases the margin tables list.
const MARGIN_ROWS: usize = 5;

/// The inputs that define a campaign, as its files state them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CampaignInputs {
    /// The seed.
    pub seed: u64,
    /// Cases drawn in the whole campaign.
    pub cases: u64,
    /// The slip's size.
    pub slip: f64,
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| x.to_string())
}

/// The CSV's header: fixed columns, the same for every case.
pub fn csv_header() -> String {
    let mut h: Vec<String> = ["id", "ts", "duration", "payload_mass", "payload_x", "payload_y", "payload_z"]
        .map(str::to_owned)
        .into();
    h.extend(["event", "event_at"].map(str::to_owned));
    for axis in quadcog_mutants::campaign::GAIN_AXES {
        h.extend(["kp", "ki", "kd"].map(|g| format!("{axis}_{g}")));
    }
    h.extend(["step_start", "step_amplitude"].map(str::to_owned));
    for axis in ["phi", "theta", "psi"] {
        h.extend(["start", "width", "amplitude"].map(|c| format!("{axis}_{c}")));
    }
    h.extend(["b", "d", "v_max", "max_tilt", "max_rate"].map(str::to_owned));
    h.extend(["motor_time_constant", "rotor_drag"].map(str::to_owned));
    h.extend(["x", "y", "z"].map(|c| format!("drag_area_{c}")));
    h.extend(["x", "y", "z"].map(|c| format!("centre_of_pressure_{c}")));
    h.extend(["x", "y", "z"].map(|c| format!("wind_{c}")));
    h.extend(["gust_start", "gust_width", "gust_x", "gust_y", "gust_z"].map(str::to_owned));
    h.extend(["slip_model", "slip_path", "slip_factor"].map(str::to_owned));
    for which in ["correct", "slipped"] {
        h.extend(
            ["verdict", "rule", "judged_until", "window", "worst_ratio"].map(|c| format!("{which}_{c}")),
        );
    }
    h.push("error".into());
    h.join(",")
}

fn case_cells(c: &Case) -> Vec<String> {
    let mut v = vec![c.id.to_string(), c.ts.to_string(), c.duration.to_string()];
    match c.payload {
        Some((m, p)) => v.extend([m, p[0], p[1], p[2]].map(|x| x.to_string())),
        None => v.extend([(); 4].map(|()| String::new())),
    }
    match c.event {
        Some((kind, at)) => {
            v.push(match kind {
                EventKind::Grasp => "grasp".into(),
                EventKind::Release => "release".into(),
            });
            v.push(at.to_string());
        }
        None => v.extend([(); 2].map(|()| String::new())),
    }
    v.extend(c.gains.iter().flatten().map(f64::to_string));
    v.extend([c.step.0, c.step.1].map(|x| x.to_string()));
    v.extend(c.doublets.iter().flat_map(|d| [d.start, d.width, d.amplitude]).map(|x| x.to_string()));
    v.extend([c.b, c.d, c.v_max, c.limits.0, c.limits.1].map(|x| x.to_string()));
    match &c.effects {
        Some(e) => {
            v.push(opt(e.tau));
            v.push(e.rotor_drag.to_string());
            v.extend(e.drag_area.iter().chain(&e.centre_of_pressure).chain(&e.wind).map(f64::to_string));
            let (start, width, g) = e.gust;
            v.extend([start, width, g[0], g[1], g[2]].map(|x| x.to_string()));
        }
        None => v.extend([(); 16].map(|()| String::new())),
    }
    v
}

fn judged_cells(j: &Judged) -> [String; 5] {
    [
        j.outcome.clone(),
        j.rule.clone(),
        j.judged_until_s.to_string(),
        j.window.clone(),
        j.worst_ratio(None).to_string(),
    ]
}

/// `campaign.csv`: the header and one row a case, in case order.
pub fn campaign_csv(records: &[Record]) -> String {
    let mut s = csv_header();
    s.push('\n');
    for r in records {
        let mut row = case_cells(&r.case);
        match &r.found {
            Found::Judged { slip, correct, slipped } => {
                row.extend([slip.model.name().to_owned(), slip.path.clone(), slip.factor.to_string()]);
                row.extend(judged_cells(correct));
                row.extend(judged_cells(slipped));
                row.push(String::new());
            }
            Found::Invalid(e) | Found::Crashed(e) => {
                row.extend([(); 13].map(|()| String::new()));
                let what = if matches!(r.found, Found::Invalid(_)) { "invalid" } else { "crashed" };
                // The message in quotes, its own quotes doubled (RFC 4180).
                row.push(format!("\"{what}: {}\"", e.replace('"', "\"\"")));
            }
        }
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// Counts of one verdict over the cases judged.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// PASS.
    pub pass: u64,
    /// FAIL.
    pub fail: u64,
    /// INCONCLUSIVE.
    pub inconclusive: u64,
}

impl Counts {
    fn add(&mut self, j: &Judged) {
        if j.is(Outcome::Pass) {
            self.pass += 1;
        } else if j.is(Outcome::Fail) {
            self.fail += 1;
        } else {
            self.inconclusive += 1;
        }
    }
    /// PASS and FAIL: the cases a rate counts.
    pub fn decided(&self) -> u64 {
        self.pass + self.fail
    }
}

/// The counts of the correct verdicts and of the slipped ones, over every
/// judged case (`model`: only the cases slipped in it).
pub fn counts(records: &[Record], model: Option<ModelKind>) -> (Counts, Counts) {
    let (mut correct, mut slipped) = (Counts::default(), Counts::default());
    for r in records {
        if let Found::Judged { slip, correct: c, slipped: s } = &r.found
            && model.is_none_or(|m| slip.model == m)
        {
            correct.add(c);
            slipped.add(s);
        }
    }
    (correct, slipped)
}

fn rate(k: u64, n: u64) -> String {
    if n == 0 {
        return "no decided case".into();
    }
    let (lo, hi) = clopper_pearson(k, n, CONFIDENCE);
    format!("{k} / {n} = {:.4} (95 % CI {lo:.4} to {hi:.4})", k as f64 / n as f64)
}

/// `campaign.md`: the rates with their bounds, INCONCLUSIVE apart; the
/// rates by the slipped model; the slimmest margins; the cases that did not
/// PASS (correct) or FAIL (slipped). `part` names a shard's own cases.
pub fn campaign_markdown(inputs: &CampaignInputs, records: &[Record], part: Option<&str>) -> String {
    let CampaignInputs { seed, cases, slip } = *inputs;
    let whose = part.map_or(String::new(), |p| format!(" (shard {p}: its {} cases)", records.len()));
    let mut s = format!(
        "# Verdict campaign: seed {seed}, {cases} cases, slip {slip:e}{whose}\n\n\
         Each case is drawn alone from `(seed, id)` (docs/scale-out.md), judged with the models as they are \
         (a FAIL is a false alarm) and with a relative slip of {slip:e} in one drawn number and model the case \
         can show (a PASS is a miss). INCONCLUSIVE is counted apart from both; the rates are over the cases \
         that PASSed or FAILed, with exact (Clopper-Pearson) {:.0} % bounds.\n\n",
        CONFIDENCE * 100.0
    );
    let invalid: Vec<&Record> =
        records.iter().filter(|r| matches!(r.found, Found::Invalid(_) | Found::Crashed(_))).collect();
    let (correct, slipped) = counts(records, None);
    s += "| | cases | PASS | FAIL | INCONCLUSIVE | rate |\n|---|---:|---:|---:|---:|---|\n";
    // A row of counts and the rate of `wrong` (FAILs or PASSes) among them.
    let row = |label: &str, c: &Counts, wrong: u64| {
        format!(
            "| {label} | {} | {} | {} | {} | {} |\n",
            c.decided() + c.inconclusive,
            c.pass,
            c.fail,
            c.inconclusive,
            rate(wrong, c.decided())
        )
    };
    s += &row("correct models: false alarms", &correct, correct.fail);
    s += &row("one slip: misses", &slipped, slipped.pass);
    s.push('\n');
    if !invalid.is_empty() {
        s += &format!(
            "{} drawn cases made no valid scenario or crashed quadcog (listed below).\n\n",
            invalid.len()
        );
    }
    s += "By the slipped model:\n\n| slip in | cases | caught | missed | INCONCLUSIVE | miss rate |\n|---|---:|---:|---:|---:|---|\n";
    for m in ModelKind::all() {
        let (_, sl) = counts(records, Some(m));
        s += &format!(
            "| {m} | {} | {} | {} | {} | {} |\n",
            sl.decided() + sl.inconclusive,
            sl.fail,
            sl.pass,
            sl.inconclusive,
            rate(sl.pass, sl.decided())
        );
    }
    let judged: Vec<(&Record, &Judged, &Judged, String)> = records
        .iter()
        .filter_map(|r| match &r.found {
            Found::Judged { slip, correct, slipped } => {
                Some((r, &**correct, &**slipped, slip.slip().to_string()))
            }
            Found::Invalid(_) | Found::Crashed(_) => None,
        })
        .collect();
    // Margins: the correct verdicts nearest a false alarm (largest
    // |R - y| / band), the slipped ones nearest a miss (smallest).
    let mut near_alarm: Vec<_> = judged.iter().filter(|j| j.1.is(Outcome::Pass)).collect();
    near_alarm.sort_by(|a, b| {
        b.1.worst_ratio(None).total_cmp(&a.1.worst_ratio(None)).then(a.0.case.id.cmp(&b.0.case.id))
    });
    let mut near_miss: Vec<_> = judged.iter().filter(|j| j.2.is(Outcome::Fail)).collect();
    near_miss.sort_by(|a, b| {
        a.2.worst_ratio(None).total_cmp(&b.2.worst_ratio(None)).then(a.0.case.id.cmp(&b.0.case.id))
    });
    s += "\nThe slimmest margins: the worst `|R - y| / band` of any engine model's 16 columns, at the time \
          of each column's largest `|R - y|`, or for a column that FAILs where it is farthest outside its band \
          (a PASS is at or under 1 everywhere; a FAIL by the band is over 1), and the rule that \
          decided:\n\n| | case | worst ratio | rule | slip |\n|---|---:|---:|---|---|\n";
    for j in near_alarm.iter().take(MARGIN_ROWS) {
        s += &format!(
            "| correct, nearest a false alarm | {} | {:.3} | {} | |\n",
            j.0.case.id,
            j.1.worst_ratio(None),
            j.1.rule
        );
    }
    for j in near_miss.iter().take(MARGIN_ROWS) {
        s += &format!(
            "| slipped, nearest a miss | {} | {:.3} | {} | `{}` |\n",
            j.0.case.id,
            j.2.worst_ratio(None),
            j.2.rule,
            j.3
        );
    }
    let unexpected: Vec<_> =
        judged.iter().filter(|j| !j.1.is(Outcome::Pass) || !j.2.is(Outcome::Fail)).collect();
    s += &format!(
        "\n## Cases that did not come out as expected: {} of {}\n\n",
        unexpected.len() + invalid.len(),
        records.len()
    );
    if unexpected.is_empty() && invalid.is_empty() {
        s += "None: every correct verdict PASSed and every slipped one FAILed.\n";
        return s;
    }
    s += "Each reproduces alone: `quadcog campaign --seed SEED --case ID --emit case.toml` writes it as a \
          scenario, then `quadcog compare case.toml [--slip SLIP]`.\n\n\
          | case | correct | slipped | slip | judged until (s) | window |\n|---:|---|---|---|---:|---|\n";
    for j in unexpected {
        let label = |v: &Judged| format!("{} ({})", v.outcome, v.rule);
        let shown = if j.1.is(Outcome::Pass) { j.2 } else { j.1 };
        s += &format!(
            "| {} | {} | {} | `{}` | {} | {} |\n",
            j.0.case.id,
            label(j.1),
            label(j.2),
            j.3,
            shown.judged_until_s,
            shown.window
        );
    }
    for r in invalid {
        match &r.found {
            Found::Invalid(e) => s += &format!("| {} | invalid | | | | {e} |\n", r.case.id),
            Found::Crashed(e) => s += &format!("| {} | crashed | | | | {e} |\n", r.case.id),
            Found::Judged { .. } => {}
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadcog_mutants::campaign::draw;

    /// A case that is no scenario, or crashed quadcog, is a row with every
    /// column (the drawn numbers, empty verdicts, the message quoted) and a
    /// line of the unexpected cases; neither counts in a rate.
    #[test]
    fn invalid_and_crashed_cases_keep_the_columns_and_are_listed() {
        let records = [
            Record { case: draw(1, 0), found: Found::Invalid("payload.mass: \"x\"".into()) },
            Record { case: draw(1, 1), found: Found::Crashed("index out of bounds".into()) },
        ];
        let csv = campaign_csv(&records);
        let columns = csv_header().split(',').count();
        for line in csv.lines().skip(1) {
            // The message has no comma here: a plain split counts columns.
            assert_eq!(line.split(',').count(), columns, "{line}");
        }
        assert!(
            csv.contains("\"invalid: payload.mass: \"\"x\"\"\"")
                && csv.contains("\"crashed: index out of bounds\"")
        );
        let md = campaign_markdown(&CampaignInputs { seed: 1, cases: 2, slip: 1e-4 }, &records, None);
        assert!(md.contains("| 1 | crashed |") && md.contains("| 0 | invalid |"), "{md}");
        assert!(md.contains("no decided case"), "{md}");
    }
}
