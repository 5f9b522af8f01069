//! No literal tolerance in a test.

use super::*;

/// Whether `text` holds a float literal in scientific notation (`1e-12`,
/// `2.5E3`) that is not part of a name.
pub(crate) fn has_scientific_literal(text: &str) -> bool {
    let bytes = text.as_bytes();
    (0..bytes.len()).any(|i| {
        let starts = bytes[i].is_ascii_digit()
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || matches!(bytes[i - 1], b'_' | b'.')));
        if !starts {
            return false;
        }
        let literal: String = text[i..]
            .chars()
            .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '-' | '+' | '_'))
            .collect();
        let Some(at) = literal.find(['e', 'E']) else { return false };
        literal[at + 1..].trim_start_matches(['-', '+']).starts_with(|c: char| c.is_ascii_digit())
    })
}

/// Each assertion macro's whole invocation in `text` (`assert!(...)`,
/// `assert_relative_eq!(...)`, over as many lines as it takes), with the
/// line it starts on, comments dropped.
pub(crate) fn assertions(text: &str) -> Vec<(usize, String)> {
    let code: String = text
        .lines()
        .map(|l| match l.find("//") {
            Some(at) if !l[..at].contains('"') => &l[..at],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = Vec::new();
    for (at, _) in code.match_indices("assert") {
        let Some(open) = code[at..].find('(').map(|o| at + o) else { continue };
        let head = &code[at..open];
        if !head.ends_with('!') || head.contains(char::is_whitespace) {
            continue;
        }
        let mut depth = 0usize;
        let mut in_string = false;
        let mut end = code.len();
        let mut prev = ' ';
        for (i, c) in code[open..].char_indices() {
            match c {
                '"' if prev != '\\' => in_string = !in_string,
                '(' | '[' | '{' if !in_string => depth += 1,
                ')' | ']' | '}' if !in_string => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + i + 1;
                        break;
                    }
                }
                _ => {}
            }
            prev = c;
        }
        let line = code[..at].matches('\n').count() + 1;
        out.push((line, code[at..end].to_owned()));
    }
    out
}

/// `text` with every string literal's contents blanked (a number in a
/// message is no tolerance).
pub(crate) fn without_strings(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let (mut in_string, mut prev) = (false, ' ');
    for c in text.chars() {
        if c == '"' && prev != '\\' {
            in_string = !in_string;
            out.push(c);
        } else if !in_string {
            out.push(c);
        }
        prev = if prev == '\\' && c == '\\' { ' ' } else { c };
    }
    out
}

/// `text` cut at each top-level occurrence of any of `seps` (outside
/// parentheses, brackets and braces).
pub(crate) fn top_level_split<'a>(text: &'a str, seps: &[&str]) -> Vec<&'a str> {
    let (mut out, mut depth, mut start) = (Vec::new(), 0i32, 0usize);
    let mut i = 0;
    while i < text.len() {
        let c = text.as_bytes()[i];
        match c {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth -= 1,
            _ => {}
        }
        if depth == 0
            && let Some(sep) = seps.iter().find(|s| text[i..].starts_with(**s))
        {
            out.push(&text[start..i]);
            i += sep.len();
            start = i;
            continue;
        }
        i += 1;
    }
    out.push(&text[start..]);
    out
}

/// `text` with everything inside parentheses, brackets and braces
/// dropped: a literal there is a call's input, not the bound.
pub(crate) fn outside_groups(text: &str) -> String {
    let mut depth = 0i32;
    text.chars()
        .filter(|&c| {
            match c {
                '(' | '[' | '{' => depth += 1,
                ')' | ']' | '}' => {
                    depth -= 1;
                    return false;
                }
                _ => {}
            }
            depth == 0
        })
        .collect()
}

/// A side of a comparison that is a bare bound: a scientific literal at
/// its top level and no named constant (an upper-case name) beside it
/// (`1e-12`, `0.3 - 1e-9`; not `ROUNDING * 2e-4`, not `f(1e-3)`).
pub(crate) fn bare_bound(side: &str) -> bool {
    let top = outside_groups(side);
    let named = top.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).any(|w| {
        w.len() > 1
            && w.starts_with(|c: char| c.is_ascii_uppercase())
            && !w.contains(|c: char| c.is_ascii_lowercase())
    });
    has_scientific_literal(&top) && !named
}

/// Whether `condition` compares anything with a bare bound
/// ([`bare_bound`]): in its clauses, and in every group within it (a
/// `matches!` guard, a closure's body).
pub(crate) fn compares_to_a_bare_bound(condition: &str) -> bool {
    let clauses = top_level_split(condition, &["&&", "||", ",", " if ", "=>"]);
    let here = clauses.iter().any(|clause| {
        let sides = top_level_split(clause, &["<=", ">=", "< ", "> "]);
        sides.len() == 2 && sides.iter().any(|s| bare_bound(s))
    });
    let (mut depth, mut start) = (0i32, 0usize);
    let mut inner = false;
    for (i, c) in condition.char_indices() {
        match c {
            '(' | '[' | '{' => {
                if depth == 0 {
                    start = i + 1;
                }
                depth += 1;
            }
            ')' | ']' | '}' => {
                depth -= 1;
                if depth == 0 {
                    inner |= compares_to_a_bare_bound(&condition[start..i]);
                }
            }
            _ => {}
        }
    }
    here || inner
}

/// The tolerances in `text` written as literals: a comparison in an
/// `assert!` condition (over any number of lines) with a bare bound on
/// either side ([`bare_bound`]), an approx macro's `epsilon =` or
/// `max_relative =` a literal, and a `let` of a tolerance's name (`tol`,
/// `eps`, `slack` among its words) to a literal.
pub(crate) fn literal_tolerances(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_assertion = vec![false; text.lines().count() + 1];
    for (line, call) in assertions(text) {
        for l in line..=line + call.matches('\n').count() {
            in_assertion[l - 1] = true;
        }
        let call = without_strings(&call);
        let args = &call[call.find('(').map_or(0, |o| o + 1)..call.len().saturating_sub(1)];
        let arguments = top_level_split(args, &[","]);
        let mut found = false;
        if call.starts_with("assert!") || call.starts_with("debug_assert!") {
            found |= compares_to_a_bare_bound(arguments[0]);
        }
        for argument in &arguments {
            if let Some((key, value)) = argument.split_once('=') {
                let key = key.trim();
                found |= ["epsilon", "max_relative", "ulps"].contains(&key) && bare_bound(value);
            }
        }
        if found {
            out.push(format!("line {line}: {}", call.split_whitespace().collect::<Vec<_>>().join(" ")));
        }
    }
    for (i, l) in text.lines().enumerate() {
        let code = l.trim_start();
        if code.starts_with("//") || in_assertion[i] {
            continue;
        }
        // A test's expectation decided by a literal bound (`if m >= 0.3 - 1e-9 {`).
        if let Some(at) = code.find("if ") {
            let condition = code[at + 3..].split(" {").next().unwrap_or("");
            if compares_to_a_bare_bound(&without_strings(condition)) {
                out.push(format!("line {}: {code}", i + 1));
                continue;
            }
        }
        let Some(rest) = code.strip_prefix("let ") else { continue };
        let name: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
        let words: Vec<String> = name.to_lowercase().split('_').map(str::to_owned).collect();
        let is_tolerance =
            words.iter().any(|w| ["tol", "tolerance", "eps", "epsilon", "slack"].contains(&w.as_str()));
        let value = rest.split_once('=').map_or("", |(_, v)| v);
        if is_tolerance && bare_bound(value.trim_end_matches(';')) {
            out.push(format!("line {}: {code}", i + 1));
        }
    }
    out
}

#[test]
pub(crate) fn every_tolerance_in_a_test_is_a_named_constant() {
    let mut files: Vec<PathBuf> = sources(&root().join("tests"));
    files.extend(sources(&root().join("examples")));
    for entry in std::fs::read_dir(root().join("crates")).expect("crates/").flatten() {
        files.extend(sources(&entry.path()));
    }
    let mut problems = Vec::new();
    // These files hold the check's own examples.
    for file in files.into_iter().filter(|f| !f.starts_with(root().join("tests/architecture"))) {
        let text = std::fs::read_to_string(&file).expect("readable");
        // In a library file only its test module is test code.
        let is_src = file.components().any(|c| c.as_os_str() == "src");
        // (its lines blanked before it, so that a line number is the file's).
        let test_code = match text.find("#[cfg(test)]") {
            _ if is_test_module(&file) => text.clone(),
            Some(at) if is_src => "\n".repeat(text[..at].matches('\n').count()) + &text[at..],
            None if is_src => String::new(),
            _ => text.clone(),
        };
        for p in literal_tolerances(&test_code) {
            problems.push(format!("{}: {p}", file.display()));
        }
    }
    assert!(
        problems.is_empty(),
        "literal tolerances (name them, and say where the number comes from):\n{}",
        problems.join("\n")
    );
    // The check is not vacuous: one line, many lines, an expression, an
    // approx macro's epsilon, a local tolerance; a named one is none, nor
    // a literal in the message or a test's input.
    for literal in [
        "    assert!((a - b).abs() < 1e-12, \"{a}\");",
        "    assert!(\n        (a - b).abs()\n            < 1e-12,\n        \"{a}\"\n    );",
        "    assert!(ratio <= 0.3 - 1e-9);",
        "    assert_relative_eq!(a, b, epsilon = 1e-9);",
        "    let tol = 1e-7;",
        "    let expected = if m >= 0.3 - 1e-9 { Class::Diverged } else { Class::Stable };",
        "    assert!(matches!(f, Finding::Diverged { t } if (t - 1.5).abs() < 5e-4), \"{f:?}\");",
    ] {
        assert_eq!(literal_tolerances(literal).len(), 1, "{literal}");
    }
    for named in [
        "    assert!((a - b).abs() < ROUNDING);",
        "    assert!((a - b).abs() < ROUNDING, \"off by more than 1e-12: {a}\");",
        "    let dt = 1e-3;\n    assert!(run(dt).is_ok());",
        "    assert_relative_eq!(a, b, epsilon = ROUNDING);",
    ] {
        assert!(literal_tolerances(named).is_empty(), "{named}");
    }
}
