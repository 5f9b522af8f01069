//! docs/interop.md's table of `quadcog inspect` on the shipped scenarios
//! holds what inspect says today: every shipped scenario in exactly one
//! row, each number to the digits the row prints.

use quadcog_scenario::shipped_names;

/// Whether `printed` (as the doc writes it: `+0.149`, `-16.44`, `1.9e-5`)
/// is `value` rounded to its last printed digit (half a unit of it, plus
/// the rounding of the decimal itself).
fn shows(printed: &str, value: f64) -> bool {
    let Ok(doc) = printed.trim().parse::<f64>() else { return false };
    let mantissa = printed.trim().split(['e', 'E']).next().unwrap_or("");
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    let exponent = printed.trim().split_once(['e', 'E']).map_or(0, |(_, e)| e.parse::<i32>().unwrap_or(0));
    let half_unit = 0.5 * 10f64.powi(exponent - decimals);
    (doc - value).abs() <= half_unit * (1.0 + 1e-9)
}

#[test]
fn the_inspect_table_in_docs_interop_is_todays() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/interop.md")).unwrap();
    let rows: Vec<Vec<&str>> = doc
        .lines()
        .skip_while(|l| !l.starts_with("| scenario | mass (kg) | CoG z (mm)"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split('|').map(str::trim).collect())
        .collect();
    assert!(!rows.is_empty(), "no inspect table in docs/interop.md");
    let yes = |b: bool| if b { "yes" } else { "no" };
    for name in shipped_names() {
        let named: Vec<&Vec<&str>> = rows
            .iter()
            .filter(|r| r[0].split(", ").any(|n| n.split(' ').next() == Some(name.as_str())))
            .collect();
        assert_eq!(named.len(), 1, "{name}: in {} rows of the table", named.len());
        let row = named[0];
        let report = quadcog_interop::inspect(quadcog_models::resolve(&name).unwrap().vehicle());
        let checks = [
            ("mass", shows(row[1], report.mass)),
            ("CoG z", shows(row[2], report.p_OG_B[2] * 1e3)),
            ("triangle margin", shows(row[3], report.triangle_margin)),
            ("composite physical", row[4] == yes(report.composite_physical)),
            ("physical", row[5] == yes(report.physical)),
        ];
        for (what, ok) in checks {
            assert!(
                ok,
                "{name}: the table's {what} is not today's ({row:?}; inspect: {} kg, CoG z {} mm, margin {}, {} {})",
                report.mass,
                report.p_OG_B[2] * 1e3,
                report.triangle_margin,
                report.composite_physical,
                report.physical
            );
        }
    }
}
