//! A verdict campaign's files (`quadcog campaign`, docs/scale-out.md):
//! `campaign.csv`, one row a case in fixed columns, and `campaign.md`,
//! the false-alarm and miss rates with their 95 % Clopper-Pearson bounds,
//! INCONCLUSIVE apart, the slimmest margins, and every case that did not
//! come out as expected. Both are functions of the records alone (no
//! times), so a merged campaign's files are the unsharded one's bytes.
//!
//! Each model is counted by its own outcome: a false alarm is a correct
//! engine model's FAIL, a miss the slipped model's own PASS
//! ([`Judged::own_outcome`]: for a slip of the reference, the verdict's),
//! whatever the other models do; INCONCLUSIVE is counted per model too.
//! The models are the campaign's ([`CampaignInputs::models`]): an outside
//! engine has its columns like a built-in one, and the cases it could not
//! fly are listed with why.

use quadcog_mutants::campaign::{
    CONFIDENCE, Case, Counts, Envelope, EventKind, Found, Judged, Rate, Record, correct_counts,
    slipped_counts, slipped_ratio,
};
use std::path::{Path, PathBuf};

use quadcog_output::{OutputError, write_file};
use quadcog_registry::{ModelKind, Registry};
use quadcog_verdict::Outcome;

/// The cases the margin tables list.
const MARGIN_ROWS: usize = 5;

/// The inputs that define a campaign, as its files state them.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignInputs {
    /// The seed.
    pub seed: u64,
    /// Cases drawn in the whole campaign.
    pub cases: u64,
    /// The slip's size.
    pub slip: f64,
    /// The models flown, the reference first.
    pub models: Vec<ModelKind>,
    /// The engine models among them: each has its column.
    pub engines: Vec<ModelKind>,
}

impl CampaignInputs {
    /// A campaign of `cases` cases of `seed` with a slip of `slip`, flying
    /// the models `registry` flies.
    pub fn new(seed: u64, cases: u64, slip: f64, registry: &Registry) -> Self {
        Self { seed, cases, slip, models: registry.all(), engines: registry.engines() }
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| x.to_string())
}

/// The CSV's header: fixed columns, the same for every case, and a column
/// of each engine model in `engines`.
pub fn csv_header(engines: &[ModelKind]) -> String {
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
    h.extend(engines.iter().map(|m| format!("correct_{m}_verdict")));
    h.push("slipped_own_verdict".into());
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

/// A model's cell when a case was judged without it (it cannot fly it).
pub const LEFT_OUT: &str = "left-out";

/// `campaign.csv`: the header and one row a case, in case order, a
/// column of each engine model in `engines`.
pub fn campaign_csv(records: &[Record], engines: &[ModelKind]) -> String {
    let mut s = csv_header(engines);
    s.push('\n');
    for r in records {
        let mut row = case_cells(&r.case);
        match &r.found {
            Found::Judged { slip, correct, slipped, left_out } => {
                row.extend([slip.model.name().to_owned(), slip.path.clone(), slip.factor.to_string()]);
                row.extend(judged_cells(correct));
                row.extend(judged_cells(slipped));
                row.extend(engines.iter().map(|&m| match correct.own(m) {
                    Some(j) => j.outcome.clone(),
                    None if left_out.iter().any(|l| l.model == m) => LEFT_OUT.to_owned(),
                    None => String::new(),
                }));
                row.push(slipped.own_outcome(slip.model).to_owned());
                row.push(String::new());
            }
            Found::Invalid(e) | Found::Refused(e) | Found::EngineFailed(e) | Found::Crashed(e) => {
                let empty = 14 + engines.len();
                row.extend(std::iter::repeat_n(String::new(), empty));
                let what = unjudged_label(&r.found);
                // The message in quotes, its own quotes doubled (RFC 4180).
                row.push(format!("\"{what}: {}\"", e.replace('"', "\"\"")));
            }
        }
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// `invalid`, `refused`, `engine-failed` or `crashed`: why a case was not
/// judged.
fn unjudged_label(found: &Found) -> &'static str {
    match found {
        Found::Invalid(_) => "invalid",
        Found::Refused(_) => "refused",
        Found::EngineFailed(_) => "engine-failed",
        Found::Crashed(_) | Found::Judged { .. } => "crashed",
    }
}

/// A rate and its bounds, in words.
fn rate(k: u64, n: u64) -> String {
    match Rate::of(k, n) {
        None => "no decided case".into(),
        Some(r) => format!("{k} / {n} = {:.4} (95 % CI {:.4} to {:.4})", r.value(), r.lo, r.hi),
    }
}

/// `campaign.md`: the rates with their bounds, INCONCLUSIVE apart; the
/// rates by the slipped model; the slimmest margins; the cases that did not
/// PASS (correct) or FAIL (slipped). `part` names the part of a campaign
/// the records are (`shard K/N`, or some cases alone).
pub fn campaign_markdown(inputs: &CampaignInputs, records: &[Record], part: Option<&str>) -> String {
    let CampaignInputs { seed, cases, slip, .. } = *inputs;
    let whose = part.map_or(String::new(), |p| format!(" ({p}: its {} cases)", records.len()));
    // The paper's envelope is the default, and its title says none.
    let envelope = records
        .first()
        .map(|r| r.case.envelope)
        .filter(|e| *e != Envelope::Paper)
        .map_or(String::new(), |e| format!(", envelope {}", e.name()));
    let mut s = format!(
        "# Verdict campaign: seed {seed}, {cases} cases, slip {slip:e}{envelope}{whose}\n\n\
         Each case is drawn alone from `(seed, id)` (docs/scale-out.md), judged with the models as they are \
         (a correct engine model's FAIL is a false alarm) and with a relative slip of {slip:e} in one drawn \
         number and model the case can show (the slipped model's own PASS is a miss, whatever the other \
         models do). Each model is counted by its own outcome; INCONCLUSIVE apart; the rates are over the \
         verdicts that PASSed or FAILed, with exact (Clopper-Pearson) {:.0} % bounds.\n\n",
        CONFIDENCE * 100.0
    );
    let invalid: Vec<&Record> = records.iter().filter(|r| !matches!(r.found, Found::Judged { .. })).collect();
    s += &rates(inputs, records, invalid.len());
    s += &left_out(inputs, records);
    s += &by_slipped_model(inputs, records);
    let judged: Vec<JudgedRow> = records
        .iter()
        .filter_map(|r| match &r.found {
            Found::Judged { slip, correct, slipped, .. } => {
                Some((r, &**correct, &**slipped, slip.model, slip.slip().to_string()))
            }
            Found::Invalid(_) | Found::Refused(_) | Found::EngineFailed(_) | Found::Crashed(_) => None,
        })
        .collect();
    s += &margins(&judged);
    s += &unexpected(&judged, &invalid, records.len());
    s
}

/// A judged case: its record, the correct and the slipped verdicts, the
/// slipped model and the slip's words.
type JudgedRow<'r> = (&'r Record, &'r Judged, &'r Judged, ModelKind, String);

/// The rates: each engine's false alarms, every engine's, the misses.
fn rates(inputs: &CampaignInputs, records: &[Record], invalid: usize) -> String {
    let mut s = String::new();
    s += "| | verdicts | PASS | FAIL | INCONCLUSIVE | rate |\n|---|---:|---:|---:|---:|---|\n";
    // A row of counts and the rate of `wrong` (FAILs or PASSes) among them.
    let row = |label: &str, c: &Counts, wrong: u64| {
        format!(
            "| {label} | {} | {} | {} | {} | {} |\n",
            c.all(),
            c.pass,
            c.fail,
            c.inconclusive,
            rate(wrong, c.decided())
        )
    };
    for &m in &inputs.engines {
        let c = correct_counts(records, Some(m));
        s += &row(&format!("correct {m}: false alarms"), &c, c.fail);
    }
    let correct = correct_counts(records, None);
    s += &row("correct, every engine model: false alarms", &correct, correct.fail);
    let slipped = slipped_counts(records, None);
    s += &row("one slip, the slipped model's own verdict: misses", &slipped, slipped.pass);
    s.push('\n');
    if invalid > 0 {
        s += &format!(
            "{} drawn cases made no valid scenario, no engine model flown could fly them, an outside engine \
             failed on them, or they crashed quadcog (listed below).\n\n",
            invalid
        );
    }
    s
}

/// The engines left out of cases they cannot fly: how often, and the
/// first refusal (they differ only by the features the case needs).
fn left_out(inputs: &CampaignInputs, records: &[Record]) -> String {
    let mut s = String::new();
    for &m in &inputs.engines {
        let mut why = records.iter().filter_map(|r| match &r.found {
            Found::Judged { left_out, .. } => left_out.iter().find(|l| l.model == m).map(|l| l.why.as_str()),
            _ => None,
        });
        if let Some(first) = why.next() {
            s += &format!(
                "{m} was left out of {} judged cases it cannot fly (the first: {first}).\n\n",
                1 + why.count()
            );
        }
    }
    s
}

/// The misses by the slipped model.
fn by_slipped_model(inputs: &CampaignInputs, records: &[Record]) -> String {
    let mut s = String::new();
    s += "By the slipped model (its own verdict; a slip of the reference is caught when any engine model \
          FAILs it):\n\n| slip in | cases | caught | missed | INCONCLUSIVE | miss rate |\n|---|---:|---:|---:|---:|---|\n";
    for &m in &inputs.models {
        let sl = slipped_counts(records, Some(m));
        s += &format!(
            "| {m} | {} | {} | {} | {} | {} |\n",
            sl.all(),
            sl.fail,
            sl.pass,
            sl.inconclusive,
            rate(sl.pass, sl.decided())
        );
    }
    s
}

/// The slimmest margins: the correct engine models nearest a false alarm
/// (largest |R - y| / band of a PASS), the slipped models nearest a miss
/// (smallest of a FAIL).
fn margins(judged: &[JudgedRow]) -> String {
    let mut s = String::new();
    let mut near_alarm: Vec<(u64, ModelKind, f64, &str)> = judged
        .iter()
        .flat_map(|j| {
            j.1.models
                .iter()
                .filter(|m| m.outcome == Outcome::Pass.label())
                .map(|m| (j.0.case.id, m.model, m.worst_ratio, m.rule.as_str()))
        })
        .collect();
    near_alarm.sort_by(|a, b| b.2.total_cmp(&a.2).then(a.0.cmp(&b.0)));
    let mut near_miss: Vec<_> =
        judged.iter().filter(|j| j.2.own_outcome(j.3) == Outcome::Fail.label()).collect();
    near_miss.sort_by(|a, b| {
        slipped_ratio(a.2, a.3).total_cmp(&slipped_ratio(b.2, b.3)).then(a.0.case.id.cmp(&b.0.case.id))
    });
    s += "\nThe slimmest margins: the worst `|R - y| / band` of a model's 16 columns, each at the tick where \
          it is largest (a PASS is at or under 1 everywhere; a FAIL by the band is over 1), and the rule that \
          decided:\n\n| | case | model | worst ratio | rule | slip |\n|---|---:|---|---:|---|---|\n";
    for (id, model, ratio, rule) in near_alarm.iter().take(MARGIN_ROWS) {
        s += &format!("| correct, nearest a false alarm | {id} | {model} | {ratio:.3} | {rule} | |\n");
    }
    for j in near_miss.iter().take(MARGIN_ROWS) {
        let rule = j.2.own(j.3).map_or(j.2.rule.as_str(), |m| m.rule.as_str());
        s += &format!(
            "| slipped, nearest a miss | {} | {} | {:.3} | {rule} | `{}` |\n",
            j.0.case.id,
            j.3,
            slipped_ratio(j.2, j.3),
            j.4
        );
    }
    s
}

/// The cases that did not come out as expected, each as it reproduces.
fn unexpected(judged: &[JudgedRow], invalid: &[&Record], cases: usize) -> String {
    let mut s = String::new();
    let as_expected = |j: &&JudgedRow| {
        j.1.models.iter().all(|m| m.outcome == Outcome::Pass.label())
            && j.2.own_outcome(j.3) == Outcome::Fail.label()
    };
    let unexpected: Vec<_> = judged.iter().filter(|j| !as_expected(j)).collect();
    s += &format!(
        "\n## Cases that did not come out as expected: {} of {}\n\n",
        unexpected.len() + invalid.len(),
        cases
    );
    if unexpected.is_empty() && invalid.is_empty() {
        s += "None: every correct verdict PASSed and every slipped one FAILed.\n";
        return s;
    }
    s += "Each reproduces alone: `quadcog campaign --seed SEED --case ID --emit case.toml` writes it as a \
          scenario, then `quadcog compare case.toml [--slip SLIP]`. Each model's own outcome (rule), the \
          slipped model's first.\n\n\
          | case | correct | slipped | slip | judged until (s) | window |\n|---:|---|---|---|---:|---|\n";
    for j in unexpected {
        let models = |v: &Judged| {
            v.models
                .iter()
                .map(|m| format!("{} {} ({})", m.model, m.outcome, m.rule))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let own = j.2.own(j.3).map_or_else(
            || format!("{} {} ({})", j.3, j.2.outcome, j.2.rule),
            |m| format!("{} {} ({})", m.model, m.outcome, m.rule),
        );
        let correct_passed = j.1.models.iter().all(|m| m.outcome == Outcome::Pass.label());
        let shown = if correct_passed { j.2 } else { j.1 };
        s += &format!(
            "| {} | {} | {own} | `{}` | {} | {} |\n",
            j.0.case.id,
            models(j.1),
            j.4,
            shown.judged_until_s,
            shown.window
        );
    }
    for r in invalid {
        match &r.found {
            Found::Invalid(e) | Found::Refused(e) | Found::EngineFailed(e) | Found::Crashed(e) => {
                s += &format!("| {} | {} | | | | {e} |\n", r.case.id, unjudged_label(&r.found));
            }
            Found::Judged { .. } => {}
        }
    }
    s
}

/// Writes a campaign's `campaign.csv` and `campaign.md` into `out`: the
/// files, and the markdown (what the command prints).
pub fn write_campaign(
    out: &Path,
    inputs: &CampaignInputs,
    records: &[Record],
    part: Option<&str>,
) -> Result<(Vec<PathBuf>, String), OutputError> {
    let md = campaign_markdown(inputs, records, part);
    let (csv_path, md_path) = (out.join("campaign.csv"), out.join("campaign.md"));
    write_file(&csv_path, |w| w.write_all(campaign_csv(records, &inputs.engines).as_bytes()))?;
    write_file(&md_path, |w| w.write_all(md.as_bytes()))?;
    Ok((vec![csv_path, md_path], md))
}
#[cfg(test)]
mod tests {
    use super::*;
    use quadcog_mutants::campaign::{ModelJudged, SlipRecord, draw};

    /// A verdict whose engine models came out as `outcomes` (compound,
    /// welded), the verdict the worst of them.
    fn judged(outcomes: [Outcome; 2]) -> Judged {
        let worst = outcomes[0].worst(outcomes[1]);
        Judged {
            outcome: worst.label().into(),
            rule: "band".into(),
            judged_until_s: 1.0,
            window: "full".into(),
            clamped_ticks: 0,
            models: quadcog_models::builtin()
                .engines()
                .into_iter()
                .zip(outcomes)
                .map(|(model, o)| ModelJudged {
                    model,
                    outcome: o.label().into(),
                    rule: "band".into(),
                    worst_ratio: if o == Outcome::Fail { 2.0 } else { 0.3 },
                    levels: 3,
                })
                .collect(),
        }
    }

    fn builtin() -> std::sync::Arc<Registry> {
        std::sync::Arc::new(quadcog_models::builtin())
    }

    fn inputs(cases: u64) -> CampaignInputs {
        CampaignInputs::new(1, cases, 1e-4, &builtin())
    }

    fn record(id: u64, slipped_in: ModelKind, correct: [Outcome; 2], slipped: [Outcome; 2]) -> Record {
        Record {
            case: draw(1, id, &builtin()),
            found: Found::Judged {
                slip: SlipRecord { model: slipped_in, path: "payload.mass".into(), factor: 1.0001 },
                correct: Box::new(judged(correct)),
                slipped: Box::new(judged(slipped)),
                left_out: Vec::new(),
            },
        }
    }

    /// Each model by its own outcome: a slipped compound that PASSes is a
    /// miss although the welded assembly FAILs (a false alarm of its own,
    /// counted as such); a slipped welded assembly that PASSes is a miss
    /// although the compound is INCONCLUSIVE; a slip of the reference is
    /// caught by any engine model's FAIL. The CSV carries the columns.
    #[test]
    fn each_model_is_counted_by_its_own_outcome() {
        use Outcome::{Fail, Inconclusive, Pass};
        let records = [
            record(0, quadcog_models::COMPOUND, [Pass, Fail], [Pass, Fail]),
            record(1, quadcog_models::WELDED, [Inconclusive, Pass], [Inconclusive, Pass]),
            record(2, quadcog_models::EQUATIONS, [Pass, Pass], [Pass, Fail]),
        ];
        let compound = correct_counts(&records, Some(quadcog_models::COMPOUND));
        assert_eq!((compound.pass, compound.fail, compound.inconclusive), (2, 0, 1));
        let welded = correct_counts(&records, Some(quadcog_models::WELDED));
        assert_eq!((welded.pass, welded.fail, welded.inconclusive), (2, 1, 0));
        let slipped = slipped_counts(&records, None);
        assert_eq!((slipped.pass, slipped.fail, slipped.inconclusive), (2, 1, 0), "two misses, one catch");
        let csv = campaign_csv(&records, &inputs(3).engines);
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let column = |row: usize, name: &str| {
            let cells: Vec<&str> = csv.lines().nth(row + 1).unwrap().split(',').collect();
            cells[header.iter().position(|h| *h == name).expect(name)].to_owned()
        };
        assert_eq!(column(0, "correct_welded_verdict"), "FAIL");
        assert_eq!(column(0, "slipped_own_verdict"), "PASS");
        assert_eq!(column(1, "correct_compound_verdict"), "INCONCLUSIVE");
        assert_eq!(column(2, "slipped_own_verdict"), "FAIL");
        let md = campaign_markdown(&inputs(3), &records, None);
        assert!(md.contains("| one slip, the slipped model's own verdict: misses | 3 | 2 | 1 | 0 |"), "{md}");
        assert!(md.contains("| correct welded: false alarms | 3 | 2 | 1 | 0 |"), "{md}");
    }

    /// A case that is no scenario, or crashed quadcog, is a row with every
    /// column (the drawn numbers, empty verdicts, the message quoted) and a
    /// line of the unexpected cases; neither counts in a rate.
    #[test]
    fn invalid_and_crashed_cases_keep_the_columns_and_are_listed() {
        let records = [
            Record { case: draw(1, 0, &builtin()), found: Found::Invalid("payload.mass: \"x\"".into()) },
            Record { case: draw(1, 1, &builtin()), found: Found::Crashed("index out of bounds".into()) },
            Record { case: draw(1, 2, &builtin()), found: Found::Refused("the engine x cannot".into()) },
            Record { case: draw(1, 3, &builtin()), found: Found::EngineFailed("x failed at tick 3".into()) },
        ];
        let engines = inputs(3).engines;
        let csv = campaign_csv(&records, &engines);
        let columns = csv_header(&engines).split(',').count();
        for line in csv.lines().skip(1) {
            // The message has no comma here: a plain split counts columns.
            assert_eq!(line.split(',').count(), columns, "{line}");
        }
        assert!(
            csv.contains("\"invalid: payload.mass: \"\"x\"\"\"")
                && csv.contains("\"crashed: index out of bounds\"")
                && csv.contains("\"refused: the engine x cannot\"")
        );
        assert!(csv.contains("\"engine-failed: x failed at tick 3\""), "{csv}");
        let md = campaign_markdown(&inputs(4), &records, None);
        assert!(md.contains("| 1 | crashed |") && md.contains("| 0 | invalid |"), "{md}");
        assert!(md.contains("| 3 | engine-failed | | | | x failed at tick 3 |"), "{md}");
        assert!(md.contains("| 2 | refused | | | | the engine x cannot |"), "{md}");
        assert!(md.contains("no decided case"), "{md}");
    }
}
